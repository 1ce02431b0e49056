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
SEED = 2026
RANGES = {  # what `draw` samples, and what the report says it sampled
    "length": (50.0, 1000.0),  # [m] uniform
    "elements": (1, 30),  # uniform integers, both ends included
    "knots": (1.0, 16.0),  # uniform
    "current": 1.0,  # [m/s] each horizontal component uniform in +-
    "radius": (100.0, 5000.0),  # [m] log-uniform
    "body": ("rigid", "point"),
}
RUN = {"duration": 20.0, "dt": 0.2}  # [s]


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


def run_case(length, elements, knots, current, radius, body, duration=RUN["duration"],
             dt=RUN["dt"]):  # fmt: skip
    """Outcomes: ('steady', 'converged' | 'failed with message' | 'DEFECT: ...'), the same for
    'turn' and for 'run' ('completed' | 'stopped with message'); ', flagged' is appended to
    a success that carries plausibility warnings (docs/model.md §8.5), listed under
    'warnings'."""
    out, flags = {}, []
    system = build_system(scenario(length, elements, knots, current, radius, body))
    res = solve_steady(system, throw=False)
    out["steady"] = _steady(res)
    flags += [f"steady: {w}" for w in res.warnings]
    if res.ok:
        turn = solve_steady_turn(system, radius, straight=res, throw=False)
        out["turn"] = _steady(turn)
        flags += [f"turn: {w}" for w in turn.warnings]
        run = simulate(system, duration=duration, dt=dt, backend="vm", throw=False)
        if run.ok:
            ok = np.all(np.isfinite(run.nodes)) and np.all(np.isfinite(run.element_tension))
            out["run"] = "completed" if ok else "DEFECT: non-finite state or tension"
            out["run"] += ", flagged" if ok and run.attrs["warnings"] else ""
            flags += [f"run: {w}" for w in run.attrs["warnings"]]
        else:
            out["run"] = "stopped with message" if run.message else "DEFECT: silent stop"
    if flags:
        out["warnings"] = "; ".join(flags)
    return out


def _steady(res):
    if res.ok:
        ok = np.all(np.isfinite(res.nodes)) and np.all(np.isfinite(res.element_tension))
        if not ok:
            return "DEFECT: non-finite converged state"
        return "converged, flagged" if res.warnings else "converged"
    return "failed with message" if res.message else "DEFECT: failed silently"


def draw(rng):
    r = RANGES
    return dict(
        length=float(rng.uniform(*r["length"])),
        elements=int(rng.integers(r["elements"][0], r["elements"][1] + 1)),
        knots=float(rng.uniform(*r["knots"])),
        current=(
            float(rng.uniform(-r["current"], r["current"])),
            float(rng.uniform(-r["current"], r["current"])),
            0.0,
        ),  # fmt: skip
        radius=float(np.exp(rng.uniform(*np.log(r["radius"])))),
        body=str(rng.choice(list(r["body"]))),
    )


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 100
    rng = np.random.default_rng(SEED)
    counts, defects, flagged = Counter(), [], []
    t0 = time.perf_counter()
    for i in range(n):
        case = draw(rng)
        try:
            outcome = run_case(**case)
        except Exception as exc:  # anything escaping is a defect to report
            outcome = {"exception": f"DEFECT: {type(exc).__name__}: {exc}"}
        if "warnings" in outcome:
            flagged.append((i, case, outcome.pop("warnings")))
        for stage, result in outcome.items():
            counts[(stage, result)] += 1
            if result.startswith("DEFECT"):
                defects.append((case, stage, result))
        print(i, outcome, flush=True)
    r = RANGES
    lines = [
        "# Robustness campaign",
        "",
        f"{n} random cases (seed {SEED}) in {time.perf_counter() - t0:.0f} s: cable "
        f"{r['length'][0]:g}-{r['length'][1]:g} m with {r['elements'][0]}-{r['elements'][1]} "
        f"elements, {r['knots'][0]:g}-{r['knots'][1]:g} kn, horizontal current components "
        f"within +-{r['current']:g} m/s, U-turn radius {r['radius'][0]:g}-{r['radius'][1]:g} m "
        f"(log-uniform), body {' or '.join(r['body'])}; steady straight tow, steady turn and "
        f"a {RUN['duration']:g} s run (dt = {RUN['dt']:g} s) through the start of the U-turn.",
        "'flagged': a result that carries plausibility warnings (docs/model.md §8.5).",
        "",
        "| stage | outcome | cases |",
        "|---|---|---:|",
    ]
    for (stage, result), k in sorted(counts.items()):
        lines.append(f"| {stage} | {result} | {k} |")
    lines += ["", f"Defects: {len(defects)}"] + [f"- {c}: {s}: {r}" for c, s, r in defects]
    lines += ["", f"Flagged cases: {len(flagged)}"]
    lines += [f"- case {i} {c}: {w}" for i, c, w in flagged]
    (HERE / "REPORT.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
