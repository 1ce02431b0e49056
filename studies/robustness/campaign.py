"""Randomized robustness campaign over the whole feature set.

Each case is a random scenario drawn from every feature that has landed: one to three
sections of bare, faired or synthetic cable with any drag law and either speed convention,
6 to 240 elements, inline attachments, a rigid, point, free or anchored end, uniform or
sheared currents, a flat or profiled seabed, sea states with the ship's motion, a length or
tension winch, straight tows, turns, U-turns and legs, both integrators and both
compression laws; and a few deliberately broken inputs. Each computes a steady tow, a
steady turn or a short run, exactly as `towopt sweep` computes its cases
(`towopt.sweep.compute_cases`, on the local process pool, or Dask with `--dask`). Every case
must succeed with finite results or fail with a message and a class (input, numerical,
physical, infeasible); anything else is a defect.

Run: python studies/robustness/campaign.py [N] [--workers W] [--dask]
  -> studies/robustness/REPORT.md (N = 1000 by default; the test suite runs a few cases of
  the same generator with its seed, tests/test_campaign.py).
"""

import argparse
import math
import re
import sys
import time
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

HERE = Path(__file__).parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT / "studies"))

from reporting import towopt_source  # noqa: E402

from towopt.sweep import compute_cases  # noqa: E402

SEED = 2026
CASES = 1000
EXAMPLES = ROOT / "scenarios" / "examples"  # the ship's RAOs of the sea-state cases
OUTPUTS = [
    "max:body_depth",
    "min:body_depth",
    "max:tension_tow_point",
    "min:tension_tow_point",
    "final:tension_body",
]
COMPUTE = {"steady": 0.15, "steady-turn": 0.15, "simulation": 0.70}
CABLES = {  # diameter [m], mass per length [kg/m], EA [N], added-mass coefficient
    "bare": (0.0411, 5.2, 2.625e7, 1.0),
    "faired": (0.08, 8.32, 2.625e7, 0.25),
    "synthetic": (0.03, 0.9, 2.0e6, 1.0),
}
DRAGS = {
    "bare": {"law": "bare", "scale": 1.8},
    "fairing": {"law": "fairing", "scale": 0.15},
    "crossflow": {"law": "crossflow", "normal": 1.2, "tangential": 0.03},
    "table": {
        "law": "table",
        "angle_deg": [0.0, 30.0, 60.0, 90.0],
        "normal": [0.0, 0.4, 1.0, 1.2],
        "tangential": [0.03, 0.025, 0.012, 0.0],
    },
}
BROKEN = {  # deliberately bad inputs: each must be refused as "input"
    "negative length": ("cable", "sections", 0, "length", -10.0),
    "zero elements": ("cable", "sections", 0, "elements", 0),
    "unknown key": ("cable", "sections", 0, "colour", "red"),
    "density as text": ("environment", "water_density", "heavy"),
}
BROKEN_FRACTION = 0.02
RUN_TIME = (20.0, 40.0)  # [s] simulated per run: uniform
DT = (0.1, 0.2, 0.5, 1.0)  # [s] steps drawn from


