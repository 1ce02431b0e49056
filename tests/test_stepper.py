"""The compiled stepper (docs/model.md §7.4): its banded factorization solves what a dense
solver solves, every step it accepts satisfies the step equation as CasADi's own
evaluation of it says, one library serves every tow path of a model (and, once in the
cache, the short runs backend "auto" would not compile for), and the residual's
round-off floor that sets a run's tolerance is where the theory puts it; Newton's
predictor follows the integrator's stiff modes, saves iterations, carries across chunks and
blocks, and moves the run by no more than the Newton tolerance."""

import os

import casadi as ca
import numpy as np
import pytest

from towopt.integrators import (
    ROUNDOFF,
    STEP_TOLERANCE,
    GeneralizedAlpha,
    Newmark,
    step_residual,
    step_tolerance,
    stiff_ratio,
)
from towopt.scenario import parse_scenario
from towopt.simulation import Simulator
from towopt.stepper import CompiledStepper
from towopt.system import build_system
from towopt.towpath import TowPath, scenario_tow_path

from .conftest import BARE, FAIRING, scenario_dict

UTURN = {"type": "uturn", "speed_knots": 10.0, "radius": 300.0, "turn_start": 20.0}
TENSION_WINCH = {"mode": "tension", "target_tension": 6.0e4, "max_rate": 1.0, "band": 0.1}


def step_jacobian(system):
    """The step equation g(a1, params) with the tow state an input, and its exact Jacobian
    in a1, from CasADi's SX evaluation (not the C code)."""
    g = step_residual(system, None, Newmark(), True)
    a1, params = ca.SX.sym("a1", g.size1_in(0)), ca.SX.sym("params", g.size1_in(1))
    return g, ca.Function("jacobian", [a1, params], [ca.jacobian(g(a1, params), a1)])


@pytest.mark.parametrize("winch", [None, TENSION_WINCH], ids=["rigid body", "tension winch"])
def test_the_banded_factorization_solves_what_a_dense_solver_solves(winch):
    # the rigid body's six unknowns close the band; a tension winch's length couples to
    # every element of the top section and is the border (Schur complement). LU with
    # partial pivoting is backward stable: the relative error of x is below a small
    # multiple of n eps cond(J); 10 n eps cond(J) is the bound here.
    extra = {"winch": winch} if winch else {}
    system = build_system(parse_scenario(scenario_dict(**extra, tow=UTURN)))
    g, jacobian = step_jacobian(system)
    rng = np.random.default_rng(7)
    n = system.nq
    q, v, a = Simulator(system, scenario_tow_path(system.scenario)).initial_state()
    state = [q, v + rng.normal(0, 0.5, n), a + rng.normal(0, 0.1, n)]
    tow = np.concatenate([np.zeros(3), [5.0, 0.0, 0.0], np.zeros(3)])
    params = np.concatenate([*state, tow, [0.5], system.parameters])
    J = jacobian(state[2], params)
    b = rng.normal(size=n)
    stepper = CompiledStepper(system, None, Newmark(), 1.0, 1.0, 1, sx=True)
    rows, cols = (np.array(w) for w in J.sparsity().get_triplet())
    # the step's own Jacobian (diagonally dominant: pivoting may never swap), and random
    # values on its pattern with a diagonal 1000x smaller (partial pivoting must swap rows)
    shuffled = rng.normal(size=rows.size) * np.where(rows == cols, 1e-3, 1.0)
    for values in (np.array(J.nonzeros()), shuffled):
        dense = np.zeros((n, n))
        dense[rows, cols] = values
        x = stepper.solve(values, b)
        exact = np.linalg.solve(dense, b)
        bound = 10 * n * np.finfo(float).eps * np.linalg.cond(dense)
        assert np.linalg.norm(x - exact) / np.linalg.norm(exact) < bound
        assert bound < 1e-6  # a meaningful check: the matrix is far from singular


