"""The seabed (docs/model.md §2.8): a line laid on the bed against MoorPy's catenary with
seabed contact, a towed body that sinks onto the bed and rests on it, and bad input."""

import numpy as np
import pytest

from towopt import ScenarioError, build_system, parse_scenario, simulate, solve_steady
from towopt.scenario import read_toml

from .conftest import make

moorpy = pytest.importorskip("moorpy", reason="MoorPy is the reference (test extra)")

RHO, G = 1025.0, 9.81
DEPTH, SPAN, LENGTH = 200.0, 600.0, 700.0  # fairlead at the surface, anchor on the bed
CHAIN = {"length": LENGTH, "diameter": 0.1, "mass_per_length": 100.0, "axial_stiffness": 5e8}
STIFF_BED = 1.0e6  # [N/m^2]: sinks the grounded line w / k = 0.9 mm, 5e-6 of the depth


def laid_line(n):
    section = CHAIN | {"elements": n, "drag": {"law": "crossflow", "normal": 1.2, "tangential": 0}}
    sc = make(
        cable={"sections": [section]},
        body={"type": "fixed", "position": [SPAN, 0.0, DEPTH]},
        tow={"type": "fixed", "position": [0.0, 0.0, 0.0]},
        environment={"seabed": {"depth": DEPTH, "stiffness": STIFF_BED}},
    )
    return solve_steady(build_system(sc))


@pytest.mark.parametrize("n", [50, 100, 200])
def test_a_line_on_the_bed_matches_moorpys_catenary_with_seabed(n):
    from moorpy.Catenary import catenary

    w = (CHAIN["mass_per_length"] - RHO * np.pi * CHAIN["diameter"] ** 2 / 4) * G
    ea = CHAIN["axial_stiffness"]
    # MoorPy: end A the anchor, end B the fairlead XF, ZF (up) away; frictionless (CB = 0)
    _, _, hb, vb, info = catenary(SPAN, DEPTH, LENGTH, ea, w, CB=0.0, Tol=1e-10, MaxIter=200)
    grounded = info["LBot"]
    touchdown = SPAN - grounded * (1 - hb / ea)  # the grounded part stretched by H / EA
    res = laid_line(n)
    H, V = res.tow_point_force[0], res.tow_point_force[2]
    assert H == pytest.approx(-hb, rel=0.5e-2) and V == pytest.approx(-vb, rel=0.5e-2)
    # touchdown from the shape: near it the suspended line is the parabola
    # gap = w (x_td - x)^2 / 2H over the bed, so each node gives x_td = x + sqrt(2 H gap / w)
    gap = DEPTH - res.nodes[:, 2]
    near = (gap > 0.05) & (gap < 5.0)
    estimate = res.nodes[near, 0] + np.sqrt(2 * H * gap[near] / w)
    assert abs(estimate[-1] - touchdown) < 0.5e-2 * grounded
    assert grounded > 0.5 * LENGTH  # a real grounded length, not a grazing touch


def test_a_bed_below_everything_changes_nothing():
    deep = solve_steady(build_system(make(environment={"seabed": {"depth": 2000.0}})))
    free = solve_steady(build_system(make()))
    np.testing.assert_allclose(deep.nodes, free.nodes, rtol=0, atol=1e-9)