def draw(rng) -> dict:
    """One random case: {"scenario": mapping, "compute", "turn", "features", "broken"}."""
    f = {}  # the features drawn, for the report's coverage table
    length = float(rng.uniform(50.0, 1000.0))
    elements = int(round(math.exp(rng.uniform(math.log(6), math.log(240)))))
    n_sections = int(rng.choice([1, 2, 3], p=[0.5, 0.3, 0.2]))
    n_sections = min(n_sections, elements)
    shares = rng.dirichlet(np.ones(n_sections) * 3.0)
    counts = np.maximum(1, np.round(shares * elements)).astype(int)
    counts[0] += elements - counts.sum() if counts[0] + elements - counts.sum() >= 1 else 0
    sections = []
    for i in range(n_sections):
        kind = str(rng.choice(list(CABLES)))
        drag = str(rng.choice(list(DRAGS)))
        d, mu, ea, cm = CABLES[kind]
        sections.append(
            {
                "name": f"{kind}{i}",
                "length": length * float(shares[i]),
                "elements": int(counts[i]),
                "diameter": d,
                "mass_per_length": mu,
                "axial_stiffness": ea,
                "added_mass_coefficient": cm,
                "drag": DRAGS[drag],
            }
        )
        f[f"cable {kind}"] = f[f"drag law {drag}"] = 1
    n_el = sum(s["elements"] for s in sections)
    f["elements " + next(b for b in ("6-20", "21-60", "61-120", "121-240")
                         if n_el <= int(b.split("-")[1]))] = 1  # fmt: skip
    cable = {
        "drag_speed": str(rng.choice(["total", "component"])),
        "compression": str(rng.choice(["none", "bilateral"], p=[0.85, 0.15])),
        "damping": {"stiffness": float(rng.choice([0.0, 0.01]))},
        "sections": sections,
    }
    f[f"drag speed {cable['drag_speed']}"] = f[f"compression {cable['compression']}"] = 1
    nodes = _nodes(sections)
    n_att = int(rng.choice([0, 1, 2], p=[0.6, 0.3, 0.1]))
    inner = list(range(1, len(nodes) - 1))
    if n_att and inner:
        picks = sorted(rng.choice(inner, size=min(n_att, len(inner)), replace=False))
        cable["attachments"] = [
            {
                "name": f"attachment{k}",
                "position": nodes[j],
                "mass": float(rng.uniform(20.0, 1500.0)),
                "volume": float(rng.uniform(0.0, 0.5)),
                "drag_area": float(rng.uniform(0.0, 0.5)),
                "added_mass": float(rng.uniform(0.0, 200.0)),
                "lift_area": float(rng.choice([0.0, rng.uniform(-0.3, 1.0)])),
            }
            for k, j in enumerate(picks)
        ]
        f["attachments"] = 1
    end = str(rng.choice(["rigid", "point", "free", "fixed"], p=[0.4, 0.45, 0.05, 0.1]))
    f[f"end {end}"] = 1
    if end == "rigid":
        body = {"type": "rigid", "preset": "paper"}
    elif end == "point":
        volume = float(rng.uniform(0.01, 0.5))
        body = {"type": "point", "mass": float(rng.uniform(100.0, 3000.0)), "volume": volume}
        body |= {"drag_area": float(rng.uniform(0.05, 1.0)), "added_mass": 1025.0 * volume}
    elif end == "free":
        body = {"type": "free"}
    else:  # anchored: a slack mooring-like line from a fixed tow point
        reach = length * float(rng.uniform(0.5, 0.95))
        angle = float(rng.uniform(0.2, 1.3))
        body = {"type": "fixed", "position": [reach * math.cos(angle), 0.0,
                                              reach * math.sin(angle)]}  # fmt: skip
    environment = {}
    current = str(rng.choice(["still", "uniform", "profile"], p=[0.4, 0.3, 0.3]))
    f[f"current {current}"] = 1
    if current == "uniform":
        environment["current"] = [float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), 0.0]
    elif current == "profile":
        environment["current_profile"] = {
            "depth": [0.0, float(rng.uniform(20, 150)), float(rng.uniform(200, 800))],
            "speed": [float(v) for v in rng.uniform(0.0, 1.2, 3)],
            "towards_deg": [float(v) for v in rng.uniform(0.0, 360.0, 3)],
        }
    seabed = (
        "none"
        if end == "fixed"
        else str(rng.choice(["none", "flat", "profile"], p=[0.7, 0.2, 0.1]))
    )
    f[f"seabed {seabed}"] = 1
    if seabed == "flat":
        environment["seabed"] = {"depth": length * float(rng.uniform(0.3, 1.2))}
    elif seabed == "profile":
        depth = length * float(rng.uniform(0.3, 1.2))
        environment["seabed"] = {
            "x": [-3000.0, -500.0, 0.0, 500.0, 3000.0],
            "depth": [float(depth * v) for v in rng.uniform(0.7, 1.3, 5)],
        }
    data = {"name": "campaign case", "environment": environment, "cable": cable, "body": body}
    knots = float(rng.uniform(1.0, 16.0))
    radius = float(math.exp(rng.uniform(math.log(100), math.log(5000))))
    side = str(rng.choice(["starboard", "port"]))
    tow = (
        "fixed"
        if end == "fixed"
        else str(rng.choice(["straight", "turn", "uturn", "legs"], p=[0.35, 0.2, 0.25, 0.2]))
    )
    f[f"tow {tow}"] = 1
    data["tow"] = {
        "fixed": {"type": "fixed"},
        "straight": {"type": "straight", "speed_knots": knots},
        "turn": {"type": "turn", "speed_knots": knots, "radius": radius, "angle_deg": 90.0,
                 "turn_start": 5.0, "direction": side},
        "uturn": {"type": "uturn", "speed_knots": knots, "radius": radius, "turn_start": 5.0,
                  "direction": side},
        "legs": {"type": "legs", "speed_knots": knots, "ramp_time": 10.0, "legs": [
            {"type": "straight", "length": 50.0},
            {"type": "arc", "radius": radius, "angle_deg": 45.0, "direction": side,
             "speed_knots": float(rng.uniform(1.0, 16.0))}]},
    }[tow]  # fmt: skip
    if tow != "fixed" and rng.random() < 0.2:
        wave = str(rng.choice(["jonswap", "regular"]))
        environment["waves"] = (
            {"spectrum": "jonswap", "hs": float(rng.uniform(1.0, 5.0)),
             "tp": float(rng.uniform(6.0, 14.0)), "components": 60}
            if wave == "jonswap"
            else {"spectrum": "regular", "height": float(rng.uniform(1.0, 4.0)),
                  "period": float(rng.uniform(6.0, 14.0))}
        )  # fmt: skip
        environment["waves"]["direction_deg"] = float(rng.uniform(0.0, 360.0))
        data["ship"] = {"raos": "survey_ship_raos.csv", "tow_point": [-40.0, 0.0, 6.0]}
        data["ship"]["ramp_time"] = 10.0
        f[f"waves {wave}"] = 1
    winch = str(rng.choice(["none", "length", "tension"], p=[0.7, 0.15, 0.15]))
    # a winch needs a free end and 1 m of top section per element (its least length)
    if end == "fixed" or sections[0]["length"] < sections[0]["elements"] + 1.0:
        winch = "none"
    f[f"winch {winch}"] = 1
    below_top = length - sections[0]["length"]
    if winch == "length":
        target = max(
            below_top + sections[0]["elements"] + 5.0, length * float(rng.uniform(0.8, 1.2))
        )
        data["winch"] = {"mode": "length", "commands": [[2.0, target]], "max_rate": 1.0}
    elif winch == "tension":
        data["winch"] = {"mode": "tension", "target_tension": float(rng.uniform(2e3, 4e4))}
    integrator = str(rng.choice(["newmark", "generalized-alpha"]))
    f[f"integrator {integrator}"] = 1
    dt = float(rng.choice(DT))
    data["simulation"] = {
        "duration": dt * round(float(rng.uniform(*RUN_TIME)) / dt),  # whole steps
        "dt": dt,
        "output_every": int(rng.integers(1, 6)),
        "integrator": integrator,
    }
    compute = str(rng.choice(list(COMPUTE), p=list(COMPUTE.values())))
    if end == "fixed" or (compute == "steady-turn" and tow == "fixed"):
        compute = "steady" if compute == "steady-turn" else compute
    f[f"compute {compute}"] = 1
    broken = ""
    if rng.random() < BROKEN_FRACTION:
        broken = str(rng.choice(list(BROKEN)))
        *where, value = BROKEN[broken]
        target = data
        for key in where[:-1]:
            target = target[key]
        target[where[-1]] = value
        f["broken input"] = 1
    turn = {"radius": radius, "direction": side}
    return {"scenario": data, "compute": compute, "turn": turn, "features": f, "broken": broken}


