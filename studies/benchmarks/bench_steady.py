"""Benchmark: model build and steady straight-tow solve versus element count.

Run: python studies/benchmarks/bench_steady.py  -> studies/benchmarks/steady.md
"""

from pathlib import Path

from timing import machine, median_time

from towopt import KNOT, SteadySolver, build_system, load_scenario, solve_steady

HERE = Path(__file__).parent
PAPER = HERE.parents[1] / "scenarios/paper/cable460_straight.toml"


def scaled(n_total):
    """The 460 m paper cable with its sections refined to about n_total elements."""
    sc = load_scenario(PAPER)
    sections = [
        s.model_copy(update={"elements": max(1, round(n_total * s.length / 460))})
        for s in sc.cable.sections
    ]
    return sc.model_copy(update={"cable": sc.cable.model_copy(update={"sections": sections})})


def main():
    rows = []
    for n in (12, 50, 200, 1000):
        sc = scaled(n)
        build = median_time(lambda sc=sc: build_system(sc), repeats=3)
        expand = median_time(lambda sc=sc: build_system(sc).residual_sx, repeats=1, warmup=0)
        system = build_system(sc)
        prep = median_time(lambda system=system: SteadySolver(system), repeats=3)
        solver = SteadySolver(system)
        for knots in (10.0,):
            U = [knots * KNOT, 0, 0]
            res = solve_steady(system, U, solver=solver)
            solve = median_time(
                lambda U=U, system=system, solver=solver: solve_steady(system, U, solver=solver),
                repeats=5,
            )
        rows.append(
            (
                sum(s.elements for s in sc.cable.sections),
                build,
                expand,
                prep,
                solve,
                res.iterations,
                res.depth,
                res.converged,
            )
        )
        print(rows[-1], flush=True)
    base = rows[0]
    lines = [
        "# Steady solve benchmark",
        "",
        f"Machine: {machine()}. 460 m paper cable at 10 kn, paper body (pinned). Medians of",
        "repeats; `solve` is a full `solve_steady` from the naive start (marched guess + Newton).",
        "Models up to 400 elements are solved on the SX expansion, larger ones on the MX map graph.",
        "",
        "| elements | build [ms] | SX expansion [ms] | steady solver setup [ms] | steady solve [ms]"
        " | solve / element [us] | cost ratio vs 12 / element ratio | Newton iterations | depth [m] |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for n, b, e, p, s, it, depth, ok in rows:
        ratio = (s / base[4]) / (n / base[0])
        lines.append(
            f"| {n} | {b * 1e3:.1f} | {e * 1e3:.1f} | {p * 1e3:.1f} | {s * 1e3:.2f} | {s / n * 1e6:.1f}"
            f" | {ratio:.2f} | {it} | {depth:.2f}{'' if ok else ' (FAILED)'} |"
        )
    (HERE / "steady.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
