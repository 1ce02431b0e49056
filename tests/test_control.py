"""Feedback control on the full model (docs/model.md §10.7): the plant, the LQR depth keeper
and the receding-horizon controller, checked against the steady solver and against the
Galilean invariance of a uniform current."""

import dataclasses
import math

import numpy as np
import pytest

from towopt import build_system, linearize, load_scenario, parse_scenario, solve_steady
from towopt.control import (
    Command,
    DepthKeeper,
    ModelPredictiveController,
    Plant,
    closed_loop,
    current_change,
)
from towopt.ocp import Winch
from towopt.scenario import read_toml
from towopt.steady import solve_steady_turn

SCENARIO = "scenarios/paper/cable125_straight.toml"
CURRENT = -0.3  # [m/s] a head current, unknown to the controllers
ONSET, RAMP = 20.0, 20.0  # [s]


@pytest.fixture(scope="module")
def system():
    return build_system(load_scenario(SCENARIO))


MARGIN = 10.0
"""A transient's slowest mode may carry more than the disturbance's size (participation),
and the plant is nonlinear: what is left of it is bounded by MARGIN x e^(-rate t)."""


def decay_bound(rate: float, elapsed: float) -> float:
    """What is left of a unit transient after `elapsed` [s] at decay `rate` [1/s]."""
    return MARGIN * math.exp(-rate * elapsed)


def test_a_plant_turning_at_a_constant_rate_settles_into_the_steady_turn(system):
    """Commanded to a constant turn rate, the plant's body ends where the steady-turn solver
    (Newton in the rotating frame, §6.2) puts it, with Newmark's second-order error."""
    U = solve_steady(system).speed
    r = math.radians(0.5)
    command = Command(np.array([0.0, 20.0]), np.array([U, U]), np.array([0.0, r]), np.zeros(2))
    turn = solve_steady_turn(system, U / r)
    change = turn.depth - solve_steady(system).depth
    assert abs(change) > 0.05  # the turn changes the depth measurably
    errors = []
    for dt in (0.5, 0.25):
        plant = Plant(system, dt=dt)
        plant.advance(command, 400.0)  # the slowest mode decays at 0.067 1/s: 380 s is e^-25
        # the heading of linear commands is exact
        assert plant.ship[2] == pytest.approx(r * (400.0 - 10.0), rel=1e-12)
        errors.append(abs(plant.body_position[2] - turn.depth))
        radius = np.linalg.norm(plant.body_position[:2] - _centre(plant, r))
        # the trapezoid's chords are short by (r dt)^2 / 12 = 1.6e-6 at dt 0.5 s: x 6
        assert radius == pytest.approx(turn.body_turning_radius, rel=1e-5)
    assert errors[0] < 1e-4 * abs(change)
    assert 3.0 < errors[0] / errors[1] < 5.0  # second order: 4


def _centre(plant, r):
    """The centre of the ship's circle [m] from its state (turning to starboard)."""
    psi, U = plant.ship[2], plant.controls[0]
    return plant.ship[:2] + U / r * np.array([-math.sin(psi), math.cos(psi)])


def test_the_depth_keeper_removes_an_unknown_currents_offset(system):
    """The LQR with integral action ends at the target depth and at the ground speed that
    restores the old speed through the water (Galilean invariance); held at the old speed,
    the same plant ends off the target by the steady tows' difference."""
    disturbance = current_change(system, [CURRENT, 0, 0], ONSET, RAMP)
    model = linearize(system)
    keeper = DepthKeeper(system, model, update=1.0, integral_time=20.0)
    rate = -np.max(keeper.closed_loop_eigenvalues.real)
    assert rate > 0
    duration = ONSET + RAMP + 8.0 / rate
    run = closed_loop(Plant(system, dt=0.5, disturbance=disturbance), keeper, duration)
    z0, U0 = run.body_depth[0], np.linalg.norm(run.tow_point_velocity[0])
    left = decay_bound(rate, duration - ONSET - RAMP)
    # held at the old speed, the plant settles as its open-loop modes decay (the heading's
    # zero eigenvalue aside) into the steady tow in the current
    free = np.sort(-model.eigenvalues.real)
    held = Plant(system, dt=0.5, disturbance=disturbance)
    held.advance(Command([0.0], [U0], [0.0], [0.0]), duration)
    offset = solve_steady(system, p=disturbance(duration, system.parameters)).depth - z0
    assert abs(offset) > 0.5  # the current matters
    settled = decay_bound(free[free > 1e-9][0], duration - ONSET - RAMP)
    assert held.body_position[2] - z0 == pytest.approx(offset, abs=settled * abs(offset))
    assert abs(run.body_depth[-1] - z0) < left * abs(offset)
    speed = np.linalg.norm(run.tow_point_velocity[-1])
    assert speed == pytest.approx(U0 + CURRENT, abs=left * abs(CURRENT))