def _nodes(sections) -> list[float]:
    out, start = [0.0], 0.0
    for s in sections:
        out += [start + s["length"] * (k + 1) / s["elements"] for k in range(s["elements"])]
        start += s["length"]
    return out


def task(index: int, case: dict) -> tuple:
    """The sweep's task for a case (towopt.sweep.compute_cases)."""
    sim = {"duration": None, "dt": None, "outputs": OUTPUTS}
    return (index, case["scenario"], str(EXAMPLES), case["compute"], {}, case["turn"], sim)


def outcome(case: dict, result: tuple) -> tuple[str, str]:
    """(class, note) of a computed case: "ok", one of the failure classes, or "DEFECT"."""
    _, out, error, _, failure, _ = result
    if error:
        if not failure:
            return "DEFECT", f"failed without a class: {error}"
        if case["broken"] and failure != "input":
            return "DEFECT", f"broken input ({case['broken']}) classed {failure}: {error}"
        if failure == "error":
            return "DEFECT", f"an error inside CasADi: {error}"
        return failure, error
    if case["broken"]:
        return "DEFECT", f"broken input ({case['broken']}) was accepted"
    bad = [k for k, v in out.items() if v is None and "utilization" not in k]
    bad += [k for k, v in out.items() if v is not None and not np.isfinite(v)]
    if bad:
        return "DEFECT", f"non-finite outputs {bad}"
    return "ok", ""


