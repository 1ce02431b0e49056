"""Ship-manoeuvre optimal control (docs/model.md §10) on a small problem: consistency with the
simulator and sensible optima."""

import math

import numpy as np
import pytest

from towopt import KNOT, build_system, load_scenario
from towopt.errors import OptimizationError, Status
from towopt.ocp import (
    BARRIER_STRATEGIES,
    Corridor,
    DecisionVector,
    DepthChange,
    Replay,
    ShipLimits,
    UTurn,
    Winch,
    load_problem,
    optimize,
    resimulate,
)
from towopt.towpath import start_velocity

SHORT = "scenarios/paper/cable125_straight.toml"
RELAX = 1e-8  # IPOPT's bound_relax_factor: bounds hold to 1e-8 max(1, |bound|)


def turn_time_bounds(limits):
    """A half turn under |r| <= r_max, |dr/dt| <= r'_max from and to r = 0 takes at least
    pi / r_max, and ramping up and down once costs r_max / r'_max more [s]."""
    r, ramp = limits.turn_rate_max, limits.turn_acceleration_max
    return math.pi / r, math.pi / r + r / ramp


@pytest.fixture(scope="module")
def system():
    return build_system(load_scenario(SHORT))


def _replay(system, n, T=120.0):
    t = np.linspace(0.0, T, n + 1)
    U0 = float(np.linalg.norm(start_velocity(system.scenario)))
    r = np.radians(0.5) * np.clip(t / 30.0, 0.0, 1.0)
    controls = np.column_stack([np.full(n + 1, U0), r])
    res = optimize(system, Replay(intervals=n, controls=controls, duration=T))
    assert res.ok, res.message
    return res, resimulate(system, res)


def test_with_the_controls_fixed_the_transcription_is_a_simulation(system):
    # the transcription is Newmark's on the same grid, the cable and the tow point alike: the
    # time integrator driven by the optimizer's tow point states reproduces it to the solvers'
    # tolerances, not just to discretization accuracy
    for n in (20, 40):
        res, sim = _replay(system, n)
        assert np.abs(sim.body_depth - res.body_depth).max() < 1e-6
        np.testing.assert_allclose(sim.q, res.q, atol=1e-6)
        assert res.ship[-1, 2] == pytest.approx(np.radians(0.5) * (120.0 - 15.0), rel=1e-6)


def test_fastest_uturn_converges_and_gets_faster_when_the_turn_rate_bound_is_relaxed(system):
    times = []
    for rate in (0.8, 1.2):
        limits = ShipLimits(turn_rate_max=math.radians(rate))
        res = optimize(system, UTurn(intervals=24, depth_band=2.0, limits=limits))
        assert res.ok, res.message
        assert res.ship[-1, 2] == pytest.approx(math.pi, abs=1e-6)
        assert np.all(np.abs(res.body_depth - res.body_depth[0]) <= 2.0 + 1e-6)
        assert np.abs(res.turn_rate).max() <= math.radians(rate) + RELAX
        # turning at the bound most of the way, the depth band never slowing it
        low, high = turn_time_bounds(limits)
        assert low <= res.final_time <= high
        times.append(res.final_time)
    assert times[1] < times[0]


def test_fastest_depth_change_by_speed_alone(system):
    res = optimize(system, DepthChange(depth_change=8.0, intervals=24))
    assert res.ok, res.message
    assert res.body_depth[-1] - res.body_depth[0] == pytest.approx(8.0, abs=1e-6)
    assert np.all(res.turn_rate == 0) and res.speed[-1] < res.speed[0]  # slow down to sink


