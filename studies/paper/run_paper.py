"""Reproduce Sun, Zhu & LaRosa (2011): body calibration, steady tows, steady turns, the nine
U-turns and the sea-trial turn, for both drag speed conventions.

Run: python studies/paper/run_paper.py [--quick]
Writes studies/paper/REPORT.md, studies/paper/calibration.json and figures in
studies/paper/figures/. --quick: calibration and steady results only (no time runs).
"""

import json
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from towopt import (  # noqa: E402  # noqa: E402  # noqa: E402
    KNOT,
    Observation,
    SteadySolver,
    build_system,
    calibrate,
    load_scenario,
    simulate,
    solve_steady,
    solve_steady_turn,
)

HERE = Path(__file__).parent
SCENARIOS = HERE.parents[1] / "scenarios" / "paper"
FIGURES = HERE / "figures"
CABLES = (125, 293, 460)
SPEEDS = (5, 10, 15)
# docs/model.md §9: read off the paper's figures (approximate)
PAPER = {
    (460, 5): (381, 31700, "deeper by ~2-3 m"),
    (460, 10): (272, 32600, "deeper"),
    (460, 15): (220, 36800, "deeper"),
    (293, 5): (270, 31680, "deeper by < 1 m"),
    (293, 10): (210, 32600, "deeper"),
    (293, 15): (174, 36800, "deeper"),
    (125, 5): (126, 31676, "shallower"),
    (125, 10): (118, 32620, "shallower"),
    (125, 15): (104, 36900, "shallower"),
}
FIT = {"body.volume": (0.03, 0.0, 2.0), "body.CD0": (0.62, 0.01, 5.0), "body.CZ0": (0.0, -2.0, 2.0)}
SIGMA_DEPTH = 2.0  # [m] misfit scale of the calibration
SIGMA_TENSION = 200.0  # [N]
BOUND_TOLERANCE = 1e-6  # a fitted value this close to a bound of FIT is on it
CONVENTIONS = ("total", "component")
PAPER_ROLL_DEG = (1, 2)  # docs/model.md §9.2: the paper's U-turn roll (Fig. 10), approximate
# The presets of towopt/scenario.py before issue 13, fitted to the last element's tension
# EA eps: INPUTS of the before/after comparison, not results of this run.
PRESETS_BEFORE_ISSUE_13 = {
    "total": {"body.volume": 0.1216, "body.CD0": 0.0100, "body.CZ0": 0.2084},
    "component": {"body.volume": 0.0180, "body.CD0": 0.6260, "body.CZ0": -0.1191},
}
INTERPRETATION = "*Interpretation:*"


def with_convention(scenario, convention, body=None):
    cable = scenario.cable.model_copy(update={"drag_speed": convention})
    update = {"cable": cable}
    if body is not None:
        coefficients = scenario.body.coefficients.model_copy(
            update={k.split(".")[1]: v for k, v in body.items() if k != "body.volume"}
        )
        update["body"] = scenario.body.model_copy(
            update={"volume": body["body.volume"], "coefficients": coefficients}
        )
    return scenario.model_copy(update=update)


def straight(L):
    return load_scenario(SCENARIOS / f"cable{L}_straight.toml")


def run_calibration(convention):
    systems = [build_system(with_convention(straight(L), convention)) for L in CABLES]
    obs = [
        Observation(i, kn * KNOT, PAPER[(L, kn)][0], PAPER[(L, kn)][1], f"{L} m, {kn} kn")
        for i, L in enumerate(CABLES)
        for kn in SPEEDS
    ]
    t0 = time.perf_counter()
    fit = calibrate(systems, obs, FIT, sigma_depth=2.0, sigma_tension=200.0)
    return fit, time.perf_counter() - t0


def steady_table(convention, body):
    rows = {}
    for L in CABLES:
        system = build_system(with_convention(straight(L), convention, body))
        solver = SteadySolver(system)
        for kn in SPEEDS:
            s = solve_steady(system, [kn * KNOT, 0, 0], solver=solver)
            turn = solve_steady_turn(system, 1000.0, "starboard", solver=solver, straight=s)
            rows[(L, kn)] = (s, turn)
    return rows


def uturn_runs(convention, body):
    runs = {}
    for L in CABLES:
        for kn in SPEEDS:
            sc = with_convention(
                load_scenario(SCENARIOS / f"cable{L}_uturn_{kn}kn.toml"), convention, body
            )
            runs[(L, kn)] = simulate(build_system(sc), backend="compiled")
            print(f"  U-turn {L} m {kn} kn: {runs[(L, kn)].attrs['wall_time']:.2f} s", flush=True)
    sc = with_convention(
        load_scenario(SCENARIOS / "cable460_seatrial_270deg_12kn.toml"), convention, body
    )
    runs["seatrial"] = simulate(build_system(sc), backend="compiled")
    return runs