KNOWN = [  # (pattern in a failure's message, its cause as investigated): interpretation
    (r"ScenarioError: case: (cable\.sections\.\d+\.(length|elements|colour)|"
     r"environment\.water_density)", "a deliberately broken input (BROKEN), refused"),
    (r"drum's limit stops the winch", "the target needs more or less cable than the drum "
     "allows (targets are drawn at random): infeasible, reported with the pull at the limit"),
    (r"times the scenario's\) the pull reaches only", "the pull grows too slowly with the "
     "length to reach the target within 5 times the scenario's cable (in the case of seed "
     "2026 looked at: 920 m at 3.2 kn, 13.5 kN, 4600 m give 17 kN for a 39 kN target): "
     "unreachable in practice, reported where the search stopped"),
    (r"the tension crosses the target between", "the final solve from the bracketed length "
     "failed: in the case looked at (80 m over a 26 m bed) the pull is not monotonic in the "
     "length, the body lifting off the bed as the cable shortens"),
    (r"the held tow did not converge beyond", "the tension winch's length search "
     "(docs/model.md §6.4) stopped on a held tow that did not converge: not investigated"),
    (r"body already circles within", "the body has come to the turn's centre: no steady "
     "turn of this kind (docs/model.md §6.2)"),
    (r"raising the seabed stalled|with the bed raised to its depth", "the body's free depth "
     "lies far below the bed, so it is dragged along it: no steady tow found on the "
     "frictionless bed (docs/model.md §6.4); a run from a tow clear of the bed is the way"),
    (r"stalled at R = [\d.]+ m; converged to a compressed", "bilateral compression in a "
     "steady turn: Newton found a compressed state and says so (docs/model.md §6.4)"),
    (r"likely a spurious root", "bilateral compression: Newton found a compressed state and "
     "says so (docs/model.md §6.4)"),
    (r"Newton did not converge; .* halvings", "a run's step failed after its halvings "
     "(time, residual and step in the message). Looked at in the five of seed 2026: a cable "
     "in waves gone slack (a free end) or, with bilateral compression, compressed to -0.4 "
     "and -12.6 kN; a light synthetic line with heavy clumps strained 2.1-2.3 %, beyond its "
     "elastic range (flagged). Extreme states, not fixed"),
    (r"continuation in 1/R stalled", "a steady turn over the bed: the body and part of the "
     "cable on it, the body drawn in towards the turn's centre (32 m from it in the case of "
     "seed 2026), short of the 5 % that marks it unreachable"),
]  # fmt: skip
"""What the investigation of the campaign's failures found (docs/model.md §6.2, §6.4); a
failure matching none is listed as not investigated."""


def cause(message: str) -> str:
    """The investigated cause of a failure message, or '' if none matches."""
    return next((why for pattern, why in KNOWN if re.search(pattern, message)), "")


