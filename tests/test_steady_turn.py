"""Steady turn (docs/model.md §6): the equilibrium in the frame rotating with the ship equals the
state a long time-domain run on the same circle settles to."""

import numpy as np
import pytest

from towopt import (
    KNOT,
    SteadySolver,
    build_system,
    load_scenario,
    simulate,
    solve_steady,
    solve_steady_turn,
)

from .conftest import make

TURN = {
    "type": "turn",
    "speed_knots": 15.0,
    "radius": 1000.0,
    "angle_deg": 360.0,
    "turn_start": 0.0,
}


def test_long_run_on_a_circle_settles_to_the_steady_turn():
    system = build_system(make(tow=TURN))
    steady = solve_steady_turn(system, 1000.0, "starboard")
    assert steady.converged
    run = simulate(system, duration=800.0, dt=0.2, backend="vm")
    last = run.time > 750.0
    assert run.body_depth[last].mean() == pytest.approx(steady.depth, abs=0.1)
    assert run.tension_body[last].mean() == pytest.approx(steady.tension_body, rel=5e-3)
    assert run.tension_tow_point[last].mean() == pytest.approx(steady.tension_tow_point, rel=5e-3)
    centre = np.array([0.0, 1000.0])
    radius = np.hypot(*(run.body_position[last, :2] - centre).T).mean()
    assert radius == pytest.approx(steady.body_turning_radius, abs=0.5)


def test_port_turn_mirrors_starboard_and_straight_is_the_limit():
    system = build_system(make())
    solver = SteadySolver(system)
    stbd = solve_steady_turn(system, 800.0, "starboard", solver=solver)
    port = solve_steady_turn(system, 800.0, "port", solver=solver)
    np.testing.assert_allclose(port.nodes * [1, -1, 1], stbd.nodes, atol=1e-6)
    wide = solve_steady_turn(system, 1e7, "starboard", solver=solver)
    straight = solve_steady(system, solver=solver)
    assert wide.depth == pytest.approx(straight.depth, abs=1e-3)
    assert stbd.body_turning_radius < 800.0  # the long-cable body runs inside the ship's circle
    assert stbd.body_speed_through_water < 10 * KNOT


def test_cli_reports_the_turn(tmp_path):
    import json

    from .conftest import run_cli

    scenario = "scenarios/paper/cable460_straight.toml"
    out = run_cli("steady", scenario, "--turn-radius", "1000", "--turn", "port", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["turn_radius"] == pytest.approx(1000.0) and data["turn_rate"] < 0
    assert data["body_turning_radius"] < 1000.0 and data["body_speed_through_water"] > 0
    assert data["body"]["position"][1] < 0  # a port turn pulls the body to port


def test_paper_cables_have_steady_turns():
    for name in ("cable125_straight", "cable293_straight"):
        system = build_system(load_scenario(f"scenarios/paper/{name}.toml"))
        assert solve_steady_turn(system, 1000.0).converged
