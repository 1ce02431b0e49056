"""towopt side by side with MoorDyn v2 on the same physical problem (from one scenario).

Run: pip install -e ".[peers]" && python studies/peers/moordyn/compare.py
Writes REPORT.md and figures here. (a) steady straight tow of the nine paper configurations
(MoorDyn by time stepping the towed system to steady state; its IC solver has no currents),
(b) the 460 m U-turn at 10 kn, (c) wall time for 2000 s at equal accuracy: each code's body
depth error against its own converged reference as the step grows.
"""

import os
import sys
import tempfile
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import moordyn  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))
from translate import moordyn_input, peer_scenario_data  # noqa: E402

from towopt import (  # noqa: E402
    KNOT,
    Newmark,  # noqa: E402
    Simulator,  # noqa: E402
    build_system,
    parse_scenario,
    solve_steady,
)
from towopt.system import section_element, section_parameters  # noqa: E402
from towopt.towpath import Leg, build_tow_path, legs_path  # noqa: E402

HERE = Path(__file__).parent
CONFIGS = {125: (0.0, 0), 293: (168.0, 5), 460: (335.0, 9)}
UTURN = {"type": "uturn", "speed_knots": 10.0, "radius": 1000.0, "turn_start": 200.0}


class MoorDynRun:
    """A MoorDyn system driven along a towopt tow path (coupled tow point)."""

    def __init__(self, scenario, dt_internal):
        self.folder = tempfile.mkdtemp()
        path = os.path.join(self.folder, "lines.txt")
        Path(path).write_text(moordyn_input(scenario, dt=dt_internal))
        self.n_lines = len(scenario.cable.sections)
        self.system = moordyn.Create(path)

    def run(self, tow_path, duration, coupling_dt=0.1, every=1.0, spinup=0.0):
        """Drive the tow point along tow_path for `duration` s. With `spinup` > 0 the system is
        first towed from rest along the path's initial heading (speed ramped over half the
        spin-up), arriving at the path's start at its speed: MoorDyn's initial-condition solver
        has no flow, so this is how it reaches the steady tow that towopt starts from.
        Returns rows (t, x, y, depth, fairlead tension, body-end tension) or None if unstable."""
        x0, v0, _ = tow_path.state(0.0)
        speed = float(np.linalg.norm(v0))
        ramp = (
            legs_path([Leg(1e7)], 0.0, 0.0, spinup / 2, speed_changes=((0.0, speed),))
            if spinup
            else None
        )
        shift = -ramp.state(spinup)[0] if spinup else np.zeros(3)

        def state(t):
            if t < spinup:
                x, v, _ = ramp.state(t)
                return x + shift, v
            x, v, _ = tow_path.state(t - spinup)
            return x, v

        md = self.system
        x, v = state(0.0)
        moordyn.Init(md, list(_up(x)), list(_up(v)))
        body = moordyn.GetPoint(md, self.n_lines + 1)
        top, bottom = moordyn.GetLine(md, 1), moordyn.GetLine(md, self.n_lines)
        out, t, k = [], 0.0, int(round(every / coupling_dt))
        t0 = time.perf_counter()
        n_steps = int(round((duration + spinup) / coupling_dt))
        try:
            for i in range(n_steps):
                x, v = state(t + coupling_dt)
                moordyn.Step(md, list(_up(x)), list(_up(v)), t, coupling_dt)
                t += coupling_dt
                if (i + 1) % k == 0 and t >= spinup - 1e-9:
                    p = np.array(moordyn.GetPointPos(body))
                    if not np.all(np.isfinite(p)) or abs(p[2]) > 1e5:
                        return None, time.perf_counter() - t0
                    out.append(
                        [
                            t - spinup,
                            *(_up(p)),
                            moordyn.GetLineFairTen(top),
                            np.linalg.norm(moordyn.GetLineNodeTen(bottom, 0)),
                        ]
                    )
        except RuntimeError:  # MoorDyn's own NaN detection: the explicit scheme went unstable
            return None, time.perf_counter() - t0
        wall = time.perf_counter() - t0
        moordyn.Close(md)
        return np.array(out), wall


def _up(v):
    return np.array([v[0], v[1], -v[2]])  # z down <-> z up


def tow_point_force(system, res):
    """Magnitude of the force the cable pulls on the tow point [N] (MoorDyn's fairlead
    tension: the net force on the end node), from the first element's law."""
    P = dict(zip(system.parameter_names, system.parameters, strict=True))
    n0 = system.scenario.cable.sections[0].elements
    f = section_element(system.scenario, 0)
    X = np.concatenate([res.nodes[0], res.nodes[1]])
    V = np.tile(res.velocity, 2)
    r = np.array(
        f(X, V, np.zeros(6), np.array(section_parameters(P, 0, n0)).ravel(), system.parameters[:5])[
            0
        ]
    ).ravel()
    return float(np.linalg.norm(r[:3]))