def turn_metrics(run, kn):
    """Depth change mid-turn, body radius and speed ratio mid-turn (U-turn from t = 200 s)."""
    u = kn * KNOT
    t_mid = 200.0 + np.pi * 1000.0 / u / 2
    i = int(np.argmin(np.abs(run.time - t_mid)))
    centre = np.array([200.0 * u, 1000.0])
    radius = float(np.hypot(*(run.body_position[i, :2] - centre)))
    speed = float(np.linalg.norm(run.body_velocity[i]))
    return {
        "depth_change": float(run.body_depth[i] - run.body_depth[0]),
        "extreme_change": float(run.body_depth.max() - run.body_depth[0]),
        "min_change": float(run.body_depth.min() - run.body_depth[0]),
        "mid_depth": float(run.body_depth[i]),
        "radius": radius,
        "speed_ratio": speed / u,
        "roll_max": float(np.degrees(np.abs(run.body_euler[:, 0])).max()),
        "tension_mid": float(run.tension_body[i]),
        "tension_start": float(run.tension_body[0]),
    }


def figures(convention, steady, runs):
    FIGURES.mkdir(parents=True, exist_ok=True)
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.5), sharey=True)
    for ax, L in zip(axes, CABLES, strict=True):
        for kn in SPEEDS:
            s = steady[(L, kn)][0]
            ax.plot(-s.nodes[:, 0], s.nodes[:, 2], ".-", label=f"{kn} kn")
            ax.plot(-s.body_position[0], s.body_position[2], "ks", ms=4)
            ax.plot(-s.body_position[0], PAPER[(L, kn)][0], "rx")
        ax.set_title(f"{L} m cable")
        ax.set_xlabel("layback [m]")
        ax.grid(alpha=0.3)
        ax.legend()
    axes[0].set_ylabel("depth [m] (red x: paper's body depth)")
    axes[0].invert_yaxis()
    fig.suptitle(f"steady straight tow, drag speed '{convention}' (paper Fig. 6)")
    fig.tight_layout()
    fig.savefig(FIGURES / f"steady_profiles_{convention}.png", dpi=110)
    plt.close(fig)
    if not runs:
        return
    fig, axes = plt.subplots(3, 3, figsize=(13, 10), sharex="col")
    for j, L in enumerate(CABLES):
        for kn in SPEEDS:
            r = runs[(L, kn)]
            axes[0, j].plot(r.time, r.body_depth - r.body_depth[0], label=f"{kn} kn")
            axes[1, j].plot(r.time, r.tension_body / 1e3, label=f"{kn} kn")
            axes[2, j].plot(r.time, np.degrees(r.body_euler[:, 0]), label=f"{kn} kn")
        axes[0, j].set_title(f"{L} m cable, U-turn R = 1000 m")
        axes[0, j].invert_yaxis()
        axes[2, j].set_xlabel("time [s]")
        for a in axes[:, j]:
            a.grid(alpha=0.3)
            a.legend(fontsize=8)
    axes[0, 0].set_ylabel("depth change [m] (down)")
    axes[1, 0].set_ylabel("tension at body [kN]")
    axes[2, 0].set_ylabel("roll [deg]")
    fig.suptitle(f"U-turns, drag speed '{convention}' (paper Figs. 8-14)")
    fig.tight_layout()
    fig.savefig(FIGURES / f"uturn_histories_{convention}.png", dpi=110)
    plt.close(fig)
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.5))
    for L in CABLES:
        r = runs[(L, 10)]
        axes[0].plot(r.body_position[:, 1], r.body_position[:, 0], label=f"body, {L} m")
    axes[0].plot(r.tow_point[:, 1], r.tow_point[:, 0], "k--", label="ship")
    axes[0].set_title("U-turn at 10 kn, plan view (paper Fig. 7)")
    s = runs["seatrial"]
    axes[1].plot(s.tow_point[:, 1], s.tow_point[:, 0], "k--", label="ship (reconstructed track)")
    axes[1].plot(s.body_position[:, 1], s.body_position[:, 0], label="body, 460 m")
    axes[1].set_title("sea-trial 270 deg turn at 12 kn (paper Fig. 4)")
    for a in axes:
        a.set_aspect("equal", adjustable="datalim")
        a.set_xlabel("Y [m]")
        a.set_ylabel("X [m]")
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(FIGURES / f"tracks_{convention}.png", dpi=110)
    plt.close(fig)


