"""Benchmark: time-domain simulation of the paper's 460 m U-turn, and per-step cost vs size.

Run: python studies/benchmarks/bench_simulate.py [--quick]  -> studies/benchmarks/simulate.md
"""

import sys
import time
from pathlib import Path

import numpy as np
from bench_steady import scaled
from timing import machine, median_time

from towopt import Simulator, build_system, build_tow_path, load_scenario
from towopt.integrators import Newmark, newton_solver, step_residual

HERE = Path(__file__).parent
UTURN = HERE.parents[1] / "scenarios/paper/cable460_uturn_15kn.toml"


def newton_iterations(sim, res, samples=60):
    """Newton iterations per step, re-solving sampled steps of a run with the VM solver."""
    g = step_residual(sim.system, sim.tow_path.function, sim.integrator)
    solver = newton_solver(g, sim.tolerance)
    dt = res.attrs["dt"]
    counts = []
    for i in np.linspace(0, len(res.time) - 2, samples).astype(int):
        params = np.concatenate([res.q[i], res.v[i], res.a[i], [res.time[i], dt], sim.p])
        solver(res.a[i], params)
        counts.append(solver.stats()["iter_count"])
    return np.mean(counts), max(counts)


def paper_case(lines):
    sc = load_scenario(UTURN)
    system = build_system(sc)
    path = build_tow_path(sc.tow)
    rows = []
    for backend in ("vm", "compiled"):
        t0 = time.perf_counter()
        sim = Simulator(system, path, integrator=Newmark(), output_every=10, backend=backend)
        setup = time.perf_counter() - t0
        x = sim.initial_state()
        res = sim.run(2000.0, 0.1, initial=x)
        wall = median_time(
            lambda sim=sim, x=x: sim.run(2000.0, 0.1, initial=x), repeats=3, warmup=0
        )
        if sim.stepper is None:
            mean_it, max_it = newton_iterations(sim, res)
        else:  # the stepper's own count (modified Newton: a refreshed Jacobian now and then)
            sim.stepper.stats[:] = 0
            sim.run(2000.0, 0.1, initial=x)
            mean_it, max_it = sim.stepper.stats[0] / 20000, "modified Newton"
        rows.append((backend, setup, wall, wall / 20000 * 1e6, mean_it, max_it, res))
    lines += [
        "## 460 m paper cable, U-turn R = 1000 m at 15 kn, 2000 s simulated, dt = 0.1 s",
        "",
        "| backend | setup [s] | wall for 2000 s [s] | per step [us] | real-time factor |"
        " Newton iterations per step (mean, max) |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for backend, setup, wall, per, mean_it, max_it, _ in rows:
        lines.append(
            f"| {backend} | {setup:.2f} | {wall:.2f} | {per:.1f} | {2000 / wall:.0f}x |"
            f" {mean_it:.2f}, {max_it} |"
        )
    res = rows[0][-1]
    d, tb, tt = res.body_depth, res.tension_body, res.tension_tow_point
    before = res.time < 200
    lines += [
        "",
        "`setup` is building the step Functions (for `compiled`: on first use C generation and",
        "compilation with cc -Og, later runs load the cached library). Newton iterations: the VM's",
        "re-counted on 60 sampled steps; the compiled stepper's own count over the run (its",
        "Jacobian kept across steps, docs/model.md §7.4). Compiled and VM results",
        f"agree to {np.max(np.abs(rows[1][-1].body_depth - d)):.1e} m in depth.",
        "",
        "| quantity | before the turn | min in the run | max in the run |",
        "|---|---:|---:|---:|",
        f"| body depth [m] | {d[before].mean():.2f} | {d.min():.2f} | {d.max():.2f} |",
        f"| tension at the body [N] | {tb[before].mean():.0f} | {tb.min():.0f} | {tb.max():.0f} |",
        f"| tension at the tow point [N] | {tt[before].mean():.0f} | {tt.min():.0f} | {tt.max():.0f} |",
        f"| roll [deg] | {np.degrees(res.body_euler[before, 0]).mean():.2f} |"
        f" {np.degrees(res.body_euler[:, 0]).min():.2f} | {np.degrees(res.body_euler[:, 0]).max():.2f} |",
        "",
    ]


def scaling(lines, quick):
    sizes = (12, 50, 200) if quick else (12, 50, 200, 1000)
    lines += [
        "## Per-step cost versus elements (VM backend, U-turn at 15 kn starting at once)",
        "",
        "| elements | setup [s] | per step [us] | per step per element [us] | ratio vs 12, per element |",
        "|---:|---:|---:|---:|---:|",
    ]
    base = None
    for n in sizes:
        sc = scaled(n)
        sc = sc.model_copy(
            update={"tow": load_scenario(UTURN).tow.model_copy(update={"turn_start": 0.0})}
        )
        system = build_system(sc)
        t0 = time.perf_counter()
        sim = Simulator(system, build_tow_path(sc.tow), integrator=Newmark(), output_every=10)
        x = sim.initial_state()
        setup = time.perf_counter() - t0
        steps = 200 if n >= 200 else 1000
        wall = median_time(
            lambda sim=sim, x=x, steps=steps: sim.run(steps * 0.1, 0.1, initial=x),
            repeats=3,
            warmup=1,
        )
        per = wall / steps * 1e6
        n_el = system.layout.n_elements
        base = base or per / n_el
        lines.append(
            f"| {n_el} | {setup:.2f} | {per:.0f} | {per / n_el:.1f} | {per / n_el / base:.2f} |"
        )
        print(lines[-1], flush=True)


def main():
    quick = "--quick" in sys.argv
    lines = ["# Simulation benchmark", "", f"Machine: {machine()}. Medians of repeats.", ""]
    paper_case(lines)
    scaling(lines, quick)
    (HERE / "simulate.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