def test_a_body_that_sinks_when_the_ship_stops_comes_to_rest_on_the_bed():
    # the paper system at 5 kn stops dead; the body sinks 15 m onto a bed at 400 m. The
    # landing releases the cable's stretch: generalized-alpha's high-frequency dissipation
    # (rho_inf = 0.5) damps the axial waves it starts (docs/model.md §2.8)
    data = read_toml("scenarios/robustness/ship_stop_restart.toml", "a scenario")
    clearance = 0.5
    data["environment"] = {"seabed": {"depth": 400.0, "body_clearance": clearance}}
    data["tow"] |= {"speed_knots": 5.0, "ramp_time": 30.0}
    data["tow"]["speed_changes"] = [{"time": 30.0, "speed_knots": 0.0}]
    data["simulation"] |= {"integrator": "generalized-alpha", "rho_inf": 0.5}
    sc = parse_scenario(data, base_dir="scenarios/robustness")
    system = build_system(sc)
    run = simulate(system, duration=300.0, dt=0.1, backend="vm")
    assert run.complete, run.message
    assert run.body_depth[0] < 400.0 - clearance - 10.0  # it was towed well clear
    rest = run.body_depth[-30:] + clearance - 400.0  # the last 3 s: the penetration
    assert np.ptp(rest) < 1e-3  # at rest
    # resting, the bed carries at most the body's wet weight: p <= W / k_body = 3 cm
    P = system.view()
    wet = (P["body.mass"] - RHO * P["body.volume"]) * G
    assert 0.0 < rest[-1] <= wet / P["environment.seabed.body_stiffness"] + 1e-3
    assert rest[-1] < 0.05  # "a few centimetres"


@pytest.mark.parametrize(
    "seabed, message",
    [
        ({"depth": -10.0}, "greater than 0"),
        ({"depth": [300.0, 200.0]}, "needs x"),
        ({"depth": [300.0, 200.0], "x": [0.0, 0.0]}, "must increase strictly"),
        ({"depth": 300.0, "x": [0.0, 100.0]}, "x is for a depth table"),
        ({"depth": 300.0, "stiffness": 0.0}, "greater than 0"),
    ],
)
def test_bad_seabeds_are_refused_with_the_field_and_rule(seabed, message):
    with pytest.raises(ScenarioError, match=message):
        make(environment={"seabed": seabed})


def test_a_seabed_above_the_tow_point_is_refused():
    with pytest.raises(ScenarioError, match="not below the tow point"):
        make(environment={"seabed": {"depth": 5.0}}, tow={"type": "fixed", "position": [0, 0, 10]})


def test_a_level_bathymetry_table_is_the_flat_bed():
    flat = laid_line(50)
    section = CHAIN | {"elements": 50, "drag": {"law": "crossflow", "normal": 1.2, "tangential": 0}}
    table = {"depth": [DEPTH] * 3, "x": [-1000.0, 300.0, 2000.0], "stiffness": STIFF_BED}
    sc = make(
        cable={"sections": [section]},
        body={"type": "fixed", "position": [SPAN, 0.0, DEPTH]},
        tow={"type": "fixed", "position": [0.0, 0.0, 0.0]},
        environment={"seabed": table},
    )
    system = build_system(sc)
    np.testing.assert_allclose(system.seabed_depth([-5e3, 0.0, 450.0, 5e3]), DEPTH, rtol=0)
    np.testing.assert_allclose(solve_steady(system).nodes, flat.nodes, rtol=0, atol=1e-9)


def test_a_bathymetry_table_passes_its_rows_monotonically():
    table = {"depth": [300.0, 250.0, 250.0, 100.0], "x": [0.0, 500.0, 800.0, 1500.0]}
    system = build_system(make(environment={"seabed": table}))
    np.testing.assert_allclose(system.seabed_depth(table["x"]), table["depth"], rtol=0, atol=1e-12)
    x = np.linspace(-100.0, 1600.0, 1701)
    depth = system.seabed_depth(x)
    assert np.all(np.diff(depth) <= 1e-12)  # no overshoot: rises, levels, rises
    assert depth.max() == 300.0 and depth.min() == 100.0


def test_the_winch_problem_follows_the_scenarios_own_bathymetry():
    import casadi as ca

    from towopt import load_scenario
    from towopt.ocp import Winch, transcribe

    sc = load_scenario("scenarios/paper/cable125_straight.toml")
    table = {"depth": [260.0, 200.0, 230.0], "x": [-200.0, 100.0, 400.0]}
    environment = sc.environment.model_copy(update={"seabed": make(
        environment={"seabed": table}).environment.seabed})  # fmt: skip
    system = build_system(sc.model_copy(update={"environment": environment}))
    nlp = transcribe(system, Winch(intervals=6, duration=30.0), system.parameters)
    x = ca.DM([-300.0, 0.0, 100.0, 250.0, 900.0]).T
    np.testing.assert_allclose(
        np.array(nlp.bed(x)).ravel(), system.seabed_depth(np.array(x).ravel()), rtol=0
    )


