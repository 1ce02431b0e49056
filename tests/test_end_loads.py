"""End loads (docs/model.md §8.3): the forces the cable exerts on the tow point and the body
balance every external load on the cable, in a steady tow and through a run; the loads a
design is judged by are these forces."""

import json

import numpy as np
import pytest

from towopt import KNOT, DesignError, InputError, build_system, design, simulate, solve_steady
from towopt.towpath import build_tow_path

from .conftest import BARE, FAIRING, make

RHO, G = 1025.0, 9.81
ROPE = {  # one crossflow section: a drag law simple enough to write down here
    "name": "rope",
    "length": 200.0,
    "elements": 10,
    "diameter": 0.03,
    "mass_per_length": 2.0,
    "axial_stiffness": 5.0e6,
    "added_mass_coefficient": 1.0,
    "drag": {"law": "crossflow", "normal": 1.2, "tangential": 0.02},
}
WEIGHT = {"type": "point", "mass": 500.0, "volume": 0.05, "drag_area": 0.3}


def crossflow_drag(a, b, flow, section):
    """Drag [N, global] on a straight element a->b in a uniform relative flow [m/s] (water
    past the cable: minus the cable's velocity through the water), on its stretched length:
    1/2 rho D (Cn v_n |v_n| + Ct v_t |v_t|)."""
    t = (b - a) / np.linalg.norm(b - a)
    vt = flow @ t
    vn = flow - vt * t
    c = section["drag"]
    per_length = 0.5 * RHO * section["diameter"]
    per_length *= c["normal"] * np.linalg.norm(vn) * vn + c["tangential"] * abs(vt) * vt * t
    return per_length * np.linalg.norm(b - a)


def test_end_forces_balance_weight_and_drag_in_a_steady_tow():
    current = np.array([0.2, -0.3, 0.0])
    sc = make(
        cable={"sections": [ROPE]},
        body=WEIGHT,
        environment={"current": current.tolist()},
        tow={"type": "straight", "speed_knots": 4.0, "heading_deg": 30.0},
    )
    res = solve_steady(build_system(sc))
    assert res.converged, res.message
    flow = current - res.velocity  # water past every point: the whole system moves at U
    nodes = res.nodes
    wet = (ROPE["mass_per_length"] - RHO * np.pi * ROPE["diameter"] ** 2 / 4) * G
    weight = np.array([0.0, 0.0, wet * ROPE["length"]])
    drag = sum(crossflow_drag(a, b, flow, ROPE) for a, b in zip(nodes[:-1], nodes[1:], strict=True))
    # the cable in equilibrium: what the ship and the body pull equals what the sea puts on
    # it; the sum has 3 (N + 1) residual entries, each within the Newton tolerance
    bound = 3 * (len(nodes) + 1) * res.tolerance
    assert np.abs(res.tow_point_force + res.body_force - weight - drag).max() < bound
    assert np.linalg.norm(drag) > 0.1 * np.linalg.norm(weight)  # drag does matter here
    # the body in equilibrium: the cable's pull balances its wet weight and its drag
    body_wet = (WEIGHT["mass"] - RHO * WEIGHT["volume"]) * G
    body_drag = 0.5 * RHO * WEIGHT["drag_area"] * np.linalg.norm(flow) * flow
    np.testing.assert_allclose(
        res.body_force, -(np.array([0.0, 0.0, body_wet]) + body_drag), atol=bound
    )


def test_the_tow_point_force_is_the_cable_momentum_balance_through_a_run():
    # No drag, no added mass, no damping: the momentum of the cable and the body changes
    # only by the ship's pull and by weight. For the free nodes Newmark's trapezoidal update
    # makes (v(t+dt) - v(t)) / dt the mean of the accelerations exactly; the tow point's
    # motion is prescribed, so its share comes from the path's own acceleration. The balance
    # then holds to the steps' Newton tolerance summed over the nodes.
    rope = ROPE | {"added_mass_coefficient": 0.0}
    rope["drag"] = {"law": "crossflow", "normal": 0.0, "tangential": 0.0}
    body = WEIGHT | {"drag_area": 0.0, "added_mass": 0.0}
    arc = {"type": "arc", "radius": 150.0, "angle_deg": 90.0}
    tow = {
        "type": "legs",
        "speed_knots": 3.0,
        "ramp_time": 20.0,
        "legs": [{"type": "straight", "length": 20.0}, arc],
        "speed_changes": [{"time": 5.0, "speed_knots": 6.0}],
    }
    sc = make(cable={"sections": [rope]}, body=body, tow=tow)
    dt, n = 0.25, rope["elements"]
    run = simulate(build_system(sc), duration=60.0, dt=dt, output_every=1, backend="vm")
    path = build_tow_path(sc.tow)
    tow_acceleration = np.array([np.array(path.function(t)[2]).ravel() for t in run.time])
    free = run.v[:, : 3 * n].reshape(-1, n, 3)  # nodes 1..N, the body's node last
    m_e = rope["mass_per_length"] * rope["length"] / n  # consistent mass: m_e (v1 + v2) / 2
    weights = np.full(n, m_e)
    weights[-1] = m_e / 2 + body["mass"]
    momentum_rate = np.einsum("k,tkx->tx", weights, np.diff(free, axis=0)) / dt
    momentum_rate += m_e / 2 * (tow_acceleration[:-1] + tow_acceleration[1:]) / 2
    wet = (rope["mass_per_length"] - RHO * np.pi * rope["diameter"] ** 2 / 4) * G
    weight = [0.0, 0.0, wet * rope["length"] + (body["mass"] - RHO * body["volume"]) * G]
    rate = weight - run.tow_point_force  # the ship pulls the cable by -tow_point_force
    balance = momentum_rate - (rate[:-1] + rate[1:]) / 2
    bound = 3 * (n + 2) * run.attrs["newton_tolerance"]  # per step end, summed over nodes
    assert np.abs(balance).max() < bound
    # not a trivial balance: the ship's horizontal pull is four decades above the bound
    assert np.abs(run.tow_point_force[:, :2]).max() > 1e4 * bound


