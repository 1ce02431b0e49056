"""Attachments in the line (docs/model.md §4.1): clump weights, floats, depressors.

Static balances worked by hand: a hanging line's tension steps by a clump's wet weight; a
neutrally buoyant float without drag changes nothing; a depressor's downforce and weight
are what the cable holds; bad positions are refused. In runs: a clump bobs on its line at
the rod-with-tip-mass frequency its mass and added mass give, and one lowered onto the
seabed rests on its own contact spring as the stretched line's balance says.
"""

import numpy as np
import pytest

from towopt import build_system, parse_scenario, simulate, solve_steady
from towopt.errors import ScenarioError

from .conftest import scenario_dict

RHO, G = 1025.0, 9.81
LINE = {
    "name": "line",
    "length": 100.0,
    "elements": 10,
    "diameter": 0.03,
    "mass_per_length": 2.0,
    "axial_stiffness": 1e7,
    "drag": {"law": "crossflow", "normal": 1.2, "tangential": 0.01},
}


def hanging(attachments, body=None):
    """A 100 m line hanging from a fixed tow point in still water, a point mass below."""
    data = {
        "cable": {"sections": [LINE], "attachments": attachments},
        "body": body or {"type": "point", "mass": 300.0, "volume": 0.02},
        "tow": {"type": "fixed"},
    }
    return solve_steady(build_system(parse_scenario(data)))


def test_a_clump_steps_the_tension_of_a_hanging_line_by_its_wet_weight():
    # a vertical line: each element's tension (at its middle) is the wet weight below that
    # point, so across node 4 (40 m down) it steps by the clump's wet weight plus the
    # line's wet weight over one element (half an element either side)
    clump = {"name": "clump", "position": 40.0, "mass": 800.0, "volume": 0.1}
    res = hanging([clump])
    w = (2.0 - RHO * np.pi * 0.03**2 / 4) * G  # wet weight per metre
    wet_clump = (800.0 - RHO * 0.1) * G
    step = res.element_tension[3] - res.element_tension[4]
    assert step == pytest.approx(wet_clump + 10.0 * w, rel=1e-9)
    plain = hanging([])
    assert res.tension_tow_point - plain.tension_tow_point == pytest.approx(wet_clump, rel=1e-9)
    np.testing.assert_allclose(res.nodes[:, :2], 0.0, atol=1e-9)  # still hanging straight


def test_a_neutrally_buoyant_float_without_drag_changes_nothing():
    # mass = rho V and no drag: neither weight nor any steady force; added mass acts only
    # on accelerations. The towed paper system is the same to round-off.
    float_ = {"position": 335.0, "mass": 205.0, "volume": 0.2, "added_mass": 50.0}
    with_float = scenario_dict()
    with_float["cable"]["attachments"] = [float_]
    a = solve_steady(build_system(parse_scenario(with_float)))
    b = solve_steady(build_system(parse_scenario(scenario_dict())))
    np.testing.assert_allclose(a.nodes, b.nodes, atol=1e-7)
    assert a.tension_tow_point == pytest.approx(b.tension_tow_point, rel=1e-10)


def test_a_depressor_pulls_down_by_its_downforce_and_wet_weight():
    # a point-body depressor towed at U in still water: the cable's end force on it balances
    # its wet weight plus the downforce 1/2 rho CLA U^2 (vertically) and its drag
    # 1/2 rho CdA U^2 (horizontally), exactly (a steady state: no inertia)
    U = 4.0
    body = {"type": "point", "mass": 1000.0, "volume": 0.1, "drag_area": 0.4, "lift_area": 0.8}
    data = {
        "cable": {"sections": [{**LINE, "length": 300.0, "elements": 15}]},
        "body": body,
        "tow": {"type": "straight", "speed_knots": U / 0.514444},
    }
    res = solve_steady(build_system(parse_scenario(data)))
    f = res.body_force  # the cable's pull on the depressor
    assert -f[2] == pytest.approx((1000 - RHO * 0.1) * G + 0.5 * RHO * 0.8 * U**2, rel=1e-8)
    assert f[0] == pytest.approx(0.5 * RHO * 0.4 * U**2, rel=1e-6)
    deeper = solve_steady(
        build_system(parse_scenario({**data, "body": {**body, "lift_area": 0.0}}))
    )
    assert res.depth > deeper.depth + 10.0  # the downforce buys depth


