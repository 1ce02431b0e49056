"""Ship-manoeuvre optimal control (docs/model.md §10) on a small problem: consistency with the
simulator and sensible optima."""

import contextlib
import ctypes
import math
import platform
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from towopt import KNOT, build_system, load_scenario, solve_steady, solve_steady_turn
from towopt.compile import find_compiler
from towopt.errors import InputError, OptimizationError, Status
from towopt.ocp import (
    BARRIER_STRATEGIES,
    GLIBC_THRESHOLD,
    HEAP_KEPT,
    RATE_WEIGHT,
    Corridor,
    DecisionVector,
    DepthChange,
    Replay,
    ShipLimits,
    UTurn,
    Winch,
    _allocator_thresholds,
    _casadi_blas,
    _controls_path,
    derivatives_backend,
    fly,
    kkt_runtime,
    load_problem,
    node_derivatives_cached,
    optimize,
    resimulate,
    steady_tows,
    structured_derivatives,
    transcribe,
)
from towopt.towpath import start_velocity

SHORT = "scenarios/paper/cable125_straight.toml"
RELAX = 1e-8  # IPOPT's bound_relax_factor: bounds hold to 1e-8 max(1, |bound|)


def least_turn_time(limits):
    """A half turn under |r| <= r_max, |dr/dt| <= r'_max from and to r = 0 takes at least
    pi / r_max + r_max / r'_max [s]: the turn at the full rate, and ramping up and down; with
    the limits as IPOPT holds them (relaxed by RELAX, about 3e-4 s less at 1 deg/s)."""
    r, ramp = limits.turn_rate_max + RELAX, limits.turn_acceleration_max + RELAX
    return math.pi / r + r / ramp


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


def test_the_shipped_short_cable_uturn_replays_without_halvings(system):
    # at its 5.2 s intervals a step may need more than the runs' 25 Newton iterations from
    # the last acceleration (two did, on an earlier formulation's plan); halved, it would
    # take the tow point between nodes: the replay allows REPLAY_NEWTON, so it reproduces
    # the plan to the solvers' tolerances
    _, problem = load_problem("scenarios/optimization/fastest_uturn_short_cable.toml")
    res = optimize(system, problem)
    sim = resimulate(system, res)
    assert sim.attrs["halvings"] == 0
    assert np.abs(sim.body_depth - res.body_depth).max() < 1e-6


def assert_settled(system, res, problem):
    """Every position row of the plan's last state within settle_distance of the steady tow
    at its final speed and course (solved by the steady solver with the tow point where the
    ship ends), every velocity within settle_rate of that tow's; both to IPOPT's constraint
    tolerance (its constr_viol_tol, 1e-4)."""
    U, psi = res.speed[-1], res.ship[-1, 2]
    velocity = [U * math.cos(psi), U * math.sin(psi), 0.0]
    steady = solve_steady(system, velocity, tow_point=[*res.ship[-1, :2], 0.0], guess=res.q[-1])
    rows = np.flatnonzero(system.layout.translation_matrix().any(axis=1))
    assert np.max(np.abs(res.q[-1] - steady.q)[rows]) <= problem.settle_distance + 1e-4
    moving = res.v[-1] - system.translation_velocity(velocity)
    assert np.max(np.abs(moving[rows])) <= problem.settle_rate + 1e-4


def _flown_error(system, res, flown):
    """The largest difference in body depth [m] between the plan and the plan flown."""
    return np.max(np.abs(np.interp(res.time, flown.time, flown.body_depth) - res.body_depth))