def summary(message: str) -> str:
    """A failure message with its numbers blanked: cases failing the same way group."""
    return re.sub(r"-?\d+(\.\d+)?(e[-+]?\d+)?", "#", message)[:160]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("cases", nargs="?", type=int, default=CASES)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--dask", action="store_true", help="on an in-process Dask cluster")
    args = ap.parse_args()
    prov = towopt_source()
    rng = np.random.default_rng(SEED)
    cases = [draw(rng) for _ in range(args.cases)]
    tasks = [task(i, c) for i, c in enumerate(cases)]
    t0 = time.perf_counter()
    results = {}
    from tqdm import tqdm

    for result in tqdm(
        compute_cases(tasks, args.workers, "local" if args.dask else None),
        total=len(tasks),
        unit="case",
        mininterval=5.0,
    ):
        results[result[0]] = result
    wall = time.perf_counter() - t0
    report(cases, results, wall, args, prov)


def report(cases, results, wall, args, prov):
    classes, by_compute, groups = Counter(), defaultdict(Counter), defaultdict(list)
    causes = {}
    coverage, seconds = Counter(), []
    for i, case in enumerate(cases):
        cls, note = outcome(case, results[i])
        classes[cls] += 1
        by_compute[case["compute"]][cls] += 1
        coverage.update(case["features"])
        seconds.append(results[i][5])
        if cls != "ok":
            groups[(cls, summary(note))].append(i)
            causes[(cls, summary(note))] = cause(note)
        if results[i][3] and cls == "ok":
            classes["ok, flagged"] += 1
    order = ["ok", "input", "numerical", "physical", "infeasible", "interrupted", "DEFECT"]
    path = "Dask (in-process cluster)" if args.dask else f"{args.workers} local processes"
    lines = [
        "# Robustness campaign over the whole feature set",
        "",
        f"Generated by `python studies/robustness/campaign.py {args.cases} --workers "
        f"{args.workers}{' --dask' if args.dask else ''}` ({prov}). Every number below is "
        "from that one run.",
        "",
        f"{len(cases)} random cases (seed {SEED}), computed as `towopt sweep` computes its "
        f"cases (`towopt.sweep.compute_cases`) on {path}: wall time {wall:.0f} s; per case "
        f"median {np.median(seconds):.1f} s, max {np.max(seconds):.1f} s (model build "
        "included). A case succeeds with finite outputs, or fails with a message and a class; "
        "anything else (a failure without a class, a broken input accepted or classed "
        "otherwise, a non-finite output, an error inside CasADi) is a DEFECT.",
        "",
        "| outcome | " + " | ".join(COMPUTE) + " | all |",
        "|---|" + "---:|" * (len(COMPUTE) + 1),
    ]
    for cls in order:
        row = [by_compute[c][cls] for c in COMPUTE]
        lines.append(f"| {cls} | " + " | ".join(map(str, row)) + f" | {classes[cls]} |")
    lines += [
        f"| total | {' | '.join(str(sum(by_compute[c].values())) for c in COMPUTE)} | "
        f"{len(cases)} |",
        "",
        f"Completed cases that carry plausibility warnings (docs/model.md §8.5): "
        f"{classes['ok, flagged']}. Defects: {classes['DEFECT']}. NaN in a completed "
        f"result: {sum(1 for g in groups if 'non-finite' in g[1])} group(s).",
        "",
        "## Failures, grouped by message (numbers blanked)",
        "",
        "The cause column is interpretation: what the investigation of such failures found "
        "(`KNOWN` in the script; docs/model.md §6.2, §6.4), matched on the message.",
        "",
        "| class | cases | message | cause | case indices |",
        "|---|---:|---|---|---|",
    ]
    for (cls, msg), idx in sorted(
        groups.items(), key=lambda kv: (order.index(kv[0][0]), -len(kv[1]))
    ):
        shown = ", ".join(map(str, idx[:8])) + (" ..." if len(idx) > 8 else "")
        why = causes[(cls, msg)] or "not investigated"
        lines.append(f"| {cls} | {len(idx)} | {msg.replace('|', '/')} | {why} | {shown} |")
    lines += [
        "",
        "## Coverage: how many cases drew each feature",
        "",
        "| feature | cases |",
        "|---|---:|",
        *[f"| {k} | {v} |" for k, v in sorted(coverage.items())],
        "",
    ]
    (HERE / "REPORT.md").write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
