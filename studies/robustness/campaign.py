"""Randomized robustness campaign: random valid cables, speeds, currents and turns; every
steady solve must converge or say why, every short run finish without NaN or stop with a
clear error. Run: python studies/robustness/campaign.py [N] -> studies/robustness/REPORT.md
(the test suite runs a few cases of the same generator with a fixed seed)."""

import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

from towopt import (
    build_system,
    parse_scenario,
    simulate,
    solve_steady,
    solve_steady_turn,
)

HERE = Path(__file__).parent


def scenario(length, elements, knots, current, radius, body):
    section = {
        "length": length,
        "elements": elements,
        "diameter": 0.0411,
        "mass_per_length": 5.2,
        "axial_stiffness": 2.625e7,
        "drag": {"law": "bare", "scale": 1.8},
    }
    bodies = {
        "rigid": {"type": "rigid", "preset": "paper"},
        "point": {"type": "point", "mass": 800.0, "volume": 0.1, "drag_area": 0.3},
    }
    tow = {"type": "uturn", "speed_knots": knots, "radius": radius, "turn_start": 5.0}
    return parse_scenario(
        {
            "name": "campaign case",
            "environment": {"current": list(current)},
            "cable": {"sections": [section]},
            "body": bodies[body],
            "tow": tow,
        }
    )


def run_case(length, elements, knots, current, radius, body, duration=20.0, dt=0.2):
    """Outcomes: ('steady', 'converged' | 'failed with message' | 'DEFECT: ...'), the same for
    'turn' and for 'run' ('completed' | 'stopped with message')."""
    out = {}
    system = build_system(scenario(length, elements, knots, current, radius, body))
    res = solve_steady(system, throw=False)
    out["steady"] = _steady(res)
    if res.ok:
        out["turn"] = _steady(solve_steady_turn(system, radius, straight=res, throw=False))
        run = simulate(system, duration=duration, dt=dt, backend="vm", throw=False)
        if run.ok:
            ok = np.all(np.isfinite(run.nodes)) and np.all(np.isfinite(run.element_tension))
            out["run"] = "completed" if ok else "DEFECT: non-finite state or tension"
        else:
            out["run"] = "stopped with message" if run.message else "DEFECT: silent stop"
    return out


def _steady(res):
    if res.ok:
        ok = np.all(np.isfinite(res.nodes)) and np.all(np.isfinite(res.element_tension))
        return "converged" if ok else "DEFECT: non-finite converged state"
    return "failed with message" if res.message else "DEFECT: failed silently"


def draw(rng):
    return dict(
        length=float(rng.uniform(50, 1000)),
        elements=int(rng.integers(1, 31)),
        knots=float(rng.uniform(1, 16)),
        current=(float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), 0.0),
        radius=float(np.exp(rng.uniform(np.log(100), np.log(5000)))),
        body=str(rng.choice(["rigid", "point"])),
    )


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 100
    rng = np.random.default_rng(2026)
    counts, defects = Counter(), []
    t0 = time.perf_counter()
    for i in range(n):
        case = draw(rng)
        try:
            outcome = run_case(**case)
        except Exception as exc:  # anything escaping is a defect to report
            outcome = {"exception": f"DEFECT: {type(exc).__name__}: {exc}"}
        for stage, result in outcome.items():
            counts[(stage, result)] += 1
            if result.startswith("DEFECT"):
                defects.append((case, stage, result))
        print(i, outcome, flush=True)
    lines = [
        "# Robustness campaign",
        "",
        f"{n} random cases (seed 2026) in {time.perf_counter() - t0:.0f} s:",
        "cable 50-1000 m with 1-30 elements, 1-16 kn, horizontal current up to 1 m/s each way,",
        "U-turn radius 100-5000 m, rigid paper body or point body; steady straight tow, steady",
        "turn and a 20 s run (dt = 0.2 s) through the start of the U-turn.",
        "",
        "| stage | outcome | cases |",
        "|---|---|---:|",
    ]
    for (stage, result), k in sorted(counts.items()):
        lines.append(f"| {stage} | {result} | {k} |")
    lines += ["", f"Defects: {len(defects)}"] + [f"- {c}: {s}: {r}" for c, s, r in defects]
    (HERE / "REPORT.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