def test_fastest_uturn_ends_on_the_reciprocal_course_steady_and_settled(system):
    times = []
    for rate in (0.8, 1.2):
        limits = ShipLimits(turn_rate_max=math.radians(rate))
        problem = UTurn(intervals=24, depth_band=2.0, limits=limits)
        res = optimize(system, problem)
        assert res.ok, res.message
        assert res.ship[-1, 2] == pytest.approx(math.pi, abs=1e-6)
        assert np.all(np.abs(res.body_depth - res.body_depth[0]) <= 2.0 + 1e-6)
        assert np.abs(res.turn_rate).max() <= math.radians(rate) + RELAX
        # it ends on its course, unaccelerated: no turn and no tow-point acceleration at
        # the end (to IPOPT's tolerance), so the least time of such a turn is a bound
        assert res.turn_rate[-1] == pytest.approx(0.0, abs=1e-9)
        np.testing.assert_allclose(res.tow_acceleration[-1], 0.0, atol=1e-8)
        assert res.final_time >= least_turn_time(limits)
        # settled, within the stated tolerances, near the steady tow of the final speed and
        # course, here solved on its own by the steady solver
        assert_settled(system, res, problem)
        # and it stays settled: flown on straight for 300 s past the end, the body keeps to
        # the depth band, but for the distance it may still have to go to its steady place
        # and the transcription's own error (the plan against the plan flown at h / 10)
        flown = fly(system, res, after=300.0)
        after = flown.time > res.final_time
        error = _flown_error(system, res, flown)
        assert error < 0.5  # a quarter of the band, so the drift check below means something
        drift = np.abs(flown.body_depth[after] - res.body_depth[0])
        assert np.max(drift) <= 2.0 + problem.settle_distance + error
        times.append(res.final_time)
    assert times[1] < times[0]


def _turn_speed_and_depths(model, problem):
    """(U0, the warm start's turn speed, z0, depth of the steady turn at speed U [m])."""
    rate = 0.5 * problem.limits.turn_rate_max
    U0 = float(np.linalg.norm(start_velocity(model.scenario)))

    def turn_depth(U):
        return solve_steady_turn(model, U / rate, "starboard", [U, 0.0, 0.0]).depth

    U = problem.turn_speed(U0, rate, steady_tows(model, model.parameters))
    return U0, U, solve_steady(model, [U0, 0.0, 0.0]).depth, turn_depth


def test_the_uturn_warm_start_turns_at_the_speed_whose_steady_turn_holds_the_depth(system):
    # a turn sinks the body and speed raises it (docs/model.md §10.3): the warm start's
    # speed, checked against steady turns solved here on their own
    problem = UTurn(depth_band=2.0)
    # the 460 m cable, whose turn at U0 sinks the body 8 m, below the band: brentq stops
    # within 1e-3 m/s of the root, so the depth is held to 1e-3 m/s x d(depth)/dU (that
    # slope a finite difference of turns)
    long = build_system(load_scenario("scenarios/paper/cable460_straight.toml"))
    U0, U, z0, turn_depth = _turn_speed_and_depths(long, problem)
    assert turn_depth(U0) - z0 > problem.depth_band
    assert U0 < U < problem.limits.speed_max
    slope = abs(turn_depth(U + 0.01) - turn_depth(U - 0.01)) / 0.02
    assert abs(turn_depth(U) - z0) <= 1e-3 * slope
    # the 125 m cable, whose turn sinks it 0.09 m, within the band: U0 kept
    U0, U, z0, turn_depth = _turn_speed_and_depths(system, problem)
    assert 0 < turn_depth(U0) - z0 <= problem.depth_band
    assert U == U0


def test_fastest_depth_change_ends_in_the_steady_tow_at_the_new_depth(system):
    problem = DepthChange(depth_change=8.0, intervals=24)
    res = optimize(system, problem)
    assert res.ok, res.message
    target = res.body_depth[0] + 8.0
    # the end conditions hold to IPOPT's constraint tolerance (its constr_viol_tol, 1e-4)
    assert res.body_depth[-1] == pytest.approx(target, abs=1e-4)
    assert np.all(res.turn_rate == 0) and res.speed[-1] < res.speed[0]  # slow down to sink
    # at the final speed the steady tow, solved on its own, has the body at the new depth:
    # the plan ends in it rather than passing through the depth; flown on, it stays there
    steady = solve_steady(system, [res.speed[-1], 0.0, 0.0])
    assert steady.depth == pytest.approx(target, abs=1e-4)
    assert_settled(system, res, problem)
    flown = fly(system, res, after=300.0)
    error = _flown_error(system, res, flown)
    after = flown.time > res.final_time
    assert np.max(np.abs(flown.body_depth[after] - target)) <= problem.settle_distance + error


