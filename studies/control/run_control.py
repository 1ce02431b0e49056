"""Closed-loop control on the full cable model (docs/model.md §10.7): the simulator as the
plant, with a current the controllers do not know; open loop, the LQR depth keeper and the
receding-horizon controller (MPC) compared on depth keeping by speed, and the MPC against
the optimal open-loop plan on terrain following by winch (scenarios/optimization/
terrain_following.toml).

Run: python studies/control/run_control.py
Writes studies/control/REPORT.md and figures/.
"""

import dataclasses
import os
import sys
import time
from pathlib import Path

# one BLAS thread for MUMPS: on this 2-core machine a second only spun (system time), the
# solves' wall time the same (3.4 s against 3.6 s on a 24-interval problem)
os.environ.setdefault("OMP_NUM_THREADS", "1")

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from reporting import figure_line, save, towopt_source  # noqa: E402

from towopt import KNOT, build_system, linearize, load_problem, load_scenario  # noqa: E402
from towopt.control import (  # noqa: E402
    Command,
    DepthKeeper,
    ModelPredictiveController,
    Plant,
    closed_loop,
    current_change,
)
from towopt.ocp import Winch, optimize  # noqa: E402

HERE = Path(__file__).parent
ROOT = HERE.parents[1]
SCENARIO = ROOT / "scenarios" / "paper" / "cable460_straight.toml"
TERRAIN = ROOT / "scenarios" / "optimization" / "terrain_following.toml"
CURRENT = np.array([-0.3, 0.0, 0.0])  # [m/s] the head current the controllers do not know
ONSET, RAMP = 100.0, 30.0  # [s] it sets in over RAMP from ONSET
DT = 0.5  # [s] the plant's step
HORIZON, H, UPDATE = 120.0, 5.0, 5.0  # [s] the MPC's horizon, interval and update
TERRAIN_HORIZON = 200.0  # [s] ahead over the hill: the winch hauls ~150 m at 1 m/s
INTEGRAL = 100.0  # [s] the MPC's and the LQR's integral time
DEPTH_RUN = 900.0  # [s]


def hold(plant: Plant) -> Command:
    """Open loop: the start speed held, no turn, no payout."""
    return Command(np.array([0.0]), plant.controls[:1], np.zeros(1), np.zeros(1))


def metrics(run, target, after: float) -> dict:
    """Depth errors [m] of a run against target(x) [m] from time `after` [s] on."""
    error = run.body_depth - target(run.body_position[:, 0])
    late = run.time >= run.time[-1] - 100.0
    on = run.time >= after
    return {
        "max": float(np.abs(error[on]).max()),
        "rms": float(np.sqrt(np.mean(error[on] ** 2))),
        "final": float(np.mean(error[late])),
        "error": error,
    }


def solve_line(log, update) -> str:
    st, it = np.array(log["solve_time"]), np.array(log["iterations"])
    fails = int(np.sum(~np.array(log["success"], bool)))
    return (
        f"{len(st)} updates; solve time median {np.median(st):.3f} s, max {st.max():.3f} s"
        f" (update every {update:g} s: max/update = {st.max() / update:.2f}); IPOPT"
        f" iterations median {np.median(it):.0f}, max {it.max()}; {fails} fell back on the"
        " previous plan"
    )