@pytest.fixture(scope="module")
def tracking(system):
    """A depth-keeping problem by speed (winch held) over a 60 s horizon, 12 intervals."""
    z0 = solve_steady(system).depth
    problem = Winch(
        duration=60.0,
        intervals=12,
        optimize_speed=True,
        payout_max=0.0,
        hills=(),
        seabed_depth=z0 + 30.0,
        altitude=30.0,
        clearance=5.0,
    )
    return problem, z0


def test_the_mpc_predicts_the_plant_it_commands(system, tracking):
    """With no disturbance and the plant stepping at the horizon's interval, each update's
    predicted body depth at the next update is the plant's there: the state the controller
    starts from and the command it gives are those the plant has and takes. They differ
    only in the tow point's acceleration (the plant's is the derivative of its velocity
    within a step, the transcription's is tied to it by the trapezoidal rule, §10.3):
    within 1 mm over a 2 m depth change (0.05 %)."""
    problem, z0 = tracking
    problem = dataclasses.replace(problem, seabed_depth=z0 + 30.0 - 2.0)  # 2 m shallower
    mpc = ModelPredictiveController(system, problem, update=10.0, integral_time=None)
    run = closed_loop(Plant(system, dt=5.0), mpc, 60.0)
    log = mpc.log
    assert all(log["success"])
    assert run.body_depth[-1] - z0 == pytest.approx(-2.0, abs=0.05)  # it got there
    measured = np.interp(np.array(log["time"][1:]), run.time, run.body_depth)
    np.testing.assert_allclose(log["predicted"][:-1], measured, atol=1e-3)


def test_the_mpc_with_integral_action_removes_the_offset_that_without_it_stays(system, tracking):
    """Under an unknown head current the MPC without integral action leaves an offset (its
    model's tow settles elsewhere than the plant's); with it, the depth error goes and the
    ground speed restores the speed through the water."""
    problem, z0 = tracking
    disturbance = current_change(system, [CURRENT, 0, 0], ONSET, RAMP)
    U0 = np.linalg.norm(solve_steady(system).velocity)
    offset = solve_steady(system, p=disturbance(1e9, system.parameters)).depth - z0
    assert abs(offset) > 0.5  # the current matters
    ends = {}
    integral_time, duration = 20.0, 300.0
    for integral in (None, integral_time):
        mpc = ModelPredictiveController(system, problem, update=5.0, integral_time=integral)
        run = closed_loop(Plant(system, dt=0.5, disturbance=disturbance), mpc, duration)
        assert all(mpc.log["success"])
        ends[integral] = run
    plain, trimmed = ends[None], ends[integral_time]
    # the trim loop decays at 1/T_i x the share of a trim the MPC passes to the plant's
    # depth, >= 1/2 here (alone the MPC leaves 20 % of the offset)
    left = decay_bound(0.5 / integral_time, duration - ONSET - RAMP)
    assert abs(trimmed.body_depth[-1] - z0) < left * abs(offset)
    # without it an offset stays, still as large 50 s earlier (settled, not decaying)
    stays = plain.body_depth[-1] - z0
    before = np.interp(duration - 50.0, plain.time, plain.body_depth) - z0
    assert abs(stays) > 0.01 * abs(offset) and stays == pytest.approx(before, rel=0.01)
    speed = np.linalg.norm(trimmed.tow_point_velocity[-1])
    assert speed == pytest.approx(U0 + CURRENT, abs=left * abs(CURRENT))


def test_the_mpc_tracks_the_scenarios_own_seabed_when_it_has_one():
    """A scenario's [environment.seabed] replaces the problem's flat depth and hills (as in
    plans, §10.4): the target under any X is that seabed's depth less the altitude."""
    data = read_toml(SCENARIO, "[cable], [body], [tow]")
    data["environment"] = {**data.get("environment", {}), "seabed": {"depth": 200.0}}
    system = build_system(parse_scenario(data, "bed", "scenarios/paper"))
    problem = Winch(duration=10.0, intervals=2, hills=((0.0, 80.0, 300.0),), altitude=30.0)
    mpc = ModelPredictiveController(system, problem, update=5.0)
    for x in (-100.0, 0.0, 500.0):
        assert mpc.target_depth(x) == pytest.approx(200.0 - 30.0, rel=1e-12)