def test_every_step_the_compiled_stepper_accepts_satisfies_the_step_equation():
    # the C stepper's modified Newton stops when |R| <= tol; CasADi's evaluation of the
    # step equation, at each step's start state and returned end acceleration, with the
    # tow state from the path here, must agree (the two evaluations differ only by
    # round-off, far below tol)
    system = build_system(parse_scenario(scenario_dict(tow=UTURN)))
    path = scenario_tow_path(system.scenario)
    sim = Simulator(system, path, output_every=1, backend="compiled")
    run = sim.run(60.0, 0.5)
    g, _ = step_jacobian(system)
    tol = run.attrs["newton_tolerance"]
    worst = 0.0
    for i in range(len(run.time) - 1):
        t0, t1 = run.time[i], run.time[i + 1]
        tow = np.concatenate(path.state(t1))  # Newmark: the step's end (alpha_f = 0)
        params = np.concatenate([run.q[i], run.v[i], run.a[i], tow, [t1 - t0], system.parameters])
        worst = max(worst, float(np.abs(np.array(g(run.a[i + 1], params))).max()))
    assert run.attrs["steps_above_tolerance"] == 0 and run.attrs["replayed_chunks"] == 0
    assert worst <= tol * (1 + 1e-6)
    assert sim.stepper.stats[1] < 0.5 * sim.stepper.stats[0]  # Jacobians kept across iterations


@pytest.mark.parametrize("factor", [1, 6], ids=["SX-expanded C", "C from the MX graph"])
def test_the_compiled_outputs_are_the_systems_own(factor):
    # the compiled backend's samples are observed by System.observe compiled with the step
    # (towopt_observe); on the same inputs every output must be CasADi's own evaluation of
    # it: bit for bit but for round-off (the MX graph's C sums in another order than the SX
    # expansion: ~1e-16 per operation over ~1e3 operations, bounded at 1e-10 relative)
    from towopt.compile import SX_CODEGEN_ELEMENTS

    data = scenario_dict(tow=UTURN)
    for section in data["cable"]["sections"]:
        section["elements"] *= factor
    system = build_system(parse_scenario(data))
    assert (system.layout.n_elements > SX_CODEGEN_ELEMENTS) == (factor > 1)
    sim = Simulator(system, scenario_tow_path(system.scenario), backend="compiled")
    run = sim.run(30.0, 0.5)  # states of a turn: tensions, angles and speeds all vary
    n = len(run.time)
    tow = np.array(sim.tow_function.map(n)(run.time.reshape(1, -1))).reshape(-1, n)
    args = dict(q=run.q.T, v=run.v.T, a=run.a.T, tow=tow, p=system.parameters)
    compiled, own = sim.stepper.observe.map(n)(**args), system.observe_sx.map(n)(**args)
    assert set(compiled) == set(own) == set(system.observe.name_out())
    for name, value in own.items():
        np.testing.assert_allclose(compiled[name], value, rtol=1e-10, atol=1e-10, err_msg=name)


def test_one_compiled_library_serves_every_tow_path_of_a_model(tmp_path, monkeypatch):
    monkeypatch.setenv("TOWOPT_CACHE", str(tmp_path))
    for tow in (UTURN, {"type": "straight", "speed_knots": 4.0}):
        system = build_system(parse_scenario(scenario_dict(tow=tow)))
        Simulator(system, scenario_tow_path(system.scenario), backend="compiled")
    steppers = list(tmp_path.glob("*/towopt_stepper.so"))
    assert len(steppers) == 1


def _heaving(path: TowPath, components: int) -> TowPath:
    """`path` plus a heave of `components` small sines [m], as a sea state's ship motion."""
    t = ca.SX.sym("t")
    x, v, a = path.function(t)
    heave = sum(1e-3 * ca.sin(0.3 + 0.01 * k * t + k) for k in range(components))
    dz = ca.vertcat(0, 0, heave)
    dv = ca.jacobian(dz, t)
    x, v, a = x + dz, v + dv, a + ca.jacobian(dv, t)
    return TowPath(ca.Function("tow_path", [t], [x, v, a], ["t"], ["x", "v", "a"]), "heaving")


