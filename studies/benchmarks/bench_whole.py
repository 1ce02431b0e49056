"""Whole-process time of towopt and MoorDyn on the same 2000 s U-turn, 12 to 240 elements:
python studies/benchmarks/bench_whole.py [--quick] [--fine]  (needs `pip install -e ".[peers]"`)

Each run is a fresh process started by this script: `towopt run` of the scenario (its
first run with an empty compile cache, then with the cache warm), and a MoorDyn driver
that imports numpy and moordyn only, reads the tow point's path (computed beforehand) and
steps MoorDyn v2 (RK2, its input from the same scenario) with a coupling step of 0.5 s.
Alternating repeats (towopt, MoorDyn, towopt, ...); medians with the spread. Writes
whole.md.
"""

import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import tomli_w
from timing import machine

HERE = Path(__file__).parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT / "studies/peers/moordyn"))

from compare import spun_up  # noqa: E402
from translate import peer_scenario_data  # noqa: E402

from towopt.moordyn import moordyn_input  # noqa: E402
from towopt.scenario import parse_scenario  # noqa: E402
from towopt.simulation import AUTO_COMPILE_WORK  # noqa: E402
from towopt.towpath import build_tow_path  # noqa: E402

UTURN = {"type": "uturn", "speed_knots": 10.0, "radius": 1000.0, "turn_start": 200.0}
DURATION = 2000.0  # [s] simulated
COUPLING = 0.5  # [s] MoorDyn's coupling step (its internal step dtM is below)
RAMP = 200.0  # [s] MoorDyn's start: from rest, the speed ramped over half of this
CASES = [(1, 1.0), (1, 0.1), (5, 1.0), (10, 1.0)]  # (element factor, towopt dt [s])
FINE = [(20, 1.0)]  # with --fine: 240 elements (MoorDyn then takes minutes a run)
COURANT = 0.8
"""MoorDyn's dtM: this fraction of the shortest segment's axial wave transit l / sqrt(EA/mu),
halved until the run is stable (its explicit RK2 is unstable near the transit time)."""
REPEATS = {1: 9, 5: 3, 10: 3, 20: 1}  # alternating repeats per element factor
MOORDYN_TIME = {1: 2000.0, 5: 2000.0, 10: 200.0, 20: 40.0}
"""[s] simulated by MoorDyn per element factor: its step, limited by the stiffness damping
(below), makes 2000 s take tens of minutes on fine meshes; its cost per step does not
depend on the state, so its time is scaled to 2000 s: start-up + stepping x 2000 / T."""
DRIVER = """
import sys, numpy as np, moordyn
inp, path, coupling, steps = sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4])
x = np.load(path)[:steps]  # [steps, 6]: the tow point's position and velocity, z up
system = moordyn.Create(inp)
moordyn.Init(system, list(x[0, :3]), list(x[0, 3:]))  # at rest
body = moordyn.GetPoint(system, moordyn.GetNumberPoints(system))
depth = []
for i, row in enumerate(x):
    moordyn.Step(system, list(row[:3]), list(row[3:]), i * coupling, coupling)
    depth.append(-moordyn.GetPointPos(body)[2])
moordyn.Close(system)
if not np.all(np.isfinite(depth)) or max(np.abs(depth)) > 1e5:
    sys.exit(3)
"""


def transit(sc) -> float:
    """The shortest axial wave transit of a segment [s]."""
    return min(
        s.length / s.elements / np.sqrt(s.axial_stiffness / s.mass_per_length)
        for s in sc.cable.sections
    )


def write_case(folder: Path, factor: int) -> tuple[Path, object, Path]:
    data = peer_scenario_data(335.0, 9, 10.0, UTURN, refine=factor)
    scenario_file = folder / f"uturn_{factor}.toml"
    scenario_file.write_text(tomli_w.dumps(data))
    sc = parse_scenario(data)
    state = spun_up(build_tow_path(sc.tow), RAMP)
    times = np.arange(int(round(DURATION / COUPLING))) * COUPLING
    flip = np.array([1.0, 1.0, -1.0])  # z up, 1 m below MoorDyn's surface
    rows = [np.concatenate([state(t)[0] * flip - [0, 0, 1.0], state(t)[1] * flip]) for t in times]
    rows = np.array(rows)
    rows[:, :2] -= rows[0, :2]  # from above the hanging lines of MoorDyn's input
    tow_file = folder / f"tow_{factor}.npy"
    np.save(tow_file, rows)
    return scenario_file, sc, tow_file


def moordyn_run(driver: Path, folder: Path, sc, tow: Path, dtm: float, simulated: float):
    """(wall [s] of a MoorDyn process simulating `simulated` s, dtM [s]), dtM halved until
    the run is stable."""
    steps = str(int(round(simulated / COUPLING)))
    while True:
        md_input = folder / "moordyn.txt"
        md_input.write_text(moordyn_input(sc, dt=dtm, clearance=0.0))
        command = [sys.executable, str(driver), str(md_input), str(tow), str(COUPLING), steps]
        try:
            return timed(command), dtm
        except RuntimeError:
            dtm /= 2
            print("MoorDyn unstable: dtM halved to", dtm, flush=True)


