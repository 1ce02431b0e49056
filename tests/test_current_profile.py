"""A current that varies with depth (docs/model.md §5): the FEM converges to the continuous
cable's solution in the same profile, a reversing cross-current bends the cable into an S,
and the uniform case is the one-line special case."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from towopt import KNOT, ScenarioError, build_system, simulate, solve_steady
from towopt.sea import CurrentProfile

from .conftest import make

RHO, G = 1025.0, 9.81
ROPE = {
    "name": "rope",
    "length": 400.0,
    "diameter": 0.03,
    "mass_per_length": 2.5,
    "axial_stiffness": 4.0e6,
    "drag": {"law": "crossflow", "normal": 1.2, "tangential": 0.01},
}
WEIGHT = {"type": "point", "mass": 800.0, "volume": 0.08, "drag_area": 0.4}
SHEAR = {
    "depth": [0.0, 60.0, 150.0, 300.0],
    "x": [0.3, 0.2, -0.1, -0.3],
    "y": [0.5, 0.3, -0.3, -0.5],
}
SPEED = 4.0 * KNOT


def towed(n, table=SHEAR, **changes):
    return make(
        cable={"sections": [ROPE | {"elements": n}]},
        body=WEIGHT,
        environment={"current_profile": table},
        tow={"type": "straight", "speed_knots": SPEED / KNOT},
        **changes,
    )


def continuous_solution(table=SHEAR):
    """The steady cable as an ODE in unstretched arc length s from the body up: position x
    and the force F the cable above s exerts on the part below,
        dx/ds = (1 + eps) F/|F|,   dF/ds = -(w e_z + (1 + eps) f),   eps = |F| / EA,
    f the crossflow drag per stretched length in the profile's current at x_z; at the body
    F balances its wet weight and drag. Shooting on the body depth puts the top at the
    surface. Returns (body position relative to the tow point [m], top tension [N])."""
    profile = CurrentProfile(tuple(table["depth"]), tuple(table["x"]), tuple(table["y"]))
    U, ez = np.array([SPEED, 0.0, 0.0]), np.array([0.0, 0.0, 1.0])
    w = (ROPE["mass_per_length"] - RHO * np.pi * ROPE["diameter"] ** 2 / 4) * G
    cn, ct = ROPE["drag"]["normal"], ROPE["drag"]["tangential"]

    def water(z):
        return np.array([*map(float, profile.components(z)), 0.0])

    def rhs(s, y):
        x, F = y[:3], y[3:]
        t, eps = F / np.linalg.norm(F), np.linalg.norm(F) / ROPE["axial_stiffness"]
        v = U - water(x[2])  # the cable through the water
        vt = v @ t
        vn = v - vt * t
        f = -0.5 * RHO * ROPE["diameter"] * (cn * np.linalg.norm(vn) * vn + ct * abs(vt) * vt * t)
        return np.concatenate([(1 + eps) * t, -(w * ez + (1 + eps) * f)])

    def top(depth):
        vb = U - water(depth)
        weight = (WEIGHT["mass"] - RHO * WEIGHT["volume"]) * G
        F0 = -weight * ez + 0.5 * RHO * WEIGHT["drag_area"] * np.linalg.norm(vb) * vb
        y0 = np.concatenate([[0.0, 0.0, depth], F0])
        return solve_ivp(rhs, (0, ROPE["length"]), y0, rtol=1e-11, atol=1e-9).y[:, -1]

    depth = brentq(lambda z: top(z)[2], 10.0, ROPE["length"], xtol=1e-10)
    end = top(depth)
    return np.array([0.0, 0.0, depth]) - end[:3], float(np.linalg.norm(end[3:]))


def test_sheared_tow_converges_to_the_continuous_cable_at_second_order():
    body, tension = continuous_solution()
    counts, errors = (10, 20, 40, 80), []
    for n in counts:
        res = solve_steady(build_system(towed(n)))
        position = np.linalg.norm(res.body_position - res.tow_point - body) / ROPE["length"]
        errors.append(max(position, abs(res.tension_tow_point / tension - 1)))
    rate = -np.polyfit(np.log(counts), np.log(errors), 1)[0]
    assert 1.8 < rate < 2.2, (errors, rate)  # linear elements: second order in h
    assert errors[-1] < 0.3e-2  # the bar: the refined FEM within 0.3 %
    assert abs(body[1]) > 0.05 * ROPE["length"]  # the shear does move the body sideways


def test_a_cross_current_reversing_with_depth_bends_the_cable_across_the_track():
    # plan view: the upper cable is carried with the surface current (to starboard), the
    # lower cable and the body with the deep one (to port): the cable crosses the track
    table = {"depth": [0.0, 80.0, 200.0, 400.0], "x": [0.0] * 4, "y": [0.8, 0.5, -0.8, -1.0]}
    res = solve_steady(build_system(towed(40, table)))
    y = res.nodes[:, 1] - res.tow_point[1]
    upper = y[1:10]  # the top quarter of the cable
    assert upper.max() > 1.0 and y[-1] < -1.0, y
    crossing = np.flatnonzero(np.diff(np.sign(y[1:])))
    assert crossing.size == 1  # once, between the two layers


def test_a_uniform_profile_is_the_uniform_current():
    uniform = make(environment={"current": [0.3, -0.4, 0.0]})
    table = {"depth": [0.0, 100.0, 300.0], "x": [0.3] * 3, "y": [-0.4] * 3}
    a = solve_steady(build_system(uniform))
    b = solve_steady(build_system(make(environment={"current_profile": table})))
    # the same equations up to the order of floating-point operations: round-off of the
    # positions (~1e-16 of 300 m, amplified by Newton's conditioning)
    np.testing.assert_allclose(b.nodes, a.nodes, rtol=0, atol=1e-9)
    np.testing.assert_allclose(b.body_euler, a.body_euler, rtol=0, atol=1e-12)


def test_scale_and_rotation_are_parameters_of_one_built_model():
    system = build_system(towed(20))
    base = solve_steady(system)
    still = solve_steady(system, p=system.with_parameters(environment__current_profile__scale=0.0))
    calm = solve_steady(build_system(make(cable={"sections": [ROPE | {"elements": 20}]},
                                          body=WEIGHT, tow={"type": "straight",
                                          "speed_knots": SPEED / KNOT})))  # fmt: skip
    np.testing.assert_allclose(still.nodes, calm.nodes, atol=1e-9)
    turned = system.with_parameters(environment__current_profile__rotation_deg=90.0)
    np.testing.assert_allclose(system.current(turned, 100.0)[:2],
                               [-system.current(None, 100.0)[1], system.current(None, 100.0)[0]],
                               atol=1e-15)  # fmt: skip
    assert abs(solve_steady(system, p=turned).body_position[1] - base.body_position[1]) > 1.0


def test_speed_and_direction_rows_give_the_same_current_as_components():
    towards = {"depth": [0.0, 200.0], "speed": [0.5, 1.0], "towards_deg": [90.0, 180.0]}
    coming = {"depth": [0.0, 200.0], "speed": [0.5, 1.0], "from_deg": [270.0, 0.0]}
    parts = {"depth": [0.0, 200.0], "x": [0.0, -1.0], "y": [0.5, 0.0]}
    for table in (towards, coming):
        a = build_system(make(environment={"current_profile": table}))
        b = build_system(make(environment={"current_profile": parts}))
        for z in (0.0, 80.0, 200.0, 500.0):
            np.testing.assert_allclose(a.current(None, z), b.current(None, z), atol=1e-15)


def test_interpolation_is_monotone_c1_and_constant_beyond_the_table():
    system = build_system(towed(4))
    z = np.linspace(-20.0, 400.0, 4201)
    c = np.array([system.current(None, d)[:2] for d in z])
    rows = np.array([SHEAR["x"], SHEAR["y"]]).T
    for k, d in enumerate(SHEAR["depth"]):
        np.testing.assert_allclose(system.current(None, d)[:2], rows[k], atol=1e-15)
    assert np.all(np.diff(c[:, 0]) <= 1e-15) and np.all(np.diff(c[:, 1]) <= 1e-15)  # no overshoot
    assert np.abs(c[z <= 0] - rows[0]).max() < 1e-15  # above the first row
    assert np.abs(c[z >= 300] - rows[-1]).max() < 1e-15  # below the last
    slope = np.diff(c, axis=0) / np.diff(z)[:, None]
    # C1: adjacent slopes 0.1 m apart differ by at most |c''| 0.1 m, |c''| <= 6 |dc| / h^2
    # = 6 x 0.4 / 60^2 on this table: 6.7e-5; a kink would jump by a secant's ~3e-3 1/s
    assert np.abs(np.diff(slope, axis=0)).max() < 1e-4


def test_a_run_from_the_sheared_steady_tow_stays_in_it():
    # the steady state in the profile is an equilibrium of the dynamics as well
    system = build_system(towed(12))
    run = simulate(system, duration=20.0, dt=0.5, backend="vm")
    assert (
        np.abs(run.body_position - run.body_position[0] - run.tow_point + run.tow_point[0]).max()
        < 1e-6
    )


@pytest.mark.parametrize(
    "table, message",
    [
        ({"depth": [0.0, 50.0, 40.0], "x": [0, 0, 0], "y": [0, 0, 0]}, "must increase strictly"),
        ({"depth": [0.0, 50.0], "x": [0.0, 0.1]}, "give x and y"),
        ({"depth": [0.0, 50.0], "x": [0.0], "y": [0.0, 0.1]}, "x has 1 rows"),
        (
            {"depth": [0.0, 50.0], "speed": [0.1, 0.2], "towards_deg": [0, 0], "from_deg": [0, 0]},
            "give x and y",
        ),  # fmt: skip
        ({"depth": [-5.0, 50.0], "x": [0, 0], "y": [0, 0]}, "greater than or equal to 0"),
    ],
)
def test_bad_profiles_are_refused_with_the_field_and_rule(table, message):
    with pytest.raises(ScenarioError, match=message):
        make(environment={"current_profile": table})


def test_a_profile_and_a_uniform_current_together_are_refused():
    table = {"depth": [0.0, 50.0], "x": [0.1, 0.1], "y": [0.0, 0.0]}
    with pytest.raises(ScenarioError, match="not both"):
        make(environment={"current": [0.1, 0.0, 0.0], "current_profile": table})


def test_a_profile_scaled_in_the_scenario_is_the_same_model_with_another_p():
    from towopt.system import structure_key

    doubled = dict(SHEAR, scale=2.0)
    a, b = towed(20), towed(20, doubled)
    assert structure_key(a) == structure_key(b)  # a sweep over the scale shares one model
    system = build_system(a)
    p = system.with_parameters(environment__current_profile__scale=2.0)
    shared = solve_steady(system, p=p)
    own = solve_steady(build_system(b))
    np.testing.assert_allclose(shared.nodes, own.nodes, atol=1e-9)