def test_end_forces_in_results_files_and_json(tmp_path):
    from towopt.results import load_result

    sc = make()
    system = build_system(sc)
    out = tmp_path / "run.nc"
    run = simulate(system, duration=2.0, dt=0.5, output=out, backend="vm")
    ds = load_result(out)
    for name in ("tow_point_force", "body_force"):
        assert ds[name].dims == ("time", "xyz") and ds[name].attrs["units"] == "N"
    np.testing.assert_allclose(
        ds["tension_tow_point"].values, np.linalg.norm(ds["tow_point_force"].values, axis=1)
    )
    np.testing.assert_allclose(
        ds["tension_body"].values, np.linalg.norm(ds["body_force"].values, axis=1)
    )
    assert ds["element_tension"].shape == (len(run.time), 12)
    # in a straight tow the cable leads dead astern and down from the tow point
    np.testing.assert_allclose(ds["tow_point_azimuth"].values, 180.0, atol=1e-6)
    steady = solve_steady(system)
    force = steady.tow_point_force
    expected = np.degrees(np.arctan2(force[2], np.hypot(force[0], force[1])))
    assert ds["tow_point_declination"].values[0] == pytest.approx(expected, abs=1e-6)
    sections = json.loads(ds.attrs["sections"])
    assert [s["name"] for s in sections] == ["bare", "fairing"]
    assert sections[0]["max_tension"] == pytest.approx(run.tension_tow_point.max())


def test_azimuth_is_a_relative_bearing_from_the_course():
    # towing north-east, then in a current setting to starboard: the cable is swept that way
    sc = make(
        environment={"current": [0.0, 0.0, 0.0]},
        tow={"type": "straight", "speed_knots": 6.0, "heading_deg": 45.0},
    )
    res = solve_steady(build_system(sc))
    assert res.tow_point_angles[1] == pytest.approx(180.0, abs=1e-6)
    side = make(
        environment={"current": [-0.5, 0.5, 0.0]},  # towards +Y (starboard of north-east)
        tow={"type": "straight", "speed_knots": 6.0, "heading_deg": 45.0},
    )
    res = solve_steady(build_system(side))
    azimuth = res.tow_point_angles[1]
    assert 90.0 < azimuth < 180.0  # abaft the starboard beam: swept by the current


def _rated(breaking_load):
    return make(cable={"sections": [BARE | {"breaking_load": breaking_load}, FAIRING]})


def test_section_utilization_and_safety_factor():
    res = solve_steady(build_system(_rated(200e3)))
    bare = res.loads[0]
    assert bare.max_tension == pytest.approx(res.tension_tow_point)  # the top pull is the peak
    assert bare.utilization == pytest.approx(res.tension_tow_point / 200e3)
    assert bare.safety_factor == pytest.approx(200e3 / res.tension_tow_point)
    assert res.loads[1].utilization is None  # the fairing gives no breaking load
    assert res.to_dict()["sections"][0]["safety_factor"] == pytest.approx(bare.safety_factor)


def test_design_checks_the_end_force_and_the_safety_factor():
    system = build_system(_rated(200e3))
    ok = design(system, 300.0, solve_for="length", speed=10 * KNOT)
    peak = ok.steady.tension_tow_point
    assert peak > ok.steady.element_tension[0]  # the end force, not the element's EA eps
    # a limit between the element tension and the end force now fails: conservative
    limit = (peak + ok.steady.element_tension[0]) / 2
    with pytest.raises(DesignError, match="above max_tension"):
        design(system, 300.0, solve_for="length", speed=10 * KNOT, max_tension=limit)
    factor = 200e3 / peak
    design(system, 300.0, solve_for="length", speed=10 * KNOT, safety_factor=0.99 * factor)
    with pytest.raises(DesignError, match="safety factor of"):
        design(system, 300.0, solve_for="length", speed=10 * KNOT, safety_factor=1.01 * factor)
    with pytest.raises(InputError, match="needs a breaking_load"):
        design(build_system(make()), 300.0, speed=10 * KNOT, safety_factor=2.0)