def timed_output(command: list[str], env: dict | None = None) -> tuple[float, str]:
    """(wall time [s], stdout) of a process."""
    start = time.perf_counter()
    run = subprocess.run(command, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - start
    if run.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed ({run.returncode}): {run.stderr[-800:]}")
    return wall, run.stdout


def timed(command: list[str], env: dict | None = None) -> float:
    return timed_output(command, env)[0]


def backend_taken(stdout: str) -> str:
    """The backend a `towopt run` says it ran on ('... (vm, 2000 steps)')."""
    found = re.search(r"\((vm|compiled), \d+ steps\)", stdout)
    return found.group(1) if found else "?"


def towopt_command(scenario: Path, dt: float, out: Path, backend: str = "compiled") -> list[str]:
    program = str(Path(sys.executable).with_name("towopt"))  # the installed command
    return [
        program,
        "run",
        str(scenario),
        "-o",
        str(out),
        "--dt",
        str(dt),
        "--duration",
        str(DURATION),
        "--backend",
        backend,
        "-q",
    ]


def spread(values) -> str:
    return f"{np.median(values):.2f} ({np.min(values):.2f}-{np.max(values):.2f})"


def main():
    quick = "--quick" in sys.argv
    cases = CASES[:3] if quick else CASES + (FINE if "--fine" in sys.argv else [])
    folder = Path(tempfile.mkdtemp(prefix="towopt-bench-"))
    driver = folder / "moordyn_driver.py"
    driver.write_text(DRIVER)
    warm = folder / "cache"
    lines = [
        "## Whole process: towopt and MoorDyn, 2000 s U-turn (460 m, 10 kn, point body)",
        "",
        f"Machine: {machine()}. Each run a fresh process started by `bench_whole.py`.",
        "towopt: `towopt run SCENARIO --dt DT --duration 2000 --backend compiled -q` (steady",
        "start, the run, NetCDF written); 'first run' with an empty compile cache, so the",
        "compile is counted, 'cached' with the cache warm. MoorDyn 2.x: a Python driver that",
        "imports numpy and moordyn only, steps the same system (RK2 at dtM, coupling step",
        f"{COUPLING} s) for the same 2000 s: from rest (MoorDyn's initial condition has no",
        f"flow), the speed ramped up over {RAMP / 2:.0f} s, then the U-turn path, computed",
        "beforehand (not timed). Its cost per step does not depend on the state; its accuracy",
        "against a common reference is in the peers study. dtM: the largest stable of",
        f"{COURANT} x the shortest segment's axial wave transit halved (its stiffness damping",
        "BA = 0.01 s x EA, the scenario's, limits an explicit step to about l^2 / (c_d c^2)",
        "on fine segments, c the axial wave speed). Where MoorDyn simulated less than 2000 s",
        "its time is scaled to 2000 s: its start-up (a one-step run) + the rest x 2000 / T;",
        "start-up and stepping measured in this run.",
        "Alternating repeats (towopt cached, MoorDyn); medians (min-max) [s]. 'auto, first",
        "run': the same command with `--backend auto` (the default) and an empty cache, one",
        "run: the backend it chose (docs/model.md §7.4: runs of fewer than",
        f"{AUTO_COMPILE_WORK} element-steps, steps x elements, are not compiled for; with the",
        "stepper cached, auto takes it, as in 'cached').",
        "",
        "| elements | towopt dt [s] | MoorDyn dtM [s] | MoorDyn simulated [s] | repeats |"
        " towopt first run | towopt cached | MoorDyn, for 2000 s | towopt first / MoorDyn |"
        " towopt cached / MoorDyn | auto, first run [s] (backend) | auto first / MoorDyn |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for factor, dt in cases:
        scenario, sc, tow = write_case(folder, factor)
        dtm = float(COURANT * transit(sc))
        simulated = MOORDYN_TIME[factor]
        start_up, dtm = moordyn_run(driver, folder, sc, tow, dtm, COUPLING)  # one step: start-up
        out = folder / "run.nc"
        fresh = {**os.environ, "TOWOPT_CACHE": tempfile.mkdtemp(dir=folder)}
        first = timed(towopt_command(scenario, dt, out), fresh)
        fresh_auto = {**os.environ, "TOWOPT_CACHE": tempfile.mkdtemp(dir=folder)}
        first_auto, said = timed_output(towopt_command(scenario, dt, out, "auto"), fresh_auto)
        env = {**os.environ, "TOWOPT_CACHE": str(warm)}
        timed(towopt_command(scenario, dt, out), env)  # warms the shared cache
        walls = {"towopt": [], "MoorDyn": []}
        for _ in range(1 if quick else REPEATS[factor]):
            walls["towopt"].append(timed(towopt_command(scenario, dt, out), env))
            wall, dtm = moordyn_run(driver, folder, sc, tow, dtm, simulated)
            walls["MoorDyn"].append(start_up + (wall - start_up) * DURATION / simulated)
            print(factor, dt, walls["towopt"][-1], walls["MoorDyn"][-1], flush=True)
        ratio = np.array(walls["towopt"]) / np.array(walls["MoorDyn"])
        md_median = np.median(walls["MoorDyn"])
        lines.append(
            f"| {12 * factor} | {dt:g} | {dtm:.3g} | {simulated:g} | {len(ratio)} | {first:.2f} | "
            f"{spread(walls['towopt'])} | {spread(walls['MoorDyn'])} | "
            f"{first / md_median:.3f} | {spread(ratio)} | {first_auto:.2f} ({backend_taken(said)})"
            f" | {first_auto / md_median:.3f} |"
        )
    (HERE / "whole.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