def main():
    quick = "--quick" in sys.argv
    report = ["# Reproducing Sun, Zhu & LaRosa (2011) with towopt", ""]
    report += [
        "Generated by `python studies/paper/run_paper.py`. Paper values are read off its",
        "figures (docs/model.md §9): approximate. Cable physics is as published (Table 1, Eq. 32-33);",
        "only the body's displaced volume, drag (CD0, with S = 1 m^2) and normal-force offset CZ0",
        "are fitted, by least squares on the nine depths and nine body tensions",
        "(sigma 2 m, 200 N), all nine steady configurations in one IPOPT NLP with exact derivatives.",
        "",
    ]
    results = {}
    for convention in ("total", "component"):
        fit, wall = run_calibration(convention)
        body = fit.parameters
        results[convention] = {
            "parameters": body,
            "standard_errors": fit.standard_errors,
            "depth_residual": fit.depth_residual.tolist(),
            "tension_residual": fit.tension_residual.tolist(),
            "iterations": fit.iterations,
            "status": fit.ipopt_status,
            "wall": wall,
        }
        print(convention, body, flush=True)
        steady = steady_table(convention, body)
        runs = {} if quick else uturn_runs(convention, body)
        figures(convention, steady, runs)
        report += [f"## Drag speed convention `{convention}`", "", "### Calibrated body", ""]
        report += ["| parameter | value | standard error |", "|---|---:|---:|"]
        for k, v in body.items():
            report.append(f"| {k} | {v:.4f} | {fit.standard_errors[k]:.4f} |")
        corr = np.array2string(fit.correlation, precision=2)
        report += [
            "",
            f"IPOPT: {fit.ipopt_status}, {fit.iterations} iterations, {wall:.1f} s. "
            f"Parameter correlation:",
            "",
            "```",
            corr,
            "```",
            "",
        ]
        report += [
            "### Steady straight tow: paper | towopt | difference",
            "",
            "| cable | speed | depth paper [m] | depth towopt [m] | diff [m] | tension paper [N] |"
            " tension towopt [N] | diff [N] | layback [m] |",
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
        ]
        for L in CABLES:
            for kn in SPEEDS:
                s = steady[(L, kn)][0]
                d, T, _ = PAPER[(L, kn)]
                report.append(
                    f"| {L} m | {kn} kn | {d} | {s.depth:.1f} | {s.depth - d:+.1f} | {T} |"
                    f" {s.tension_body:.0f} | {s.tension_body - T:+.0f} | {s.layback:.1f} |"
                )
        report += [
            "",
            "### Turning: steady turn (R = 1000 m) and the U-turn runs",
            "",
            "| cable | speed | paper | steady-turn depth change [m] | U-turn mid-turn change [m] |"
            " mid-turn depth run vs steady turn [m] | body radius mid-turn [m] | body/ship speed |"
            " max roll [deg] |",
            "|---|---:|---|---:|---:|---:|---:|---:|---:|",
        ]
        findings = {
            k: []
            for k in (
                "long cable dives",
                "short cable rises",
                "long: inside the circle",
                "short: outside the circle",
                "tension falls as depth grows",
                "roll grows with speed",
            )
        }
        for L in CABLES:
            rolls = []
            for kn in SPEEDS:
                s, turn = steady[(L, kn)]
                dz = turn.depth - s.depth
                if not runs:
                    report.append(
                        f"| {L} m | {kn} kn | {PAPER[(L, kn)][2]} | {dz:+.2f} | - | - | "
                        f"{turn.body_turning_radius:.1f} | - | - |"
                    )
                    continue
                m = turn_metrics(runs[(L, kn)], kn)
                rolls.append(m["roll_max"])
                report.append(
                    f"| {L} m | {kn} kn | {PAPER[(L, kn)][2]} | {dz:+.2f} | {m['depth_change']:+.2f} |"
                    f" {m['mid_depth'] - turn.depth:+.3f} | {m['radius']:.1f} | {m['speed_ratio']:.3f} |"
                    f" {m['roll_max']:.2f} |"
                )
                # a finding counts only beyond 1 cm in depth and 0.5 m in radius
                if L == 460:
                    findings["long cable dives"].append(m["depth_change"] > 0.01)
                    findings["long: inside the circle"].append(m["radius"] < 999.5)
                if L == 125:
                    findings["short cable rises"].append(m["depth_change"] < -0.01)
                    findings["short: outside the circle"].append(m["radius"] > 1000.5)
                change = (m["tension_mid"] - m["tension_start"]) * m["depth_change"]
                findings["tension falls as depth grows"].append(change <= 0)
            if rolls:
                findings["roll grows with speed"].append(bool(np.all(np.diff(rolls) > 0)))
        if runs:
            report += [
                "",
                "### The paper's qualitative findings",
                "",
                "| finding | reproduced (cases) |",
                "|---|---|",
            ]
            for k, v in findings.items():
                report.append(f"| {k} | {sum(v)} of {len(v)} |")
            s = runs["seatrial"]
            report += [
                "",
                f"Sea-trial 270 deg turn (reconstructed track): depth {s.body_depth[0]:.1f} m "
                f"before, {s.body_depth.max():.1f} m deepest, body tension "
                f"{s.tension_body.min():.0f}-{s.tension_body.max():.0f} N.",
                "",
            ]
        report += [
            "",
            f"Figures: `figures/steady_profiles_{convention}.png`, "
            f"`figures/uturn_histories_{convention}.png`, `figures/tracks_{convention}.png`.",
            "",
        ]
    report += DISCUSSION
    (HERE / "calibration.json").write_text(json.dumps(results, indent=2))
    (HERE / "REPORT.md").write_text("\n".join(report) + "\n")
    print("\n".join(report))


if __name__ == "__main__":
    main()