def test_auto_runs_a_short_run_compiled_once_its_stepper_is_in_the_cache(tmp_path, monkeypatch):
    # a short run is not worth a compile (it costs more than the VM's steps), but with the
    # model's stepper in the cache already there is nothing to compile; another integrator's
    # stepper is another library, not there yet
    from towopt.simulation import AUTO_COMPILE_WORK, compiles_tow_path, simulate

    system = build_system(parse_scenario(scenario_dict(tow=UTURN)))
    duration, dt = 100.0, 1.0
    assert duration / dt * system.layout.n_elements < AUTO_COMPILE_WORK
    session_cache = os.environ["TOWOPT_CACHE"]
    monkeypatch.setenv("TOWOPT_CACHE", str(tmp_path))  # empty
    assert simulate(system, duration=duration, dt=dt).attrs["backend"] == "vm"
    assert not list(tmp_path.iterdir())  # and nothing was compiled for it
    monkeypatch.setenv("TOWOPT_CACHE", session_cache)
    Simulator(system, scenario_tow_path(system.scenario), backend="compiled")  # in the cache
    assert simulate(system, duration=duration, dt=dt).attrs["backend"] == "compiled"
    # a long tow path (the ship heaving in a sea of many wave components) is compiled with
    # the stepper on the compiled backend: something to compile after all
    heaving = _heaving(scenario_tow_path(system.scenario), components=300)
    assert compiles_tow_path(heaving)
    assert simulate(system, heaving, duration=duration, dt=dt).attrs["backend"] == "vm"
    other = simulate(system, duration=duration, dt=dt, integrator=GeneralizedAlpha(0.7))
    assert other.attrs["backend"] == "vm"
    # a schedule's steps run one by one in the VM on either backend: nothing to gain
    scheduled = simulate(system, duration=duration, dt=dt, schedule=lambda t: system.parameters)
    assert scheduled.attrs["backend"] == "vm"


def test_the_residual_round_off_floor_is_where_the_tolerance_puts_it():
    # R depends on differences of positions only (no seabed here): the whole system moved
    # by X along the track has the same residual in exact arithmetic; in floating point it
    # changes by round-off, which the tolerance's floor ROUNDOFF eps X EA/L0 must cover,
    # and, at X = 1e6 m, exceeds what 1e-9 of the force scale could absorb
    fine = scenario_dict(
        cable={"sections": [{**BARE, "elements": 90}, {**FAIRING, "elements": 30}]}, tow=UTURN
    )
    system = build_system(parse_scenario(fine))
    g, _ = step_jacobian(system)
    sim = Simulator(system, scenario_tow_path(system.scenario), backend="vm")
    q, v, a = sim.initial_state()
    tow = np.concatenate([np.zeros(3), [5.144, 0.0, 0.0], np.zeros(3)])
    base = STEP_TOLERANCE * system.force_scale()
    for X in (1e3, 1e4, 1e5, 1e6):
        moved = q + system.layout.translated([X, 0.0, 0.0])
        tow_moved = tow + np.r_[X, 0.0, 0.0, np.zeros(6)]
        r0 = np.array(g(a, np.concatenate([q, v, a, tow, [0.5], system.parameters]))).ravel()
        r1 = np.array(g(a, np.concatenate([moved, v, a, tow_moved, [0.5], system.parameters])))
        change = np.abs(r1.ravel() - r0).max()
        floor = ROUNDOFF * np.finfo(float).eps * X * system.element_stiffness()
        assert change <= floor
        assert step_tolerance(system, None, X) == max(base, floor)
    assert floor > base  # at 1000 km, 1e-9 of the force scale is below round-off