def depth_keeping(system, lines, figures):
    disturbance = current_change(system, CURRENT, ONSET, RAMP)
    steady = Plant(system, dt=DT)
    z0, U0 = float(steady.body_position[2]), float(steady.controls[0])
    runs, logs, builds = {}, {}, {}

    def target(x):
        return np.full_like(x, z0)

    plant = Plant(system, dt=DT, disturbance=disturbance)
    start = time.perf_counter()
    plant.advance(hold(plant), DEPTH_RUN)
    runs["open loop (10 kn held)"] = plant.result()
    builds["open loop (10 kn held)"] = (0.0, time.perf_counter() - start)

    start = time.perf_counter()
    keeper = DepthKeeper(system, linearize(system), update=1.0, integral_time=INTEGRAL)
    build = time.perf_counter() - start
    start = time.perf_counter()
    runs["LQR, update 1 s"] = closed_loop(
        Plant(system, dt=DT, disturbance=disturbance), keeper, DEPTH_RUN
    )
    builds["LQR, update 1 s"] = (build, time.perf_counter() - start)
    slowest = -np.max(keeper.closed_loop_eigenvalues.real)

    problem = Winch(
        duration=HORIZON,
        intervals=round(HORIZON / H),
        optimize_speed=True,
        payout_max=0.0,
        hills=(),
        seabed_depth=z0 + 30.0,
        altitude=30.0,
        clearance=5.0,
    )
    for name, integral in (("MPC, no integral action", None), ("MPC, integral action", INTEGRAL)):
        start = time.perf_counter()
        mpc = ModelPredictiveController(system, problem, update=UPDATE, integral_time=integral)
        build = time.perf_counter() - start
        start = time.perf_counter()
        runs[name] = closed_loop(Plant(system, dt=DT, disturbance=disturbance), mpc, DEPTH_RUN)
        builds[name], logs[name] = (build, time.perf_counter() - start), mpc.log
        print(name, solve_line(mpc.log, UPDATE), flush=True)

    expected = U0 + CURRENT[0]  # the same speed through the water as before the current
    lines += [
        "## Depth keeping by speed through an unknown current",
        "",
        f"The 460 m paper cable (`{SCENARIO.relative_to(ROOT)}`, {system.layout.n_elements}"
        f" elements) towed straight at {U0 / KNOT:.1f} kn; the body's steady depth"
        f" {z0:.2f} m is the target. From t = {ONSET:.0f} s a head current of"
        f" {-CURRENT[0]:.1f} m/s sets in over {RAMP:.0f} s; no controller knows it (their"
        " models have none). The plant steps at"
        f" {DT:g} s. The LQR (Bryson weights: 1 m of depth, {INTEGRAL:.0f} m s of integrated"
        f" depth, 0.5 m/s of speed) commands the speed every 1 s; its slowest closed-loop"
        f" eigenvalue is -{slowest:.4f} 1/s. The MPC solves a {HORIZON:.0f} s horizon of"
        f" {round(HORIZON / H)} intervals every {UPDATE:g} s (speed free within the ship's"
        " limits, winch held), tracking the target depth.",
        "",
        "| controller | max depth error after the onset [m] | RMS [m] | mean error, last 100 s"
        " [m] | final ground speed [m/s] | build [s] | run [s] |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for name, run in runs.items():
        m = metrics(run, target, ONSET)
        speed = float(np.linalg.norm(run.tow_point_velocity[-1]))
        b, w = builds[name]
        lines.append(
            f"| {name} | {m['max']:.3f} | {m['rms']:.3f} | {m['final']:+.4f} | {speed:.4f} |"
            f" {b:.1f} | {w:.1f} |"
        )
    lines += [
        "",
        "Depth: the body's CG, + down, from the same plant in every row; the ground speed is"
        " the tow point's.",
        "",
        f"A uniform current changes only the speed through the water, so a controller that"
        f" removes the offset must end at the ground speed that restores it: {U0:.4f}"
        f" {CURRENT[0]:+.1f} = {expected:.4f} m/s.",
        "",
        *[f"- {name}: {solve_line(log, UPDATE)}." for name, log in logs.items()],
        "",
    ]
    fig, axes = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    for name, run in runs.items():
        axes[0].plot(run.time, run.body_depth - z0, label=name)
        axes[1].plot(run.time, np.linalg.norm(run.tow_point_velocity, axis=1) / KNOT, label=name)
    axes[0].set(ylabel="body depth - target [m] (+ deeper)")
    axes[0].set_title(
        f"Depth keeping by speed, head current {-CURRENT[0]:.1f} m/s from {ONSET:.0f} s (460 m cable)"
    )
    axes[1].set(xlabel="time [s]", ylabel="ship speed over ground [kn]")
    for a in axes:
        a.axvspan(ONSET, ONSET + RAMP, color="0.9")
        a.grid(alpha=0.3)
        a.legend()
    figures.append(figure_line(save(fig, HERE / "figures", "depth_keeping.png"), "depth keeping"))


def terrain(lines, figures):
    spec, problem = load_problem(TERRAIN)
    system = build_system(load_scenario((TERRAIN.parent / spec.scenario).resolve()))
    disturbance = current_change(system, CURRENT, ONSET, RAMP)
    plan = optimize(system, problem)
    runs, logs = {}, {}
    for label, dist in (("calm", None), ("current", disturbance)):
        plant = Plant(system, dt=DT, disturbance=dist)
        plant.advance(Command.from_plan(plan), problem.duration)
        runs[f"optimal plan, open loop ({label})"] = plant.result()
    horizon = dataclasses.replace(
        problem, duration=TERRAIN_HORIZON, intervals=round(TERRAIN_HORIZON / H)
    )
    for label, dist in (("calm", None), ("current", disturbance)):
        mpc = ModelPredictiveController(system, horizon, update=UPDATE, integral_time=INTEGRAL)
        runs[f"MPC ({label})"] = closed_loop(
            Plant(system, dt=DT, disturbance=dist), mpc, problem.duration
        )
        logs[f"MPC ({label})"] = mpc.log
        print(label, solve_line(mpc.log, UPDATE), flush=True)

    def target(x):
        return problem.seabed(np.asarray(x, float)) - problem.altitude

    centre, _, width = problem.hills[0]
    flat = centre - 2 * width  # before the hill, where the target is within reach
    lines += [
        "## Terrain following by winch through an unknown current",
        "",
        f"`{TERRAIN.relative_to(ROOT)}`: the body {problem.altitude:.0f} m above the seabed"
        f" (never closer than {problem.clearance:.0f} m) over an {problem.hills[0][1]:.0f} m"
        f" hill, by the winch alone at {np.linalg.norm(plan.speed[0]) / KNOT:.0f} kn, for"
        f" {problem.duration:.0f} s. The open loop is the problem's optimal plan ({plan.iterations}"
        f" IPOPT iterations, {plan.wall_time:.1f} s, planned without a current) flown by the"
        f" same plant. The MPC solves the same problem over a {TERRAIN_HORIZON:.0f} s horizon"
        f" ({round(TERRAIN_HORIZON / H)} intervals) every {UPDATE:g} s, with integral action"
        f" ({INTEGRAL:.0f} s) and the clearance soft. The current is the one above. The"
        " target is out of reach over the hill's crest at the winch's 1 m/s: the plan"
        " itself misses it there.",
        "",
        f"| run | max altitude error [m] | RMS [m] | RMS on the flat, body X < {flat:.0f} m"
        " [m] | least altitude [m] | greatest tow-point tension [kN] |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for name, run in runs.items():
        m = metrics(run, target, 0.0)
        altitude = problem.seabed(run.body_position[:, 0]) - run.body_depth
        on_flat = run.body_position[:, 0] < flat
        rms_flat = np.sqrt(np.mean(m["error"][on_flat] ** 2))
        lines.append(
            f"| {name} | {m['max']:.3f} | {m['rms']:.3f} | {rms_flat:.3f} | {altitude.min():.2f} |"
            f" {run.tension_tow_point.max() / 1e3:.1f} |"
        )
    lines += [
        "",
        "Altitude: the seabed's depth under the body's CG less the CG's depth. Tension: the"
        " magnitude of the cable's end force on the tow point (docs/model.md §8.3), not the"
        " top element's tension. Every run is the same plant, so the rows compare like with"
        " like.",
        "",
        *[f"- {name}: {solve_line(log, UPDATE)}." for name, log in logs.items()],
        "",
    ]
    fig, axes = plt.subplots(2, 1, figsize=(9, 7))
    x = np.linspace(
        min(r.body_position[0, 0] for r in runs.values()),
        max(r.body_position[-1, 0] for r in runs.values()),
        400,
    )
    axes[0].plot(x, problem.seabed(x), "k", label="seabed")
    axes[0].plot(x, target(x), "k:", label=f"target ({problem.altitude:.0f} m above)")
    for name, run in runs.items():
        axes[0].plot(run.body_position[:, 0], run.body_depth, label=name)
        axes[1].plot(run.time, run.cable_length, label=name)
    axes[0].invert_yaxis()
    axes[0].set(
        xlabel="body X [m]",
        ylabel="depth [m]",
        title="Terrain following by winch (460 m cable, 10 kn)",
    )
    axes[1].set(xlabel="time [s]", ylabel="cable length, unstretched [m]")
    for a in axes:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    figures.append(
        figure_line(save(fig, HERE / "figures", "terrain_following.png"), "terrain following")
    )
    fig, ax = plt.subplots(figsize=(8, 4))
    for name, log in logs.items():
        ax.plot(log["time"], log["solve_time"], ".", label=name)
    ax.axhline(UPDATE, color="r", label="update interval (real time)")
    ax.set(
        xlabel="time [s]",
        ylabel="IPOPT solve time [s]",
        title="MPC solve time per update against real time",
    )
    ax.set_ylim(0, UPDATE * 1.2)
    ax.grid(alpha=0.3)
    ax.legend()
    figures.append(figure_line(save(fig, HERE / "figures", "solve_time.png"), "solve time"))


def main():
    start = time.perf_counter()
    system = build_system(load_scenario(SCENARIO))
    lines = [
        "# Closed-loop control on the full cable model",
        "",
        f"Every number below was measured by `run_control.py` in one run, {towopt_source()}.",
        "The plant is towopt's simulator (`towopt.control.Plant`): Newmark steps under the",
        "commanded ship speed, turn rate and winch rate, with parameters the controllers do",
        "not see. Times are wall-clock on this machine, one controller at a time, with one",
        "BLAS thread (`OMP_NUM_THREADS=1`, set by the script).",
        "",
    ]
    figures: list[str] = []
    depth_keeping(system, lines, figures)
    terrain(lines, figures)
    lines += [
        "## Figures",
        "",
        *figures,
        "",
        f"Whole study: {time.perf_counter() - start:.0f} s.",
        "",
    ]
    (HERE / "REPORT.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