def test_a_towed_body_whose_cable_reaches_the_bed_is_found_resting_on_it():
    # 700 m of light cable behind the paper body at 6.7 kn: in deep water the body tows at
    # 655 m; over a bed at 440 m it must rest on the bed. The static hang the continuation
    # used to start from piles the cable on the bed, where nothing holds it sideways (NaN
    # before); the solve now starts in water too deep to touch and raises the bed
    # (docs/model.md §6.4; found by the robustness campaign)
    wire = {"name": "wire", "length": 700.0, "elements": 40, "diameter": 0.03}
    wire |= {"mass_per_length": 0.9, "axial_stiffness": 2e6}
    wire |= {"drag": {"law": "fairing", "scale": 0.15}}

    def tow(environment):
        return parse_scenario(
            {
                "environment": environment,
                "cable": {"sections": [wire]},
                "body": {"type": "rigid", "preset": "paper"},
                "tow": {"type": "straight", "speed_knots": 6.7},
            }
        )

    deep = solve_steady(build_system(tow({})))
    assert deep.depth > 440.0 + 100.0  # the bed is in the way
    system = build_system(tow({"seabed": {"depth": 440.0}}))
    res = solve_steady(system)  # raises if it does not converge
    # resting on it: sunk at most its wet weight over the contact stiffness (3 cm), the
    # cable rising from it, clear of the bed
    P = system.view()
    wet = (P["body.mass"] - RHO * P["body.volume"]) * G
    assert 0.0 < res.depth - 440.0 <= wet / P["environment.seabed.body_stiffness"] + 1e-3
    assert res.nodes[:-1, 2].max() < 440.0
    # held up by the bed, the body pulls less than it would hanging free below it
    assert res.tension_tow_point < deep.tension_tow_point


@pytest.mark.parametrize("n", [8, 20])
def test_a_slack_line_between_two_fixed_points_matches_moorpys_suspended_catenary(n):
    # 380 m of light line from a fixed point to an anchor 114 m across and 168 m down (1.8
    # times the span): a coarse slack line, which failed from the parabola guess before its
    # exact static chain was the start (docs/model.md §6.4; found by the campaign). The
    # fairlead force against MoorPy's fully suspended catenary (CB < 0: the anchor clear of
    # any bed), within the discretization error estimated from N -> 2N: second order, the
    # error at N is 4/3 of the change; at the coarse 8 elements a factor 2 for a mesh not
    # yet asymptotic
    from moorpy.Catenary import catenary

    line = {"name": "line", "length": 380.0, "diameter": 0.03, "mass_per_length": 0.9}
    line |= {"axial_stiffness": 2e6, "drag": {"law": "crossflow", "normal": 1.2, "tangential": 0}}
    w = (line["mass_per_length"] - RHO * np.pi * line["diameter"] ** 2 / 4) * G

    def fairlead(elements):
        sc = make(
            cable={"sections": [line | {"elements": elements}]},
            body={"type": "fixed", "position": [114.0, 0.0, 168.0]},
            tow={"type": "fixed", "position": [0.0, 0.0, 0.0]},
        )
        force = solve_steady(build_system(sc)).tow_point_force  # raises if not converged
        return np.array([force[0], force[2]])

    _, _, hb, vb, _ = catenary(114.0, 168.0, 380.0, 2e6, w, CB=-1000.0, Tol=1e-10, MaxIter=500)
    reference = -np.array([hb, vb])
    coarse, fine = fairlead(n), fairlead(2 * n)
    factor = 2.0 if n < 10 else 4 / 3
    assert np.all(np.abs(coarse - reference) <= factor * np.abs(coarse - fine) + 1e-9)
    assert np.all(np.abs(fine - reference) < np.abs(coarse - reference))  # converging on it
