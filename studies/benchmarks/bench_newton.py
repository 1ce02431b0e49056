"""Per-step and per-Newton-iteration cost of the compiled stepper against a flop estimate:
python studies/benchmarks/bench_newton.py [--quick]

The 2000 s U-turn of the 460 m cable at 10 kn (point body, crossflow drag) at dt = 1 s,
12 to 240 elements, compiled backend (built before timing). The stepper's own counters
(stepper.CompiledStepper.stats, clock_gettime around each call in C) split the time into
residual evaluations, Jacobian evaluations and factorizations. The estimate counts the
operations: CasADi's SX instruction count of the step residual and of its Jacobian (the
same expressions the C evaluates, before gcc's optimization; for the models compiled from
the MX graph the SX expansion is counted), and 2 n kl (kl + ku) flops for the band LU,
at one operation per clock cycle. Then the predictor lever: the same runs at dt 1 and 2 s
with each step's Newton started from a_k (stepper.predictor False) and from the predictor
(docs/model.md §7.4), alternating. Writes newton.md.
"""

import statistics
import sys
import time
from pathlib import Path

import casadi as ca
from timing import machine

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE.parents[1] / "studies/peers/moordyn"))

from translate import peer_scenario_data  # noqa: E402

from towopt.compile import expand_for  # noqa: E402
from towopt.integrators import Newmark, step_residual  # noqa: E402
from towopt.scenario import parse_scenario  # noqa: E402
from towopt.simulation import Simulator  # noqa: E402
from towopt.stepper import band_of  # noqa: E402
from towopt.system import build_system  # noqa: E402
from towopt.towpath import build_tow_path  # noqa: E402

UTURN = {"type": "uturn", "speed_knots": 10.0, "radius": 1000.0, "turn_start": 200.0}
FACTORS = (1, 5, 10, 20)
DT, DURATION = 1.0, 2000.0
LEVER_DTS, LEVER_REPEATS = (1.0, 2.0), 3


def clock_hz() -> float:
    """The CPU clock [Hz] Linux reports (the first core's 'cpu MHz')."""
    for line in Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("cpu MHz"):
            return float(line.split(":")[1]) * 1e6
    return 2.0e9


def operations(system) -> tuple[int, int, int, int]:
    """(SX instructions of the step residual, of its Jacobian with it, kl, ku)."""
    g = step_residual(system, None, Newmark(), True)
    a1, params = ca.SX.sym("a1", g.size1_in(0)), ca.SX.sym("params", g.size1_in(1))
    R = g(a1, params)
    J = ca.jacobian(R, a1)
    kl, ku = band_of(J.sparsity(), int(system.layout.winch))
    res = ca.Function("g", [a1, params], [R]).n_instructions()
    jac = ca.Function("jg", [a1, params], [J, R]).n_instructions()
    return res, jac, kl, ku


def simulator(factor):
    sc = parse_scenario(peer_scenario_data(335.0, 9, 10.0, UTURN, refine=factor))
    system = build_system(sc)
    sim = Simulator(system, build_tow_path(sc.tow), integrator=Newmark(), backend="compiled")
    return system, sim, sim.initial_state()


def timed(sim, start, dt, predictor=True):
    """(run, wall [s], stepper counters) of the 2000 s run at dt."""
    sim.stepper.predictor = predictor
    sim.stepper.stats[:] = 0
    clock = time.perf_counter()
    run = sim.run(DURATION, dt, initial=start)
    return run, time.perf_counter() - clock, sim.stepper.stats.copy()


