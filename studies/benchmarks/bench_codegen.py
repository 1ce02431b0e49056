"""Benchmark: per-step cost of the compiled backend against the Python (VM) backend as the
model grows, with generation and compile times (SX expansion up to compile.SX_CODEGEN_ELEMENTS
elements, the MX map graph above).

Run: python studies/benchmarks/bench_codegen.py [--quick]  -> studies/benchmarks/codegen.md
"""

import sys
import time
from pathlib import Path

from bench_steady import scaled
from timing import machine, median_time

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from reporting import fresh_compile_cache  # noqa: E402

from towopt import Newmark, Simulator, build_system, build_tow_path, load_scenario
from towopt.compile import SX_CODEGEN_ELEMENTS

HERE = Path(__file__).parent
UTURN = HERE.parents[1] / "scenarios/paper/cable460_uturn_15kn.toml"


def main():
    sizes = (12, 200) if "--quick" in sys.argv else (12, 200, 1000)
    with fresh_compile_cache():  # compile times are real
        rows = measure(sizes)
    report(rows)


def measure(sizes):
    rows = []
    for n in sizes:
        sc = scaled(n)
        sc = sc.model_copy(
            update={"tow": load_scenario(UTURN).tow.model_copy(update={"turn_start": 0.0})}
        )
        system = build_system(sc)
        path = build_tow_path(sc.tow)
        steps = 100 if n >= 200 else 1000
        per = {}
        for backend in ("vm", "compiled"):
            t0 = time.perf_counter()
            sim = Simulator(system, path, integrator=Newmark(), output_every=10, backend=backend)
            setup = time.perf_counter() - t0
            x = sim.initial_state()
            wall = median_time(
                lambda sim=sim, x=x, steps=steps: sim.run(steps * 0.1, 0.1, initial=x), repeats=3
            )
            per[backend] = (setup, wall / steps * 1e6)
        n_el = system.layout.n_elements
        rows.append(
            (n_el, "SX" if n_el <= SX_CODEGEN_ELEMENTS else "MX map", *per["vm"], *per["compiled"])
        )
        print(rows[-1], flush=True)
    return rows


def report(rows):
    lines = [
        "## Compiled backend vs the Python (VM) path",
        "",
        f"Machine: {machine()}. 460 m cable refined,",
        "U-turn at 15 kn from t = 0, dt = 0.1 s, medians of 3.",
        "",
        "| elements | generated from | VM setup [s] | VM per step [us] | codegen + compile [s] |"
        " compiled per step [us] | VM / compiled |",
        "|---:|---|---:|---:|---:|---:|---:|",
    ]
    for n, src, vs, vp, cs, cp in rows:
        lines.append(f"| {n} | {src} | {vs:.2f} | {vp:.0f} | {cs:.1f} | {cp:.0f} | {vp / cp:.1f} |")
    (HERE / "codegen.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