def test_attachments_are_parameters_and_the_cable_above_holds_them():
    # a sweep can change an attachment's mass without rebuilding: the tow point's pull
    # grows by the added wet weight exactly in a hanging line
    clump = {"position": 50.0, "mass": 400.0}
    data = {
        "cable": {"sections": [LINE], "attachments": [clump]},
        "body": {"type": "point", "mass": 300.0},
        "tow": {"type": "fixed"},
    }
    system = build_system(parse_scenario(data))
    p = system.parameters.copy()
    p[system.parameter_names.index("cable.attachments.0.mass")] = 600.0
    heavier = solve_steady(system, p=p)
    base = solve_steady(system)
    assert heavier.tension_tow_point - base.tension_tow_point == pytest.approx(200 * G, rel=1e-9)


@pytest.mark.parametrize(
    "attachment, message",
    [
        (
            {"position": 45.0},
            "attachments.0.position = 45: not at a node; the nearest are at 40 and 50 m",
        ),
        ({"position": 100.0}, "beyond the cable's inner nodes"),
        ({"position": -5.0}, "attachments.0.position"),
        ({"position": 50.0, "mass": -1.0}, "attachments.0.mass"),
        ({"position": 50.0, "colour": "red"}, "unknown key"),
    ],
)
def test_bad_attachments_are_refused_naming_the_field(attachment, message):
    data = {
        "cable": {"sections": [LINE], "attachments": [attachment]},
        "body": {"type": "point", "mass": 300.0},
        "tow": {"type": "fixed"},
    }
    with pytest.raises(ScenarioError, match=message.replace("(", r"\(").replace(")", r"\)")):
        parse_scenario(data, "two.toml")


def test_an_inline_depressor_adds_its_downforce_to_the_line_above():
    # a dragless line (and body) towed at U hangs straight down; a depressor at 40 m adds
    # its wet weight plus the downforce 1/2 rho CLA U^2 to the tension above it, exactly
    U = 3.0
    line = {**LINE, "drag": {"law": "crossflow", "normal": 0.0, "tangential": 0.0}}
    depressor = {"position": 40.0, "mass": 300.0, "volume": 0.04, "lift_area": 0.6}
    data = {
        "cable": {"sections": [line], "attachments": [depressor]},
        "body": {"type": "point", "mass": 300.0, "volume": 0.02},
        "tow": {"type": "straight", "speed_knots": U / 0.514444},
    }
    res = solve_steady(build_system(parse_scenario(data)))
    w = (2.0 - RHO * np.pi * 0.03**2 / 4) * G
    step = res.element_tension[3] - res.element_tension[4]
    load = (300.0 - RHO * 0.04) * G + 0.5 * RHO * 0.6 * U**2
    assert step == pytest.approx(load + 10.0 * w, rel=1e-9)
    np.testing.assert_allclose(res.nodes[:, 0] - res.nodes[0, 0], 0.0, atol=1e-6)


# A clump on a light vertical line with a short tail below it (free end): the dynamic
# tests. The line has no added mass (Cm = 0) and a little tangential drag (it settles the
# slack tail on the bed; at the 1 cm/s of the bobbing test it is 3e-5 N/m), so in axial
# motion the clump's own mass, added mass and contact are all that act besides the line.
ROD = {
    "length": 48.0,
    "elements": 8,
    "diameter": 0.02,
    "mass_per_length": 0.5,
    "axial_stiffness": 1e7,
    "added_mass_coefficient": 0.0,
    "drag": {"law": "crossflow", "normal": 1.2, "tangential": 0.01},
}
TAIL = {**ROD, "length": 0.5, "elements": 1}


def clump_on_a_rod(clump, **extra):
    data = {
        "cable": {"sections": [ROD, TAIL], "attachments": [{"position": 48.0, **clump}]},
        "body": {"type": "free"},
        "tow": {"type": "fixed"},
        **extra,
    }
    return build_system(parse_scenario(data))