def test_winch_follows_the_seabed_within_its_limits_and_replays_exactly(system):
    problem = Winch(
        intervals=60,
        duration=240.0,
        seabed_depth=200.0,
        hills=((700.0, 60.0, 250.0),),
        altitude=40.0,
        clearance=25.0,
        payout_max=0.8,
        length_bounds=(30.0, 400.0),
    )
    res = optimize(system, problem)
    assert res.ok, res.message
    ix = system.layout.body_position_index  # body X (CG)
    seabed = np.array([problem.seabed(float(x)) for x in res.q[:, ix]])  # under the body
    assert np.all(seabed - res.body_depth >= 25.0 - 1e-6)  # clearance kept
    assert np.abs(res.payout_rate).max() <= 0.8 + RELAX
    assert res.cable_length.min() >= 30.0 * (1 - RELAX)
    assert np.ptp(res.cable_length) > 5.0  # the winch works: hauls in over the hill
    sim = resimulate(system, res)
    assert sim.attrs["halvings"] == 0
    assert np.abs(sim.body_depth - res.body_depth).max() < 1e-6


def test_turn_within_a_corridor_slows_the_ship_to_keep_the_body_inside(system):
    ix = system.layout.body_position_index  # body X (CG)
    free = optimize(system, UTurn(intervals=24, depth_band=40.0))
    limit = free.q[:, ix].max() - 80.0  # the body overshot to here turning freely
    corridor = Corridor(intervals=24, depth_band=40.0, corridor_x=limit)
    inside = optimize(system, corridor)
    assert inside.ok, inside.message
    assert inside.q[:, ix].max() <= limit + 1e-6  # body X (CG) within the corridor
    assert inside.speed.min() < free.speed.min() - 0.5  # by slowing down: a tighter turn
    # the turn rate still limits: both take the rate-limited time, to IPOPT's tol (1e-8)
    # with a 100x margin
    low, high = turn_time_bounds(corridor.limits)
    assert low <= inside.final_time <= high
    assert inside.final_time == pytest.approx(free.final_time, rel=1e-6)


def test_a_solve_ipopt_does_not_finish_raises_or_returns_its_result(system):
    problem = UTurn(intervals=24, depth_band=2.0)
    with pytest.raises(OptimizationError, match="Maximum_Iterations_Exceeded") as caught:
        optimize(system, problem, max_iter=2)
    res = caught.value.result
    # max_iter for each barrier strategy optimize tries
    tries = len(BARRIER_STRATEGIES)
    assert res.status is Status.NOT_SOLVED and not res.ok and res.iterations == 2 * tries
    assert res.ipopt_status == "Maximum_Iterations_Exceeded"
    assert optimize(system, problem, max_iter=2, throw=False).message == res.message


def test_decision_vector_keeps_blocks_in_order_node_by_node():
    x = DecisionVector(3)
    x.scalar("T", 10.0, 20.0, guess=15.0)
    x.nodal("u", 2)
    x.bound("u", -1.0, 1.0, row=1)
    x.fix("u", [5.0, 6.0], node=0)
    x.guess("u", [[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])
    assert x.size == 7 and x.x.numel() == 7
    np.testing.assert_array_equal(x.lbx, [10, 5, 6, -np.inf, -1, -np.inf, -1])
    np.testing.assert_array_equal(x.ubx, [20, 5, 6, np.inf, 1, np.inf, 1])
    np.testing.assert_array_equal(x.x0, [15, 1, 2, 3, 4, 5, 6])
    parts = x.unpack(x.x0)
    assert parts["T"] == 15.0
    np.testing.assert_array_equal(parts["u"], [[1, 2], [3, 4], [5, 6]])


def test_problem_files_load_as_their_kinds():
    kinds = {"corridor_turn": Corridor, "fastest_dive": DepthChange}
    kinds |= {"fastest_uturn": UTurn, "terrain_following": Winch}
    for stem, kind in kinds.items():
        spec, problem = load_problem(f"scenarios/optimization/{stem}.toml")
        assert type(problem) is kind and problem.kind == spec.kind
    _, winch = load_problem("scenarios/optimization/terrain_following.toml")
    assert winch.length_bounds == (100.0, 800.0) and winch.hills == ((1800.0, 80.0, 400.0),)
    _, turn = load_problem("scenarios/optimization/fastest_uturn.toml")
    assert turn.heading_change == pytest.approx(math.pi) and turn.limits.speed_min == 4.0 * KNOT
