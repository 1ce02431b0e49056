"""Optimal control studies (docs/model.md §10): every shipped problem file in
scenarios/optimization/ solved, its plan replayed on the optimizer's grid (consistency) and
flown by the simulator from its controls at a tenth of the step and on past its end
(accuracy, and whether the manoeuvre really ends settled); the fastest U-turn's optimum
against the number of intervals; its warm start at the holding speed against one at the
start speed; the linearized modes.

Run: python studies/optimization/run_ocp.py
Writes studies/optimization/REPORT.md and figures/.
"""

import dataclasses
import math
import statistics
import sys
import time
from itertools import pairwise
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from reporting import figure_line, fresh_compile_cache, save, towopt_source  # noqa: E402

from towopt import (  # noqa: E402
    KNOT,
    build_system,
    linearize,
    load_problem,
    load_scenario,
    solve_steady,
)
from towopt.ocp import (  # noqa: E402
    Manoeuvre,
    UTurn,
    _warm_start,
    fly,
    optimize,
    resimulate,
    steady_tows,
    transcribe,
)
from towopt.towpath import start_velocity  # noqa: E402

HERE = Path(__file__).parent
PROBLEMS = sorted((HERE.parents[1] / "scenarios" / "optimization").glob("*.toml"))
AFTER = 300.0  # [s] flown on past a manoeuvre's end, straight at its final speed
INTERVALS = (50, 100, 200)  # the convergence of the fastest U-turn
REPEATS = 3  # solves of the fastest U-turn with each node-derivative backend, alternating


def solved(path: Path, systems: dict, **changes):
    """(problem file, problem, system, result) of a problem file, its settings changed."""
    spec, problem = load_problem(path)
    for key, value in changes.items():
        setattr(problem, key, value)
    scenario = (path.parent / spec.scenario).resolve()
    if scenario not in systems:
        systems[scenario] = build_system(load_scenario(scenario))
    system = systems[scenario]
    return spec, problem, system, optimize(system, problem, throw=False)


class StartSpeedTurn(UTurn):
    """The U-turn with its warm start's turn at the start speed (before the holding speed)."""

    def turn_speed(self, U0, rate, steady_at):
        return U0


WARM_INTERVALS = (90, 100, 110)
"""The U-turn's intervals solved from both warm starts: IPOPT's iteration count moves with
small changes of the problem, so one grid alone would not say which start is better."""