def test_a_manoeuvre_guesses_its_end_as_the_steady_tow_at_the_warm_starts_final_course(system):
    # the guess of the steady tow a U-turn ends in is an equilibrium (R = 0 at zero
    # acceleration, translating with the ship) at the warm start's final speed and course,
    # to the steady solver's tolerance (steady.TOLERANCE x the force scale, below 1 mN
    # here); the warm start's last state, still swinging, is not
    nlp = transcribe(system, UTurn(intervals=24, depth_band=2.0), system.parameters)
    guess = nlp.x.unpack(nlp.x.x0)
    U, psi = guess["controls"][-1, 0], guess["ship"][-1, 2]
    velocity = [U * math.cos(psi), U * math.sin(psi), 0.0]
    tow = [*guess["ship"][-1, :2], 0.0, *velocity, 0.0, 0.0, 0.0]
    still = system.translation_velocity(velocity)

    def imbalance(q):  # [N]
        R = system.residual(q, still, np.zeros(system.nq), tow, system.parameters)
        return float(np.abs(np.array(R)).max())

    assert imbalance(guess["steady_end"][0]) < 1e-3
    # (the premise: 374 N here, so the first assertion tells the two guesses apart)
    assert imbalance(guess["q"][-1]) > 1.0
    # the corridor keeps the last state as its guess (docs/model.md §10.3)
    corridor = transcribe(system, Corridor(intervals=24, depth_band=2.0), system.parameters)
    guess = corridor.x.unpack(corridor.x.x0)
    np.testing.assert_array_equal(guess["steady_end"][0], guess["q"][-1])


def test_the_fastest_uturns_speed_does_not_chatter_between_its_limits(system):
    # where the depth band is active, minimizing T alone made the speed switch between its
    # acceleration limits at every node (a gain of the grid: docs/model.md §10.4; 24 such
    # reversals at 48 intervals, 66 at 96, by hand); with the rate penalty a reversal from
    # one limit to the other is rare: a bang-bang optimum switches a few times, so at most 2
    def reversals(rate_weight):
        problem = UTurn(intervals=48, depth_band=2.0, rate_weight=rate_weight)
        res = optimize(system, problem)
        rate = np.diff(res.speed) / np.diff(res.time) / problem.limits.acceleration_max
        at_limits = (np.abs(rate[1:]) > 0.9) & (np.abs(rate[:-1]) > 0.9)
        return np.sum(at_limits & (rate[1:] * rate[:-1] < 0))

    assert reversals(RATE_WEIGHT) <= 2
    assert reversals(0.0) > 2  # the premise: without the penalty (a problem file's 0) it chatters


def test_the_plan_flown_converges_to_the_plan_at_second_order(system):
    # the transcription is Newmark's trapezoid, with the tow point's state by the same rule
    # from linear controls: second order, so the depth error against the plan flown at a
    # tenth of the step (whose own error is a hundredth of the plan's) falls 4x per
    # doubling. Bound 3 per doubling: first order (2x) fails it by 1.5x; second order passes
    # with 25 % for the higher-order terms (the old spline path, first order at t = 0, and
    # the old chattering speed both fail it from 48 to 96 intervals)
    errors = []
    for n in (24, 48, 96):
        res = optimize(system, UTurn(intervals=n, depth_band=2.0))
        errors.append(_flown_error(system, res, fly(system, res)))
    assert errors[0] / errors[1] > 3.0 and errors[1] / errors[2] > 3.0, errors


