"""Optimal control studies (docs/model.md §10.3-10.6): (a) the fastest U-turn keeping the body
depth within +-dz, (b) the same inside a corridor, (c) the fastest depth change by speed alone,
and the winch following the seabed, on the 460 m paper cable (12 elements + body), each
re-simulated with the time integrator. Also the linearized modes.

Run: python studies/optimization/run_ocp.py [--intervals N]
Writes studies/optimization/REPORT.md and figures/.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from towopt import (  # noqa: E402
    KNOT,
    build_system,
    linearize,  # noqa: E402
    load_scenario,
)
from towopt.ocp import (  # noqa: E402
    Corridor,
    DepthChange,
    UTurn,
    Winch,
    optimize,
    resimulate,
    tow_states,
)
from towopt.results import observe_samples  # noqa: E402
from towopt.towpath import sampled_path  # noqa: E402

HERE = Path(__file__).parent
SCENARIO = HERE.parents[1] / "scenarios/paper/cable460_straight.toml"


def main():
    n = int(sys.argv[sys.argv.index("--intervals") + 1]) if "--intervals" in sys.argv else 100
    system = build_system(load_scenario(SCENARIO))
    (HERE / "figures").mkdir(exist_ok=True)
    lines = [
        "# Optimization studies (460 m paper cable at 10 kn, 12 elements + rigid body)",
        "",
        "Newmark-consistent transcription (average acceleration, as the simulator), IPOPT with",
        "exact Hessian (MUMPS scaling off). Every solution is re-simulated with the time",
        "integrator driven by the optimized tow point states, on the optimizer's grid.",
        "",
        "| problem | intervals | variables | constraints | IPOPT iterations | wall [s] | status |"
        " optimum | objective | re-simulation: max depth diff [m] | max body tension diff [N] |",
        "|---|---:|---:|---:|---:|---:|---|---|---:|---:|---:|",
    ]
    problems = {
        "(a) fastest U-turn, depth within +-2 m": UTurn(depth_band=2.0, intervals=n),
        "(b) fastest U-turn with the body inside X <= 300 m, depth within +-40 m": Corridor(
            depth_band=40.0, corridor_x=300.0, intervals=n
        ),
        "(c) fastest 20 m depth increase by speed alone": DepthChange(
            depth_change=20.0, intervals=n
        ),
        "winch: follow the seabed at 40 m altitude (clearance 20 m), 10 kn": Winch(
            intervals=120,
            duration=600.0,
            seabed_depth=330.0,
            hills=((1800.0, 80.0, 400.0),),
            altitude=40.0,
            clearance=20.0,
            payout_max=1.0,
        ),
    }
    for label, problem in problems.items():
        res = optimize(system, problem)
        if isinstance(problem, Winch):  # the momentum flux the winch model leaves out
            mu = system.view()["cable.sections.0.mass_per_length"]
            flux = mu * np.abs(res.payout_rate).max() * res.speed.max()
            pull = res.tension_tow_point.min()
        sim = resimulate(system, res)
        dz = np.abs(sim.body_depth - res.body_depth).max()
        # body tension along the optimizer's trajectory, from the same observation function
        path = sampled_path(res.time, tow_states(res))
        obs = observe_samples(
            system, res.time, res.q, res.v, res.a, path.function, system.parameters
        )
        dT = np.abs(sim.tension_body - np.linalg.norm(obs["body_force"], axis=-1)).max()
        lines.append(
            f"| {label} | {problem.intervals} | {res.n_variables} | {res.n_constraints} |"
            f" {res.iterations} | {res.wall_time:.1f} | {res.ipopt_status} |"
            f" T = {res.final_time:.1f} s | {res.objective:.6g} | {dz:.2e} | {dT:.1f} |"
        )
        print(lines[-1], flush=True)
        fig, axes = plt.subplots(2, 2, figsize=(11, 7))
        axes[0, 0].plot(res.time, res.speed / KNOT)
        axes[0, 0].set_ylabel("ship speed [kn]")
        axes[0, 1].plot(res.time, np.degrees(res.turn_rate))
        axes[0, 1].set_ylabel("heading rate [deg/s]")
        axes[1, 0].plot(res.time, res.body_depth, label="optimizer")
        axes[1, 0].plot(sim.time, sim.body_depth, "--", label="re-simulation")
        if isinstance(problem, UTurn):  # and Corridor
            for s in (-1, 1):
                axes[1, 0].axhline(res.body_depth[0] + s * problem.depth_band, color="r", lw=0.8)
        axes[1, 0].set_ylabel("body depth [m]")
        axes[1, 0].invert_yaxis()
        axes[1, 0].legend()
        axes[1, 1].plot(res.ship[:, 1], res.ship[:, 0], label="ship")
        axes[1, 1].plot(
            sim.body_position[:, 1], sim.body_position[:, 0], label="body (re-simulated)"
        )
        axes[1, 1].set_aspect("equal", adjustable="datalim")
        axes[1, 1].legend()
        for a in axes.ravel():
            a.grid(alpha=0.3)
        for a in axes[1, :1]:
            a.set_xlabel("time [s]")
        fig.suptitle(label)
        fig.tight_layout()
        fig.savefig(HERE / "figures" / f"ocp_{problem.kind}.png", dpi=110)
        plt.close(fig)
    lm = linearize(system)
    modes = lm.modes()
    ev = lm.eigenvalues
    zero = np.abs(ev) < 1e-9 * np.abs(ev).max()  # zero to round-off of the largest
    growing = int(np.sum(ev.real[~zero] > 0))
    lines += [
        "",
        "## Linearized modes about the steady tow (inputs: ship speed, heading rate)",
        "",
        f"{lm.A.shape[0]} states; {int(zero.sum())} zero eigenvalue(s) (|lambda| < 1e-9 of "
        f"the largest; interpretation: the ship heading, which no force restores); of the "
        f"others, {growing} with a positive real part, the largest real part "
        f"{ev.real[~zero].max():.2e} 1/s. Slowest modes:",
        "",
        "| natural frequency [rad/s] | damping ratio | real part [1/s] |",
        "|---:|---:|---:|",
    ]
    lines += [f"| {w:.4f} | {z:.3f} | {r:.4f} |" for w, z, r in modes[:10]]
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.plot(ev.real, ev.imag, "x")
    ax.set_xscale("symlog", linthresh=1e-2)
    ax.set_xlabel("real part [1/s]")
    ax.set_ylabel("imaginary part [rad/s]")
    ax.grid(alpha=0.3)
    ax.set_title("eigenvalues of the linearized tow (460 m, 10 kn)")
    fig.tight_layout()
    fig.savefig(HERE / "figures" / "eigenvalues.png", dpi=110)
    plt.close(fig)
    lines += [
        "",
        "The winch problem keeps the NPFEM element equations with the top section's unstretched",
        "length as a state: cable paid out at the tow point enters with the tow point's motion,",
        "the mass of the section changes with its length, and the momentum flux of the entering",
        "mass (d(mu l)/dt times the relative velocity) is not modelled. Its size in the winch",
        f"solution above: mu max|payout rate| U = {flux:.0f} N, against a tow-point pull of",
        f"at least {pull:.0f} N ({100 * flux / pull:.2f} %).",
        "",
        "Figures: `figures/ocp_uturn.png`, `figures/ocp_depth.png`, `figures/ocp_winch.png`, `figures/eigenvalues.png`.",
        "Design charts (depth and tension vs speed for several cable lengths):",
        "`towopt sweep scenarios/sweeps/paper460_envelope.toml -o envelope.nc && towopt plot envelope.nc`.",
        "",
    ]
    (HERE / "REPORT.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