def warm_start_lines(path: Path, systems: dict) -> list[str]:
    """The U-turn from its two warm starts on WARM_INTERVALS grids: the turn's speed, the
    warm start's depth range against the band, IPOPT's iterations and time, the optimum."""
    lines = [
        "",
        "## The fastest U-turn from two warm starts",
        "",
        "The warm start is a simulated turn at half the top rate after 30 s straight, at the",
        "holding speed (the speed whose steady turn has the body at its start depth; shipped,",
        "since the turn at the start speed sinks it below the band) or at the start speed (as",
        "before). Depth range: the warm start's body depth less its start, against the band.",
        "",
        "| warm start | intervals | turn speed [kn] | depth range [m] | band [m] |"
        " IPOPT iterations | IPOPT [s] | T [s] |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    spec, problem = load_problem(path)
    system = systems[(path.parent / spec.scenario).resolve()]
    p = system.parameters
    U0 = float(np.linalg.norm(start_velocity(system.scenario)))
    steady = solve_steady(system, [U0, 0.0, 0.0], p=p)
    iz = system.layout.body_depth_index
    fields = {f.name: getattr(problem, f.name) for f in dataclasses.fields(problem)}
    iterations: dict[str, list[int]] = {}
    for label, kind in (("holding speed", UTurn), ("start speed", StartSpeedTurn)):
        for n in WARM_INTERVALS:
            variant = kind(**(fields | {"intervals": n}))
            rate = 0.5 * variant.limits.turn_rate_max
            speed = variant.turn_speed(U0, rate, steady_tows(system, p, steady.q))
            _, guess = _warm_start(system, variant, steady, U0, p)
            dz = guess["q"][:, iz] - guess["q"][0, iz]
            res = optimize(system, variant, throw=False)
            iterations.setdefault(label, []).append(res.iterations)
            lines.append(
                f"| {label} | {n} | {speed / KNOT:.3f} | {dz.min():+.2f} to {dz.max():+.2f} |"
                f" ±{variant.depth_band:g} | {res.iterations} | {res.wall_time:.1f} |"
                f" {res.final_time:.3f} |"
            )
            print(lines[-1], flush=True)
    lines += [
        "",
        "Median IPOPT iterations over the grids: "
        + ", ".join(f"{k} {statistics.median(v):g}" for k, v in iterations.items())
        + ".",
    ]
    return lines


def solve_time_lines(path: Path, systems: dict) -> list[str]:
    """The fastest U-turn's IPOPT solve with the node derivatives in CasADi's VM and
    compiled: in a fresh compile cache (removed after), the compile timed, then REPEATS
    solves with each, alternating."""
    spec, problem = load_problem(path)
    system = systems[(path.parent / spec.scenario).resolve()]
    runs: dict[str, list] = {"vm": [], "compiled": []}
    with fresh_compile_cache():
        nlp = transcribe(system, problem, system.parameters)
        start = time.perf_counter()
        nlp.derivatives(compiled=True)  # SX derivatives, their C, gcc
        compile_time = time.perf_counter() - start
        for _ in range(REPEATS):
            for backend, results in runs.items():
                results.append(optimize(system, problem, backend=backend, throw=False))
                print(backend, results[-1].message, f"{results[-1].wall_time:.2f} s")
    lines = [
        "",
        "## The fastest U-turn's solve: node derivatives in the VM and compiled",
        "",
        f"`{path.name}` solved {REPEATS} times with each backend of `optimize`, alternating, in",
        f"a fresh compile cache. Building, generating and compiling the node derivatives took"
        f' {compile_time:.1f} s (once per model structure; `backend="auto"` takes them only',
        "when cached). IPOPT [s] is the solve alone, as in the tables above.",
        "",
        "| node derivatives | IPOPT iterations | IPOPT [s], median (min-max) |"
        " per iteration [ms], median | objective |",
        "|---|---|---:|---:|---|",
    ]
    for backend, results in runs.items():
        walls = [r.wall_time for r in results]
        per = [1e3 * r.wall_time / max(r.iterations, 1) for r in results]
        lines.append(
            f"| {backend} | {', '.join(str(r.iterations) for r in results)} |"
            f" {statistics.median(walls):.2f} ({min(walls):.2f}-{max(walls):.2f}) |"
            f" {statistics.median(per):.0f} |"
            f" {', '.join(sorted({f'{r.objective:.6f}' for r in results}))} |"
        )
    return lines


def plan_figure(name: str, res, flown, problem) -> str:
    fig, axes = plt.subplots(2, 2, figsize=(11, 7))
    axes[0, 0].plot(res.time, res.speed / KNOT, "o-", ms=2, label="plan")
    axes[0, 0].plot(
        flown.time, np.linalg.norm(flown.tow_point_velocity, axis=1) / KNOT, label="flown"
    )
    axes[0, 0].set(xlabel="time [s]", ylabel="ship speed [kn]", title="Speed")
    axes[0, 1].plot(res.time, np.degrees(res.turn_rate), "o-", ms=2)
    axes[0, 1].set(xlabel="time [s]", ylabel="turn rate [deg/s]", title="Turn rate")
    axes[1, 0].plot(res.time, res.body_depth, "o-", ms=2, label="plan")
    axes[1, 0].plot(flown.time, flown.body_depth, label="flown at h/10, then held")
    band = getattr(problem, "depth_band", None)
    if band is not None:
        for s in (-1, 1):
            axes[1, 0].axhline(res.body_depth[0] + s * band, color="r", lw=0.8)
    axes[1, 0].axvline(res.final_time, color="k", lw=0.6, ls=":")
    axes[1, 0].set(xlabel="time [s]", ylabel="body depth [m]", title="Body depth")
    axes[1, 0].invert_yaxis()
    axes[1, 0].legend()
    axes[1, 1].plot(res.ship[:, 1], res.ship[:, 0], label="ship (plan)")
    axes[1, 1].plot(flown.body_position[:, 1], flown.body_position[:, 0], label="body (flown)")
    axes[1, 1].set(xlabel="Y, starboard [m]", ylabel="X [m]", title="Plan view")
    axes[1, 1].set_aspect("equal", adjustable="datalim")
    axes[1, 1].legend()
    for a in axes.ravel():
        a.grid(alpha=0.3)
    fig.suptitle(f"{name}: T = {res.final_time:.1f} s ({res.ipopt_status})")
    return save(fig, HERE / "figures", f"ocp_{name}.png")


def main():
    systems: dict = {}
    lines = [
        "# Optimization studies",
        "",
        f"Every number below was measured by `run_ocp.py` in one run, {towopt_source()}.",
        "Each shipped problem file in `scenarios/optimization/` is solved as it is. The plan is",
        "checked two ways: replayed on the optimizer's own grid by the time integrator, driven by",
        "the optimizer's tow-point states (a consistency check: it must agree to the solvers'",
        "tolerances), and flown by the simulator from the plan's controls alone, at a tenth of",
        f"the step, then on for {AFTER:.0f} s straight at the final speed (the accuracy of the",
        "transcription, and whether a manoeuvre really ends in a steady tow).",
        "",
        "| problem file | kind | intervals | IPOPT iterations | IPOPT [s] | status | optimum |"
        " replay: max depth diff [m] | flown: max depth diff [m] | flown: max tow-point tension"
        " diff [kN] | flown after the end: body depth change [m] |",
        "|---|---|---:|---:|---:|---|---|---:|---:|---:|---:|",
    ]
    figures = []
    for path in PROBLEMS:
        spec, problem, system, res = solved(path, systems)
        replay = resimulate(system, res)
        manoeuvre = isinstance(problem, Manoeuvre)
        flown = fly(system, res, after=AFTER if manoeuvre else 0.0)
        on = flown.time <= res.final_time + 1e-9
        depth = np.interp(res.time, flown.time, flown.body_depth)
        tension = np.interp(res.time, flown.time, flown.tension_tow_point)
        end = np.interp(res.final_time, flown.time, flown.body_depth)
        drift = np.abs(flown.body_depth[~on] - end).max() if manoeuvre else math.nan
        lines.append(
            f"| `{path.name}` | {spec.kind} | {problem.intervals} | {res.iterations} |"
            f" {res.wall_time:.1f} | {res.ipopt_status} | T = {res.final_time:.1f} s,"
            f" objective {res.objective:.6g} |"
            f" {np.abs(replay.body_depth - res.body_depth).max():.1e} |"
            f" {np.abs(depth - res.body_depth).max():.3f} |"
            f" {np.abs(tension - res.tension_tow_point).max() / 1e3:.2f} |"
            f" {drift:.3f} |"
        )
        print(lines[-1], flush=True)
        figures.append(figure_line(plan_figure(path.stem, res, flown, problem), path.stem))
    lines += [
        "",
        "The body depth change after the end is the largest distance the flown body moves from",
        f"where it is at the plan's end during the {AFTER:.0f} s after it (a settled end moves",
        "little; every manoeuvre ends within `settle_distance` of its steady tow).",
        "",
        "## The fastest U-turn against the number of intervals",
        "",
        "| intervals | T [s] | objective | IPOPT iterations | IPOPT [s] |"
        " flown: max depth diff [m] |",
        "|---:|---:|---:|---:|---:|---:|",
    ]
    uturn = HERE.parents[1] / "scenarios" / "optimization" / "fastest_uturn.toml"
    optima, errors = [], []
    for n in INTERVALS:
        _, problem, system, res = solved(uturn, systems, intervals=n)
        flown = fly(system, res)
        error = np.abs(np.interp(res.time, flown.time, flown.body_depth) - res.body_depth).max()
        optima.append(res.final_time)
        errors.append(error)
        lines.append(
            f"| {n} | {res.final_time:.3f} | {res.objective:.4f} | {res.iterations} |"
            f" {res.wall_time:.1f} | {error:.4f} |"
        )
        print(lines[-1], flush=True)
    d1, d2 = optima[0] - optima[1], optima[1] - optima[2]
    monotone = d2 != 0 and d1 * d2 > 0
    order = f"{math.log2(abs(d1 / d2)):.2f}" if monotone else "none (the changes differ in sign)"
    spread = (max(optima) - min(optima)) / optima[-1]
    falls = [a / b for a, b in pairwise(errors)]
    lines += [
        "",
        "The flown depth difference falls "
        + " and ".join(f"{f:.2f}x" for f in falls)
        + " per doubling: observed order "
        + " and ".join(f"{math.log2(f):.2f}" if f > 0 else "nan" for f in falls)
        + ".",
        f"T changes by {d1:+.3f} s and {d2:+.3f} s, {spread:.3%} over the three grids; its"
        f" observed order, log2((T50 - T100) / (T100 - T200)): {order}.",
    ]
    if not monotone:
        lines += [
            "*Interpretation:* the depth band is enforced at the nodes only, so a finer grid",
            "bounds the body at more instants, and the objective is T plus the rate penalty",
            "(docs/model.md §10.4): T need not follow a smooth expansion in the step.",
        ]
    lines += warm_start_lines(uturn, systems)
    lines += solve_time_lines(uturn, systems)
    system = next(iter(systems.values()))
    start = time.perf_counter()
    lm = linearize(system)
    modes, ev = lm.modes(), lm.eigenvalues
    zero = np.abs(ev) < 1e-9 * np.abs(ev).max()  # zero to round-off of the largest
    lines += [
        "",
        "## Linearized modes about the steady tow (inputs: ship speed, heading rate)",
        "",
        f"{lm.A.shape[0]} states, linearized in {time.perf_counter() - start:.1f} s;"
        f" {int(zero.sum())} zero eigenvalue(s) (|lambda| < 1e-9 of the largest;"
        f" interpretation: the ship heading, which no force restores); of the others,"
        f" {int(np.sum(ev.real[~zero] > 0))} with a positive real part, the largest real part"
        f" {ev.real[~zero].max():.2e} 1/s. Slowest modes:",
        "",
        "| natural frequency [rad/s] | damping ratio | real part [1/s] |",
        "|---:|---:|---:|",
    ]
    lines += [f"| {w:.4f} | {z:.3f} | {r:.4f} |" for w, z, r in modes[:10]]
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.plot(ev.real, ev.imag, "x")
    ax.set_xscale("symlog", linthresh=1e-2)
    ax.set(xlabel="real part [1/s]", ylabel="imaginary part [rad/s]")
    ax.grid(alpha=0.3)
    ax.set_title("eigenvalues of the linearized tow (460 m, 10 kn)")
    figures.append(figure_line(save(fig, HERE / "figures", "eigenvalues.png"), "eigenvalues"))
    lines += ["", "## Figures", "", *figures, ""]
    (HERE / "REPORT.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