def test_the_path_of_the_controls_starts_at_the_start_speed_and_is_consistent():
    # the ship path `fly` runs on: at t = 0 the start velocity exactly (the steady start is
    # solved at it; the spline through the positions it replaces was 1.8e-3 m/s off), and in
    # each interval its velocity and acceleration the time derivatives of its position and
    # velocity: central differences over its samples (h_s = 0.25 s), exact to h_s^2 / 4
    # times the jerk, ~1e-5 m/s here
    t = np.linspace(0.0, 100.0, 21)
    speed = 5.0 + 0.02 * t - 1e-4 * t**2  # [m/s]
    rate = np.radians(1.0) * np.sin(t / 30.0)  # [rad/s]
    path = _controls_path(np.column_stack([speed, rate]), 100.0)

    def state(time):
        return [np.ravel(part) for part in path.state(time)]

    np.testing.assert_allclose(state(0.0)[1], [5.0, 0.0, 0.0], atol=1e-12)
    hs = 0.25
    for middle in t[:-1] + 2.5:  # the samples on either side lie in the same interval
        (x0, v0, _), (_, v1, a1), (x2, v2, _) = (state(middle + d) for d in (-hs, 0.0, hs))
        np.testing.assert_allclose((x2 - x0) / (2 * hs), v1, atol=1e-4)
        np.testing.assert_allclose((v2 - v0) / (2 * hs), a1, atol=1e-4)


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
    # body X (CG) within the corridor: the bound relaxed by RELAX, and IPOPT's tol, 1e-8
    assert inside.q[:, ix].max() <= limit + RELAX * max(1.0, abs(limit)) + 1e-8
    assert inside.speed.min() < free.speed.min() - 0.5  # by slowing down: a tighter turn
    # the turn rate still limits: at least the rate-limited time with its ramps, and the
    # corridor, a constraint more, cannot make the objective (T and the rate penalty)
    # better (to IPOPT's tol, 1e-8, x 100)
    assert inside.final_time >= least_turn_time(corridor.limits)
    assert inside.objective >= free.objective * (1 - 1e-6)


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


@pytest.mark.parametrize(
    "problem",
    [
        UTurn(intervals=6, depth_band=2.0, max_tension=6e4),  # settled end, the end force
        Winch(intervals=6, duration=60.0, optimize_speed=True, clearance_penalty=1.0),
    ],
    ids=["uturn", "winch"],
)
@pytest.mark.parametrize("compiled", [False, True], ids=["vm", "compiled"])
def test_structured_derivatives_are_casadis_own_of_the_whole_nlp(
    system, problem, compiled, tmp_path, monkeypatch
):
    # IPOPT's Jacobian and Hessian built from the node residual's own derivatives (in the
    # VM, or compiled C taking p as an input) and the selection of each node's unknowns
    # (docs/model.md §10.3) against CasADi's AD of the whole NLP, at a perturbed warm start
    # with random multipliers: the same sparsity, and values equal to round-off. Both are
    # sums of at most ~1e3 rounded terms per entry, so they may differ by 1e3 x 2.2e-16 of
    # the largest entry: 1e-12 of it is allowed
    if compiled and find_compiler() is None:
        pytest.skip("no C compiler")
    monkeypatch.setenv("TOWOPT_CACHE", str(tmp_path))  # later solves take no library from here
    nlp = transcribe(system, problem, system.parameters)
    mine = structured_derivatives(nlp, compiled)
    x, g = nlp.x.x, ca.vertcat(*nlp.g)
    sigma, lam = ca.MX.sym("sigma"), ca.MX.sym("lam", g.numel())
    hessian = ca.triu(ca.hessian(sigma * nlp.f + ca.dot(lam, g), x)[0])
    rng = np.random.default_rng(0)
    x0 = nlp.x.x0 * (1 + 1e-3 * rng.standard_normal(x.numel()))
    lam0 = rng.standard_normal(g.numel())
    pairs = (
        (mine["jac_g"](x0, [])[1], ca.Function("J", [x], [ca.jacobian(g, x)])(x0)),
        (
            mine["hess_lag"](x0, [], 0.7, lam0),
            ca.Function("H", [x, sigma, lam], [hessian])(x0, 0.7, lam0),
        ),
    )
    for got, want in pairs:
        assert got.sparsity() == want.sparsity()
        scale = np.abs(want.nonzeros()).max()
        np.testing.assert_allclose(got.nonzeros(), want.nonzeros(), rtol=0, atol=1e-12 * scale)


