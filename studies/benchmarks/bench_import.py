"""Start-up cost: `import towopt` and `towopt --help` against `import casadi, numpy`, each a
fresh Python process, alternating in one run (median and spread of the repeats).

Run: python studies/benchmarks/bench_import.py [repeats]  -> studies/benchmarks/import.md
Goals: `import towopt` and `towopt --help` within 2x of `import casadi, numpy` (issue "one
architecture"), `towopt steady` of a shipped scenario within 2.5x (issue "speed").
"""

import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

from timing import machine

HERE = Path(__file__).parent
COMMANDS = {
    "import casadi, numpy": [sys.executable, "-c", "import casadi, numpy"],
    "import towopt": [sys.executable, "-c", "import towopt"],
    "towopt --help": [shutil.which("towopt") or "towopt", "--help"],
    "import towopt; build a model": [
        sys.executable,
        "-c",
        "import towopt; towopt.build_system(towopt.load_scenario("
        "'scenarios/paper/cable460_straight.toml'))",
    ],
    "towopt steady (paper 460 m)": [
        shutil.which("towopt") or "towopt",
        "steady",
        "scenarios/paper/cable460_straight.toml",
    ],
}


def main():
    # towopt's modules byte-compiled first, as an install does and as casadi's and numpy's are:
    # a machine with PYTHONDONTWRITEBYTECODE set (this one) would otherwise compile them from
    # source at every start, which no installed package does
    subprocess.run(
        [sys.executable, "-m", "compileall", "-q", str(HERE.parents[1] / "towopt")], check=True
    )
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 and sys.argv[1].isdigit() else 9
    times = {name: [] for name in COMMANDS}
    for _ in range(repeats):  # alternating: each round runs every command once
        for name, cmd in COMMANDS.items():
            t0 = time.perf_counter()
            subprocess.run(cmd, check=True, capture_output=True, cwd=HERE.parents[1])
            times[name].append(time.perf_counter() - t0)
    base = statistics.median(times["import casadi, numpy"])
    lines = [
        "## Start-up: import and CLI",
        "",
        f"Machine: {machine()}. Each command a fresh process, {repeats} alternating rounds; "
        "median and (min-max) wall time.",
        "",
        "| command | median [s] | spread [s] | / import casadi, numpy |",
        "|---|---:|---:|---:|",
    ]
    for name, ts in times.items():
        med = statistics.median(ts)
        lines.append(f"| `{name}` | {med:.3f} | {min(ts):.3f}-{max(ts):.3f} | {med / base:.2f} |")
    (HERE / "import.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
