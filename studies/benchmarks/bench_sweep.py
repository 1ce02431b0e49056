"""Benchmark: cases per second of a 1000-case steady sweep with 1 and 2 local workers, and
the per-case overhead against a single steady solve.

Run: python studies/benchmarks/bench_sweep.py [N]  -> studies/benchmarks/sweep.md
"""

import sys
import tempfile
import time
from pathlib import Path

from timing import machine, median_time

from towopt import (
    KNOT,
    SteadySolver,
    build_system,
    load_scenario,
    load_sweep,
    run_sweep,
    solve_steady,
)

HERE = Path(__file__).parent
BASE = (HERE.parents[1] / "scenarios/paper/cable460_straight.toml").resolve()


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 1000
    speeds = max(1, n // 10)
    with tempfile.TemporaryDirectory() as tmp:
        sweep_path = Path(tmp) / "bench.toml"
        sweep_path.write_text(f'''scenario = "{BASE}"
[parameters]
"tow.speed_knots" = {{ start = 3.0, stop = 16.0, num = {speeds} }}
"cable.sections.0.length" = {{ start = 100.0, stop = 600.0, num = 10 }}
''')
        sweep = load_sweep(sweep_path)
        rows = []
        for workers in (1, 2):
            t0 = time.perf_counter()
            ds = run_sweep(sweep, Path(tmp) / f"w{workers}.nc", workers=workers)
            wall = time.perf_counter() - t0
            rows.append(
                (
                    workers,
                    wall,
                    ds.attrs["cases"] / wall,
                    ds.attrs["ok"],
                    ds.attrs["median_case_seconds"],
                )
            )
            print(rows[-1], flush=True)
    system = build_system(load_scenario(BASE))
    solver = SteadySolver(system)
    single = median_time(lambda: solve_steady(system, [10 * KNOT, 0, 0], solver=solver), repeats=20)
    lines = [
        "# Sweep benchmark",
        "",
        f"Machine: {machine()}.",
        "",
        f"{rows[0][3]} of {speeds * 10} cases converged: steady straight tow of the 460 m paper cable,",
        "speed 3-16 kn x bare-section length 100-600 m (9 elements, lengths scaled).",
        "",
        "| workers | wall [s] | cases/s | speed-up | median case in the worker [ms] |",
        "|---:|---:|---:|---:|---:|",
    ]
    for workers, wall, rate, _, case in rows:
        lines.append(
            f"| {workers} | {wall:.2f} | {rate:.1f} | {rate / rows[0][2]:.2f} | {case * 1e3:.1f} |"
        )
    overhead = rows[0][1] / (speeds * 10) - single
    lines += [
        "",
        f"A single `solve_steady` (built solver reused) takes {single * 1e3:.2f} ms; the sweep's",
        f"wall time per case with 1 worker is {rows[0][1] / (speeds * 10) * 1e3:.2f} ms, i.e. an overhead of",
        f"{overhead * 1e3:.2f} ms per case (scenario validation for the case, parameter vector, result",
        "gathering, periodic atomic saves; the model is built once per worker and structure).",
    ]
    (HERE / "sweep.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