@pytest.mark.parametrize("added_mass", [0.0, 500.0])
def test_a_clump_bobs_on_its_line_at_the_frequency_its_mass_and_added_mass_give(added_mass):
    # the line is a fixed-free rod with a tip mass M (clump, its added mass, the tail): its
    # axial frequencies solve beta tan beta = m_rod / M, omega = beta c / L, c = sqrt(EA /
    # mu). Started from its hanging equilibrium with the clump moving down at 1 cm/s, the
    # run bobs at the lowest. Newmark (average acceleration) lengthens the period by
    # (omega dt)^2 / 12, which is corrected for; what remains is the line's spatial
    # discretization, O((beta / n)^2) = 2e-5 at 8 elements: bound 1e-4. Leaving the added
    # mass out would change omega by 22 %.
    from scipy.optimize import brentq

    system = clump_on_a_rod({"mass": 1000.0, "volume": 0.1, "added_mass": added_mass})
    steady = solve_steady(system)
    v = np.zeros_like(steady.q)
    v[3 * 7 + 2] = v[3 * 8 + 2] = 0.01  # the clump (node 8) and the tail's end (node 9)
    dt = 0.005
    run = simulate(system, duration=11.0, dt=dt, output_every=1, initial=(steady.q, v))
    z = run.nodes[:, 8, 2] - np.mean(run.nodes[:, 8, 2])
    up = np.flatnonzero((z[:-1] < 0) & (z[1:] >= 0))
    crossings = run.time[up] - z[up] * dt / (z[up + 1] - z[up])
    measured = 2 * np.pi / np.mean(np.diff(crossings))
    tip = 1000.0 + added_mass + TAIL["mass_per_length"] * TAIL["length"]
    m_rod = ROD["mass_per_length"] * ROD["length"]
    beta = brentq(lambda b: b * np.tan(b) - m_rod / tip, 1e-6, 1.5)
    omega = beta * np.sqrt(ROD["axial_stiffness"] / ROD["mass_per_length"]) / ROD["length"]
    assert len(crossings) > 15
    assert measured * (1 + (measured * dt) ** 2 / 12) == pytest.approx(omega, rel=1e-4)


def test_a_clump_lowered_onto_the_seabed_rests_on_its_own_contact_stiffness():
    # the winch lowers the clump from 1.5 m above a bed at 50 m until the line is 1 cm
    # longer than the depth; it settles, partly supported by its contact spring k (default:
    # its wet weight W over 3 cm). The line's pull at the clump T solves
    # T = W - k delta, delta = l - H + (T l + w l^2 / 2) / EA (the stretch of a line whose
    # tension rises from T at the clump to T + w l at the top). A force error of 1 N would
    # move the clump by 1 / k = 3.4 um: bound 10 um on its depth, 3 N on the pull.
    winch = {"mode": "length", "commands": [[1.0, 50.51]], "max_rate": 0.5, "max_acceleration": 0.2}
    system = clump_on_a_rod(
        {"mass": 1000.0, "volume": 0.1, "drag_area": 0.5},
        environment={"seabed": {"depth": 50.0}},
        winch=winch,
    )
    run = simulate(system, duration=60.0, dt=0.05, output_every=10)
    W = (1000.0 - RHO * 0.1) * G
    w = (ROD["mass_per_length"] - RHO * np.pi * ROD["diameter"] ** 2 / 4) * G
    k, EA, H, line = W / 0.03, ROD["axial_stiffness"], 50.0, 50.01
    T = (W - k * (line - H + w * line**2 / (2 * EA))) / (1 + k * line / EA)
    assert 0.2 * W < T < 0.8 * W  # both the bed and the line carry a real share
    settled = run.time > 40.0
    np.testing.assert_allclose(run.nodes[settled, 8, 2], H + (W - T) / k, rtol=0, atol=1e-5)
    assert np.mean(run.tension_tow_point[settled]) == pytest.approx(T + w * line, abs=3.0)
    assert run.nodes[0, 8, 2] < H - 1.0  # it started well above the bed