@pytest.mark.parametrize("gamma", [0.5, 0.55, 0.6, 0.75])
def test_the_predictor_weight_is_the_newmark_spectral_radius_at_infinity(gamma):
    # Newmark with beta = (gamma + 1/2)^2 / 4: in the stiff limit q1 = 0 and (v, a) follow a
    # 2x2 map of trace 2 - (gamma + 1/2) / beta and determinant (1/2 + beta - gamma) / beta,
    # whose double eigenvalue is -(3/2 - gamma) / (gamma + 1/2) (by hand, from the update
    # formulas). stiff_ratio gets it from a numerical eigenvalue of the 3x3 limit, which
    # round-off moves by ~sqrt(eps |M|) at a double root: 1e-6 leaves a factor ~10.
    s = gamma + 0.5
    assert abs(stiff_ratio(Newmark(s**2 / 4, gamma)) - (2 - s) / s) < 1e-6


@pytest.mark.parametrize("rho", [0.0, 0.3, 0.8, 1.0])
def test_the_predictor_weight_is_the_generalized_alphas_rho_inf(rho):
    # Chung and Hulbert choose alpha_m, alpha_f, beta, gamma so that all three eigenvalues at
    # infinite frequency are -rho_inf: a triple root, which round-off moves by
    # ~(eps |M|)^(1/3) ~ 1.2e-5 (|M| <= 8 here): 2e-4 leaves a factor ~15.
    assert abs(stiff_ratio(GeneralizedAlpha(rho)) - rho) < 2e-4


def test_the_predictor_saves_newton_iterations_and_moves_the_run_by_at_most_the_tolerance():
    # at dt 1 s the cable's axial modes are far above 1/dt; average acceleration does not damp
    # them, so their accelerations alternate and a_{k-1} is a better start than a_k. Both runs
    # stop every step within the Newton tolerance tol of R = 0: forces agree to about tol, and
    # the bound leaves 10x for what carries over (as compiled against the VM, test_simulation)
    system = build_system(parse_scenario(scenario_dict(tow=UTURN)))
    path = scenario_tow_path(system.scenario)
    runs, iterations = [], []
    for predictor in (True, False):
        sim = Simulator(system, path, output_every=5, backend="compiled")
        sim.stepper.predictor = predictor
        runs.append(sim.run(400.0, 1.0))
        iterations.append(sim.stepper.stats[0])
        assert runs[-1].attrs["steps_above_tolerance"] == 0
        assert runs[-1].attrs["replayed_chunks"] == 0
    tol = runs[0].attrs["newton_tolerance"]
    assert iterations[0] < iterations[1]
    np.testing.assert_allclose(runs[0].body_depth, runs[1].body_depth, rtol=1e-9)
    for name in ("element_tension", "tow_point_force"):
        np.testing.assert_allclose(getattr(runs[0], name), getattr(runs[1], name), atol=10 * tol)


def test_the_predictor_carries_its_history_across_chunks_and_blocks():
    # the stepper keeps the step before only where the next chunk starts where it ended: a
    # run sampled every step (a chunk per step) and one sampled every 5 steps, both longer
    # than a block of simulation.BLOCK_STEPS, take the same steps from the same starts, so
    # the same Newton iterations; dropping the history at chunk starts would cost the first
    # run every prediction (it would match a run without the predictor)
    from towopt.simulation import BLOCK_STEPS

    system = build_system(parse_scenario(scenario_dict(tow=UTURN)))
    path = scenario_tow_path(system.scenario)
    duration, dt = 1.0 * (BLOCK_STEPS + 200), 1.0
    iterations = {}
    for every, predictor in ((1, True), (5, True), (5, False)):
        sim = Simulator(system, path, output_every=every, backend="compiled")
        sim.stepper.predictor = predictor
        sim.run(duration, dt)
        iterations[every, predictor] = sim.stepper.stats[0]
    assert iterations[1, True] == iterations[5, True] < iterations[5, False]