def test_auto_compiles_no_node_derivatives_and_takes_cached_ones(system, tmp_path, monkeypatch):
    # backend "auto" evaluates the node derivatives in the VM until their library is in the
    # compile cache (it never compiles), then takes it; p is the library's input, so one
    # library serves every parameter set (docs/model.md §10.3): at another p its Jacobian
    # is the VM's with that p folded in, to round-off (1e-12 of the largest entry, as in
    # the test above)
    if find_compiler() is None:
        pytest.skip("no C compiler")
    monkeypatch.setenv("TOWOPT_CACHE", str(tmp_path))  # empty
    assert derivatives_backend(system, "auto") == "vm" and not node_derivatives_cached(system)
    assert derivatives_backend(system, "compiled") == "compiled"
    transcribe(system, UTurn(intervals=6), system.parameters).derivatives(compiled=True)
    assert derivatives_backend(system, "auto") == "compiled"
    heavier = system.with_parameters({"body.mass": 2 * system.view()["body.mass"]})
    nlp = transcribe(system, UTurn(intervals=6), heavier)
    x0 = nlp.x.x0
    got, want = (nlp.derivatives(compiled)["jac_g"](x0, [])[1] for compiled in (True, False))
    assert got.sparsity() == want.sparsity()
    scale = np.abs(want.nonzeros()).max()
    np.testing.assert_allclose(got.nonzeros(), want.nonzeros(), rtol=0, atol=1e-12 * scale)
    assert len(list(tmp_path.rglob("*.so"))) == 1  # not compiled again for the new p
    with pytest.raises(InputError, match="backend = 'C': must be one of auto, vm, compiled"):
        derivatives_backend(system, "C")


def test_solves_run_mumps_blas_on_one_thread_and_restore_it(system):
    # kkt_runtime (docs/model.md §10.3) sets the OpenBLAS that IPOPT's MUMPS has loaded,
    # CasADi's own copy, to one thread for a solve and restores the count after; on glibc
    # the allocator takes both thresholds (glibc refuses values it cannot honour)
    x = ca.MX.sym("x")
    ca.nlpsol("s", "ipopt", {"x": x, "f": x**2}, {"ipopt.print_level": 0, "print_time": 0})
    if platform.libc_ver()[0] == "glibc":
        libc = ctypes.CDLL(None)
        assert _allocator_thresholds(libc, HEAP_KEPT)
        assert _allocator_thresholds(libc, GLIBC_THRESHOLD)
    blas = _casadi_blas()
    if blas is None:
        pytest.skip("this CasADi has no OpenBLAS of its own")
    before = blas.openblas_get_num_threads()
    blas.openblas_set_num_threads(2)
    try:
        with kkt_runtime():
            assert blas.openblas_get_num_threads() == 1
        assert blas.openblas_get_num_threads() == 2
    finally:
        blas.openblas_set_num_threads(before)


def test_optimize_solves_inside_kkt_runtime(system, monkeypatch):
    entered = []

    @contextlib.contextmanager
    def recorded():
        entered.append(True)
        yield

    monkeypatch.setattr("towopt.ocp.kkt_runtime", recorded)
    optimize(system, UTurn(intervals=6, depth_band=2.0))
    assert entered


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


def test_problem_files_load_as_their_kinds(tmp_path):
    kinds = {"corridor_turn": Corridor, "fastest_dive": DepthChange}
    kinds |= {"fastest_uturn": UTurn, "terrain_following": Winch}
    for stem, kind in kinds.items():
        spec, problem = load_problem(f"scenarios/optimization/{stem}.toml")
        assert type(problem) is kind and problem.kind == spec.kind
    _, winch = load_problem("scenarios/optimization/terrain_following.toml")
    assert winch.length_bounds == (100.0, 800.0) and winch.hills == ((1800.0, 80.0, 400.0),)
    _, turn = load_problem("scenarios/optimization/fastest_uturn.toml")
    assert turn.heading_change == pytest.approx(math.pi) and turn.limits.speed_min == 4.0 * KNOT
    assert turn.rate_weight == RATE_WEIGHT  # the default, where a file does not set it
    shipped = Path("scenarios/optimization/fastest_uturn.toml")
    unpenalized = tmp_path / "unpenalized.toml"
    unpenalized.write_text(shipped.read_text().replace("kind =", "rate_weight = 0.0\nkind =", 1))
    assert load_problem(unpenalized)[1].rate_weight == 0.0