def predictor_lever(factors) -> list[str]:
    """The predictor's table: per step, median (min-max) of alternating repeats."""
    lines = [
        "",
        "### The predictor lever",
        "",
        "Each step's Newton started from the step's start acceleration a_k ('off') and from the",
        "predictor a_k + w (a_{k-1} - a_k) ('on', docs/model.md §7.4); the same runs,",
        f"{LEVER_REPEATS} alternating repeats (off, on, off, ...); wall per step: median (min-max).",
        "A replayed chunk is redone step by step by the virtual machine, halving steps that",
        "fail: a halved step is another discretization, so the runs then differ by more than",
        "the Newton tolerance.",
        "",
        "| elements | dt [s] | iterations / step off | on | Jacobians / step off | on |"
        " replayed chunks (step halvings) off | on |"
        " wall per step off [us] | on [us] | on / off | max body depth difference [m] |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for factor in factors:
        system, sim, start = simulator(factor)
        for dt in LEVER_DTS:
            walls, counts, depths, replays = {True: [], False: []}, {}, {}, {}
            for _ in range(LEVER_REPEATS):
                for on in (False, True):
                    run, wall, stats = timed(sim, start, dt, on)
                    walls[on].append(1e6 * wall / run.attrs["steps"])
                    counts[on] = stats[:2] / run.attrs["steps"]
                    depths[on] = run.body_depth
                    replays[on] = f"{run.attrs['replayed_chunks']} ({run.attrs['halvings']})"
            med = {on: statistics.median(w) for on, w in walls.items()}
            spread = {on: f"{med[on]:.0f} ({min(w):.0f}-{max(w):.0f})" for on, w in walls.items()}
            lines.append(
                f"| {system.layout.n_elements} | {dt:g} | {counts[False][0]:.2f} |"
                f" {counts[True][0]:.2f} | {counts[False][1]:.3f} | {counts[True][1]:.3f} |"
                f" {replays[False]} | {replays[True]} |"
                f" {spread[False]} | {spread[True]} | {med[True] / med[False]:.2f} |"
                f" {abs(depths[True] - depths[False]).max():.1e} |"
            )
            print(lines[-1], flush=True)
    return lines


def main():
    factors = FACTORS[:2] if "--quick" in sys.argv else FACTORS
    hz = clock_hz()
    lines = [
        "## Newton iterations of the compiled stepper against a flop estimate",
        "",
        f"Machine: {machine()}; clock {hz / 1e9:.2f} GHz (/proc/cpuinfo). 2000 s U-turn of",
        "the 460 m cable at 10 kn, point body, dt = 1 s, compiled backend. Times from the",
        "stepper's counters in C; estimate: SX operations at one per cycle, band LU",
        "2 n kl (kl + ku) flops (see bench_newton.py). 'residual iteration': one residual",
        "and one band solve (modified Newton); 'Jacobian': its evaluation with the residual,",
        "then the factorization.",
        "",
        "| elements | C from | unknowns n | kl, ku | replayed chunks | wall per step [us] |"
        " iterations / step | Jacobians / step | residual [us] | estimate [us] | ratio |"
        " Jacobian + LU [us] | estimate [us] | ratio | wall per iteration [us] |"
        " estimate [us] | ratio |",
        "|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for factor in factors:
        system, sim, start = simulator(factor)
        run, wall, stats = timed(sim, start, DT)
        iterations, jacobians, residuals, t_jac, t_res, t_lu = stats
        steps = run.attrs["steps"]
        res_ops, jac_ops, kl, ku = operations(system)
        n = system.nq
        lu = 2 * n * kl * (kl + ku)
        est_res, est_jac = res_ops / hz * 1e6, (jac_ops + lu) / hz * 1e6
        per_res, per_jac = 1e6 * t_res / residuals, 1e6 * (t_jac + t_lu) / jacobians
        per_iteration = 1e6 * wall / iterations  # everything: Python, solves, outputs
        est_iteration = (jacobians * est_jac + residuals * est_res) / iterations
        lines.append(
            f"| {system.layout.n_elements} | {'SX' if expand_for(system) else 'MX graph'} | {n} |"
            f" {kl}, {ku} | {run.attrs['replayed_chunks']} | {1e6 * wall / steps:.0f} |"
            f" {iterations / steps:.2f} | {jacobians / steps:.2f} | {per_res:.1f} |"
            f" {est_res:.1f} | {per_res / est_res:.1f} | {per_jac:.0f} | {est_jac:.0f} |"
            f" {per_jac / est_jac:.1f} | {per_iteration:.0f} | {est_iteration:.0f} |"
            f" {per_iteration / est_iteration:.1f} |"
        )
        print(lines[-1], flush=True)
    lines += [
        "",
        "'wall per iteration': the run's wall time over its Newton iterations (residual",
        "evaluations, Jacobians, solves, the Python driver, the outputs); its estimate: the",
        "operations of the run's Jacobians and residuals over its iterations. A replayed",
        "chunk is one the virtual machine redid step by step (its time is in the wall time).",
        *predictor_lever(factors),
    ]
    (HERE / "newton.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