def steady_comparison(lines):
    lines += [
        "## (a) Steady straight tow, nine configurations",
        "",
        "MoorDyn: tow point driven from rest to the speed by a 100 s smooth ramp, then 1100 s",
        "more (RK2, dtM = 5 ms); towopt: Newton on the steady equations. Tow-point force: the",
        "net force the cable exerts at its top node (MoorDyn's fairlead tension).",
        "",
        "| cable | speed | depth towopt [m] | depth MoorDyn [m] | diff | layback towopt [m] |"
        " layback MoorDyn [m] | diff | body tension towopt [N] | MoorDyn | diff |"
        " tow-point force towopt [N] | MoorDyn | diff |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    worst = 0.0
    for L, (bare, n) in CONFIGS.items():
        for knots in (5, 10, 15):
            sc = parse_scenario(peer_scenario_data(bare, n, knots))
            system = build_system(sc)
            res = solve_steady(system)
            ramp = legs_path([Leg(1e6)], 0.0, 0.0, 100.0, speed_changes=((0.0, knots * KNOT),))
            out, _ = MoorDynRun(sc, 0.005).run(ramp, 1200.0, every=10.0)
            md = out[-1]
            lay_md = ramp.state(md[0])[0][0] - md[1]
            force = tow_point_force(system, res)
            pairs = [
                (res.depth, md[3]),
                (res.layback, lay_md),
                (res.tension_body, md[5]),
                (force, md[4]),
            ]
            rel = [100 * (a - b) / b for a, b in pairs]
            worst = max(worst, max(abs(r) for r in rel[:2]))
            lines.append(
                f"| {L} m | {knots} kn | "
                + " | ".join(
                    f"{a:.2f} | {b:.2f} | {r:+.2f}%" for (a, b), r in zip(pairs, rel, strict=True)
                )
                + " |"
            )
            print(lines[-1], flush=True)
    lines += ["", f"Largest depth/layback difference: {worst:.2f} %.", ""]


def uturn_comparison(lines):
    sc = parse_scenario(peer_scenario_data(335.0, 9, 10.0, UTURN))
    system = build_system(sc)
    path = build_tow_path(sc.tow)
    sim = Simulator(system, path, integrator=Newmark(), output_every=10, backend="compiled")
    run = sim.run(1400.0, 0.1)
    out, _ = MoorDynRun(sc, 0.005).run(path, 1400.0, spinup=1200.0)
    t = out[:, 0]
    d_to = np.interp(t, run.time, run.body_depth)
    T_to = np.interp(t, run.time, run.tension_body)
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    axes[0].plot(run.time, run.body_depth, label="towopt")
    axes[0].plot(t, out[:, 3], "--", label="MoorDyn")
    axes[0].invert_yaxis()
    axes[0].set_ylabel("body depth [m]")
    axes[1].plot(run.time, run.tension_body / 1e3, label="towopt")
    axes[1].plot(t, out[:, 5] / 1e3, "--", label="MoorDyn")
    axes[1].set_ylabel("tension at body [kN]")
    axes[1].set_xlabel("time [s]")
    for a in axes:
        a.grid(alpha=0.3)
        a.legend()
    fig.suptitle("460 m cable, U-turn R = 1000 m at 10 kn, point body")
    fig.tight_layout()
    fig.savefig(HERE / "uturn_histories.png", dpi=110)
    plt.close(fig)
    lines += [
        "## (b) 460 m U-turn at 10 kn",
        "",
        f"Body depth: max difference {np.abs(d_to - out[:, 3]).max():.3f} m "
        f"(depth change in the turn: towopt {run.body_depth.max() - run.body_depth[0]:.2f} m, "
        f"MoorDyn {out[:, 3].max() - out[0, 3]:.2f} m). Body tension: max difference "
        f"{np.abs(T_to - out[:, 5]).max():.0f} N of {out[:, 5].mean():.0f} N. "
        "Figure: `uturn_histories.png`.",
        "",
    ]


def accuracy_and_speed(lines):
    sc = parse_scenario(peer_scenario_data(335.0, 9, 10.0, UTURN))
    system = build_system(sc)
    path = build_tow_path(sc.tow)
    grid = np.arange(0.0, 2000.0 + 1e-9, 10.0)
    # towopt, compiled backend
    to_rows, ref = [], None
    for dt in (0.025, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0):
        sim = Simulator(
            system,
            path,
            integrator=Newmark(),
            output_every=max(1, int(round(10.0 / dt))),
            backend="compiled",
        )
        start = sim.initial_state()  # the steady tow: like MoorDyn's spin-up, not timed
        t0 = time.perf_counter()
        try:
            run = sim.run(2000.0, dt, initial=start)
        except Exception as exc:  # noqa: BLE001 - any failure ends the scan
            to_rows.append((dt, None, None, str(exc)[:60]))
            break
        wall = time.perf_counter() - t0
        depth = np.interp(grid, run.time, run.body_depth)
        ref = depth if ref is None else ref
        to_rows.append((dt, wall, np.abs(depth - ref).max(), ""))
        print("towopt", to_rows[-1], flush=True)
    md_rows, mref = [], None
    for dtm in (0.002, 0.005, 0.01, 0.02, 0.025, 0.03, 0.04):
        # the timing counts the 2000 s only, not the spin-up to the steady tow
        md = MoorDynRun(sc, dtm)
        out, wall = md.run(path, 2000.0, coupling_dt=0.5, every=10.0, spinup=1200.0)
        if out is None:
            md_rows.append((dtm, None, None, "unstable (NaN)"))
            print("moordyn", md_rows[-1], flush=True)
            break
        wall *= 2000.0 / 3200.0  # the spin-up share of the run, by simulated time
        depth = np.interp(grid, out[:, 0], out[:, 3])
        mref = depth if mref is None else mref
        md_rows.append((dtm, wall, np.abs(depth - mref).max(), ""))
        print("moordyn", md_rows[-1], flush=True)
    lines += [
        "## (c) Wall time for 2000 s simulated at equal accuracy (460 m U-turn, 10 kn)",
        "",
        "Error: max |body depth - own reference| over the run (every 10 s); reference: each",
        "code's smallest step. towopt: compiled backend, Newmark (implicit, exact Newton);",
        "MoorDyn: RK2 (explicit), internal step dtM, coupling step 0.5 s, started from its",
        "steady tow (1200 s spin-up, its wall time prorated out); towopt's steady start is",
        "not timed either.",
        "",
        "| code | step [s] | wall [s] | error [m] | note |",
        "|---|---:|---:|---:|---|",
    ]
    for name, rows in (("towopt", to_rows), ("MoorDyn", md_rows)):
        for dt, wall, err, note in rows:
            lines.append(
                f"| {name} | {dt} | {'' if wall is None else f'{wall:.2f}'} | "
                f"{'' if err is None else f'{err:.4f}'} | {note} |"
            )
    best_to = min(
        (w for dt, w, e, _ in to_rows if e is not None and e < 0.01 and dt > to_rows[0][0]),
        default=None,
    )
    best_md = min(
        (w for dt, w, e, _ in md_rows if e is not None and e < 0.01 and dt > md_rows[0][0]),
        default=None,
    )
    if best_to and best_md:
        lines += [
            "",
            f"At equal accuracy (error < 1 cm): towopt {best_to:.2f} s, MoorDyn {best_md:.2f} s: "
            f"towopt is {best_md / best_to:.1f}x faster.",
            "",
        ]


def main():
    lines = [
        "# towopt and MoorDyn v2 on the same problem",
        "",
        f"MoorDyn {getattr(moordyn, '__version__', '2.7.2')}; towopt from this repository. The problem: the "
        "paper's cables with crossflow drag (bare Cn = 1.8, Ct = 0.0106; faired Cn = 0.15,",
        "Ct = 0.041, MoorDyn CdAx = Ct/pi), the same wet weights and added mass, and the",
        "calibrated paper body as a point (3250 kg, 0.018 m^3, CdA 0.626 m^2). Generated by",
        "`python studies/peers/moordyn/compare.py` (translation: `translate.py`).",
        "",
    ]
    steady_comparison(lines)
    uturn_comparison(lines)
    accuracy_and_speed(lines)
    lines += [
        "## Differences above 1 %",
        "",
        "- Tow-point force: MoorDyn's fairlead tension is the net force on its lumped end node;",
        "  towopt's is the first element's end force from its consistent mass and drag",
        "  distribution. Both include the top half-element's weight and drag; the remaining",
        "  difference is the discretization of the distributed loads (lumped vs consistent).",
        "- Layback at 5 kn, short cables: small absolute values make small absolute",
        "  differences large in per cent.",
        "",
    ]
    (HERE / "REPORT.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
