"""The paper's 460 m system at sea: a sheared cross-current (steady), head seas through a
survey ship's (illustrative) RAOs, and a ship stop over a 400 m seabed.

Run: python studies/sea/run_sea.py
Writes studies/sea/REPORT.md and figures in studies/sea/figures/. Every number in the report
is measured in that run; the scenarios are built in code from scenarios/examples/ and
scenarios/paper/ (nothing is read from earlier runs).
"""

import math
import shutil
import sys
import tempfile
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import casadi as ca  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy.signal import coherence, csd, welch  # noqa: E402

from towopt import (  # noqa: E402
    KNOT,
    GeneralizedAlpha,
    Newmark,
    build_system,
    build_tow_path,
    frequency_response,
    scenario_tow_path,
    sea_state_response,
    simulate,
    solve_steady,
)
from towopt.frames import global_to_body  # noqa: E402
from towopt.loads import SLACK_FRACTION  # noqa: E402
from towopt.plotting import plot_run  # noqa: E402
from towopt.waves import (  # noqa: E402
    DOFS,
    RaoTable,
    frequency_band,
    sampling_error,
    spectrum_function,
)

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # studies/: the shared helpers
from reporting import (  # noqa: E402
    figure_line,
    read_scenario,
    save,
    scenario,
    towopt_source,
    warning_text,
)

HERE = Path(__file__).parent
ROOT = HERE.parents[1]
EXAMPLES = ROOT / "scenarios" / "examples"
PAPER = ROOT / "scenarios" / "paper"
FIGURES = HERE / "figures"
SHEARED = EXAMPLES / "sheared_current.toml"
SEA_STATE = EXAMPLES / "sea_state.toml"
INTERPRETATION = "*Interpretation:*"
SPEED_KNOTS = 10.0

# --- part 2: sea states -----------------------------------------------------------------
SEA_STATES = ((2.0, 8.0), (4.0, 10.0), (6.0, 12.0))  # (Hs [m], Tp [s])
DECOUPLING_HS = 4.0  # [m] the sea state of the cable comparison
GAMMA, SEED, COMPONENTS, HEAD_SEAS = 3.3, 1, 200, 180.0
SEA_RUN = {"duration": 10800.0, "dt": 0.1, "output_every": 2, "rho_inf": 0.8}
SAMPLE = 0.2  # [s] output spacing of every sea run
WELCH_SEGMENT = 409.6  # [s] of each Welch segment (2048 samples at 0.2 s), half overlap
BAND_FRACTION = 0.01  # the transfer is shown where S_top exceeds this fraction of its peak
SLOW = 0.3  # [rad/s] body heave below this is counted as slow (below the wave band)
CABLES = {  # label: paper scenario
    "460 m": "cable460_straight.toml",
    "293 m": "cable293_straight.toml",
    "125 m": "cable125_straight.toml",
}
BARE_460 = "460 m, fairing -> bare"
STEP_DURATION = 1800.0  # [s] of the step-size check runs
STEP_CASES = (("460 m", 6.0), ("125 m", 4.0))  # (cable, Hs)
STEP_SETTINGS = (  # (integrator, dt [s]); the last is the reference
    ("generalized-alpha", 0.1),
    ("generalized-alpha", 0.05),
    ("generalized-alpha", 0.025),
    ("newmark", 0.1),
    ("newmark", 0.025),
)

# --- part 3: ship stop over a seabed ------------------------------------------------------
SEABED_DEPTH = 400.0  # [m]
STOP_TIME, STOP_RAMP = 100.0, 60.0  # [s] the ship's speed ramps from 10 kn to 0 from here
STOP_RUN = {"duration": 1500.0, "dt": 0.05, "output_every": 2, "rho_inf": 0.5}
STOP_CHECK_DT = 0.1  # [s] the same run with a coarser step, output every step
ON_BED = 0.05  # [m] a cable point this close to the bed (or below it) lies on it
SETTLE = 5.0  # [s] after touchdown, when the landing's own tension drop is over


# --- scenarios --------------------------------------------------------------------------


def simulation_table(settings: dict, integrator: str = "generalized-alpha") -> dict:
    """A [simulation] table: duration, dt, output_every and the integrator."""
    table = {k: settings[k] for k in ("duration", "dt", "output_every")}
    table["integrator"] = integrator
    if integrator == "generalized-alpha":
        table["rho_inf"] = settings["rho_inf"]
    return table


def wet_weight_per_length(section, water_density: float, gravity: float) -> float:
    """[N/m] of a cable section in water."""
    area = math.pi * section.diameter**2 / 4
    return (section.mass_per_length - water_density * area) * gravity


def top_element(steady) -> np.ndarray:
    """Unit vector along the top element of a steady shape, from the tow point down."""
    chord = steady.nodes[1] - steady.nodes[0]
    return chord / np.linalg.norm(chord)


def top_stiffness(sc) -> float:
    """EA / h [N/m] of the top element."""
    top = sc.cable.sections[0]
    return top.axial_stiffness / (top.length / top.elements)


# --- part 1: sheared current, steady ----------------------------------------------------


def depth_average(system, depth: float, spacing: float = 0.5) -> np.ndarray:
    """The profile's current [m/s, global] averaged over depth from 0 to `depth` [m]: the
    mean of each component, (1/d) int_0^d c(z) dz, by the trapezoidal rule on the profile
    towopt uses (system.current, the C1 Hermite interpolation of §2.7)."""
    z = np.linspace(0.0, depth, int(depth / spacing) + 1)
    c = np.array([system.current(None, zi) for zi in z])
    return np.trapezoid(c, z, axis=0) / depth


def current_cases() -> dict:
    """The steady tows in the sheared profile, in no current, and in the uniform current
    equal to the profile's average over 0 to the sheared case's body depth."""
    data = read_scenario(SHEARED)
    sheared = scenario(data, "sheared current profile", EXAMPLES)
    system = build_system(sheared)
    steady = solve_steady(system)
    mean = depth_average(system, steady.depth)
    env = {k: v for k, v in data.get("environment", {}).items() if k != "current_profile"}
    calm = {**data, "environment": {**env, "current": [0.0, 0.0, 0.0]}}
    uniform = {**data, "environment": {**env, "current": [float(mean[0]), float(mean[1]), 0.0]}}
    cases = {"sheared profile": steady}
    for name, d in (("no current", calm), ("uniform depth-average", uniform)):
        cases[name] = solve_steady(build_system(scenario(d, name, EXAMPLES)))
    return {"cases": cases, "average": mean, "system": system, "over": steady.depth}


def current_figure(part1) -> str:
    fig, axes = plt.subplots(1, 4, figsize=(18, 5))
    for name, s in part1["cases"].items():
        n = s.nodes
        axes[0].plot(n[:, 0], n[:, 1], ".-", label=name)
        axes[1].plot(n[:, 0], n[:, 2], ".-", label=name)
        axes[2].plot(n[:, 1], n[:, 2], ".-", label=name)
    axes[0].set(xlabel="X, along the tow [m]", ylabel="Y, starboard [m] (exaggerated)")
    axes[0].set_title("plan view of the steady cable (nodes)")
    axes[1].set(xlabel="X, along the tow [m]", ylabel="depth Z [m]")
    axes[1].set_title("depth profile of the steady cable")
    axes[2].set(xlabel="Y, starboard [m]", ylabel="depth Z [m]")
    axes[2].set_title("cross-track offset against depth")
    z = np.linspace(0.0, 420.0, 421)
    c = np.array([part1["system"].current(None, zi) for zi in z])
    mean = part1["average"]
    for i, axis in enumerate("XY"):
        (line,) = axes[3].plot(c[:, i], z, label=f"profile, towards {axis}")
        axes[3].axvline(mean[i], color=line.get_color(), ls="--", label=f"uniform average, {axis}")
    axes[3].axhline(part1["over"], color="0.5", lw=0.8, label="averaged down to here")
    axes[3].set(xlabel="current [m/s]", ylabel="depth Z [m]")
    axes[3].set_title("the current towopt applies")
    for a in axes:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    for a in axes[1:]:
        a.invert_yaxis()
    fig.suptitle(
        f"steady 460 m tow at {SPEED_KNOTS:g} kn: sheared cross-current vs no current vs its "
        "uniform depth-average (towopt.solve_steady)"
    )
    return save(fig, FIGURES, "sheared_current_cable.png")


# --- part 2: sea states -----------------------------------------------------------------


def sea_data(cable: str, hs: float, tp: float, settings=SEA_RUN) -> dict:
    """A paper cable in head seas: the [environment.waves] and [ship] tables of
    sea_state.toml with this Hs and Tp, and the run `settings`."""
    data, sea = read_scenario(PAPER / CABLES[cable]), read_scenario(SEA_STATE)
    waves = {
        **sea["environment"]["waves"],
        **{"hs": hs, "tp": tp, "gamma": GAMMA, "seed": SEED, "components": COMPONENTS},
        "direction_deg": HEAD_SEAS,
    }
    data["environment"] = {**data.get("environment", {}), "waves": waves}
    data["ship"] = sea["ship"]
    data["simulation"] = simulation_table(settings)
    return data


def fairing_to_bare(data: dict) -> dict:
    """The faired section replaced by bare cable of the same length and element count: every
    property (diameter, mass, EA, added mass, drag law) copied from the bare section."""
    bare, fairing = data["cable"]["sections"]
    replaced = {**bare, "name": "bare (was fairing)", "length": fairing["length"]}
    replaced["elements"] = fairing["elements"]
    return {**data, "cable": {**data["cable"], "sections": [bare, replaced]}}


def rao_amplitude(dof: str, period: float) -> float:
    """|RAO| [m/m] of a translation in the ship's table, head seas, at a wave period [s]."""
    ship = read_scenario(SEA_STATE)["ship"]
    table = RaoTable(
        EXAMPLES / ship["raos"], ship["axes"], ship["rao_phase"], ship["rao_rotation_units"]
    )
    return float(np.abs(table(2 * math.pi / period, HEAD_SEAS)[DOFS.index(dof), 0]))


def harmonic_std(displacement: np.ndarray, direction) -> float:
    """Std [m] of the tow point's motion along `direction` from its complex harmonics
    [n, 3] (linear theory: sqrt(sum |D . u|^2 / 2))."""
    return float(np.sqrt(np.sum(np.abs(displacement @ np.asarray(direction, float)) ** 2) / 2))


def tow_motion(run: dict) -> dict:
    """Std [m] of the tow point's wave motion (the tow point less its track) after the
    build-up, measured and of linear theory: heave, surge and along the top element."""
    r, sc = run["result"], run["scenario"]
    after = r.time >= r.attrs["statistics_start"]
    track = build_tow_path(sc.tow, EXAMPLES).sample(r.time[after])
    motion = r.tow_point[after] - track
    _, displacement = run["tow_path"].ship_motion.harmonics(run["steady"].velocity)
    axes = {"heave": (0, 0, 1), "surge": (1, 0, 0), "along": top_element(run["steady"])}
    return {
        name: (float(np.std(motion @ np.asarray(u, float))), harmonic_std(displacement, u))
        for name, u in axes.items()
    }


def transfer(result) -> dict:
    """Body heave from tow-point heave after the build-up, against encounter frequency
    [rad/s]: H1 = |S_tb| / S_tt (Welch cross-spectrum), sqrt(S_bb / S_tt), coherence, and
    the one-sided spectra per rad/s."""
    after = result.time >= result.attrs["statistics_start"]
    top, body = result.tow_point[after, 2], result.body_depth[after]
    kw = {"fs": 1 / SAMPLE, "nperseg": int(round(WELCH_SEGMENT / SAMPLE)), "detrend": "constant"}
    f, s_tt = welch(top, **kw)
    _, s_bb = welch(body, **kw)
    _, s_tb = csd(top, body, **kw)
    _, coh = coherence(top, body, **kw)
    with np.errstate(divide="ignore", invalid="ignore"):
        return {
            "omega": 2 * np.pi * f,
            "h1": np.abs(s_tb) / s_tt,
            "ratio": np.sqrt(s_bb / s_tt),
            "coherence": coh,
            "s_top": s_tt / (2 * np.pi),
            "s_body": s_bb / (2 * np.pi),
            "band": s_tt > BAND_FRACTION * s_tt.max(),
        }


def slow_share(spectra: dict) -> float:
    """Fraction of the body heave variance below SLOW [rad/s]."""
    w, s = spectra["omega"], spectra["s_body"]
    return float(np.trapezoid(s[w < SLOW], w[w < SLOW]) / np.trapezoid(s, w))


def linear_parts(system, tow_path, steady) -> dict:
    """The steady tow linearized (towopt.frequency_response) at each wave component's
    encounter frequency [rad/s]: |body heave| / |tow-point heave| [m/m] per component (the
    body answering the tow point's whole motion), and the body heave std [m] that the tow
    point's surge alone and its heave alone would drive."""
    omega, displacement = tow_path.ship_motion.harmonics(steady.velocity)
    response = frequency_response(system, omega, steady.velocity)
    parts = response.body_heave * displacement  # [n, 3]: from X, Y and Z motion

    def std(x):
        return float(np.sqrt(np.sum(np.abs(x) ** 2) / 2))

    return {
        "omega": omega,
        "transfer": np.abs(parts.sum(axis=1)) / np.abs(displacement[:, 2]),
        "from_surge": std(parts[:, 0]),
        "from_heave": std(parts[:, 2]),
    }


def sea_run(label: str, data: dict) -> dict:
    """Build, solve the steady tow, simulate, and measure what the report needs."""
    t0 = time.perf_counter()
    sc = scenario(data, label, EXAMPLES)
    system = build_system(sc)
    tow_path = scenario_tow_path(sc)
    steady = solve_steady(system)
    result = simulate(system, tow_path, backend="compiled", throw=False)
    run = {"label": label, "scenario": sc, "system": system, "tow_path": tow_path}
    run |= {"steady": steady, "result": result, "stats": result.attrs.get("statistics")}
    run["motion"] = tow_motion(run)
    run["spectra"] = transfer(result)
    run["slow_share"] = slow_share(run["spectra"])
    run["linear"] = sea_state_response(system, tow_path.ship_motion)
    run["linear_parts"] = linear_parts(system, tow_path, steady)
    after = result.time >= result.attrs["statistics_start"]
    run["mean_shift"] = float(np.mean(result.body_depth[after]) - steady.depth)
    run["wall"] = time.perf_counter() - t0
    print(
        f"  {label}: {result.status.value}, run {result.attrs['wall_time']:.1f} s "
        f"(with build, compile and analysis {run['wall']:.1f} s), "
        f"warnings {len(result.attrs['warnings'])}",
        flush=True,
    )
    return run


def sea_state_runs() -> dict:
    runs = {}
    for hs, tp in SEA_STATES:
        runs[(hs, tp)] = sea_run(f"460 m, Hs {hs:g} m, Tp {tp:g} s", sea_data("460 m", hs, tp))
    return runs


def decoupling_runs(sea_states: dict) -> dict:
    tp = dict(SEA_STATES)[DECOUPLING_HS]
    runs = {"460 m": sea_states[(DECOUPLING_HS, tp)]}
    for label in ("293 m", "125 m"):
        runs[label] = sea_run(
            f"{label}, Hs {DECOUPLING_HS:g} m", sea_data(label, DECOUPLING_HS, tp)
        )
    bare = fairing_to_bare(sea_data("460 m", DECOUPLING_HS, tp))
    runs[BARE_460] = sea_run(f"{BARE_460}, Hs {DECOUPLING_HS:g} m", bare)
    return runs


def integrator(kind: str, rho_inf: float):
    return GeneralizedAlpha(rho_inf) if kind == "generalized-alpha" else Newmark()


def step_case(cable: str, hs: float) -> dict:
    """One sea state run for STEP_DURATION with every (integrator, dt) of STEP_SETTINGS,
    all sampled every SAMPLE s, and the tension differences against the last (reference)."""
    settings = {**SEA_RUN, "duration": STEP_DURATION}
    sc = scenario(sea_data(cable, hs, dict(SEA_STATES)[hs], settings), f"{cable} step", EXAMPLES)
    system, tow_path = build_system(sc), scenario_tow_path(sc)
    runs = {}
    for kind, dt in STEP_SETTINGS:
        every = int(round(SAMPLE / dt))
        method = integrator(kind, SEA_RUN["rho_inf"])
        runs[(kind, dt)] = simulate(
            system, tow_path, dt=dt, output_every=every, integrator=method, backend="compiled"
        )
        print(f"  step check {cable} Hs {hs:g} m, {kind} dt {dt:g} s: done", flush=True)
    steady = solve_steady(system)
    return {
        "cable": cable,
        "hs": hs,
        "runs": runs,
        "linear": sea_state_response(system, tow_path.ship_motion),
        "mechanism": boundary_error(runs, tow_path, steady, sc),
    }


def boundary_error(runs: dict, tow_path, steady, sc) -> dict:
    """Regression of the generalized-alpha dt 0.1 s tension minus the reference's on the tow
    point's acceleration along the top element, against the offset generalized-alpha leaves
    when it takes the prescribed tow point at t + (1 - alpha_f) dt while interpolating the
    free nodes, alpha_f (1 - alpha_f) dt^2 / 2 times the acceleration, times EA / h."""
    coarse = runs[STEP_SETTINGS[0]]
    reference = runs[STEP_SETTINGS[-1]]
    t = coarse.time
    after = t >= coarse.attrs["statistics_start"]
    accel = np.array(tow_path.function.map(len(t))(t.reshape(1, -1))[2]).T @ top_element(steady)
    diff = coarse.tension_tow_point - reference.tension_tow_point
    slope, _ = np.polyfit(accel[after], diff[after], 1)
    _, af, _, _ = GeneralizedAlpha(SEA_RUN["rho_inf"]).coefficients
    dt = STEP_SETTINGS[0][1]
    return {
        "slope": float(slope),
        "predicted": af * (1 - af) / 2 * dt**2 * top_stiffness(sc),
        "correlation": float(np.corrcoef(accel[after], diff[after])[0, 1]),
        "difference_std": float(np.std(diff[after])),
        "alpha_f": af,
        "stiffness": top_stiffness(sc),
    }


def sea_state_figure(runs: dict) -> str:
    hs = [k[0] for k in runs]
    stats = [r["stats"] for r in runs.values()]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    keys = ("tension_mean", "tension_std", "tension_max", "tension_min")
    kn = np.array([[s[k] / 1e3 for k in keys] for s in stats])
    axes[0].plot(hs, kn[:, 0], "o-", label="mean")
    axes[0].fill_between(hs, kn[:, 0] - kn[:, 1], kn[:, 0] + kn[:, 1], alpha=0.3, label="+-std")
    axes[0].plot(hs, kn[:, 2], "^--", label="max")
    axes[0].plot(hs, kn[:, 3], "v--", label="min")
    linear = np.array([r["linear"]["tension_std"] / 1e3 for r in runs.values()])
    axes[0].plot(hs, kn[:, 0] + linear, "k:", label="+-std, linear estimate")
    axes[0].plot(hs, kn[:, 0] - linear, "k:")
    axes[0].set(xlabel="Hs [m]", ylabel="tow-point tension |F_tow| [kN]")
    axes[0].set_title("tow-point tension (generalized-alpha, dt 0.1 s)")
    axes[1].plot(hs, [s["tow_point_heave_std"] for s in stats], "o-", label="tow point heave")
    axes[1].plot(
        hs, [r["motion"]["surge"][0] for r in runs.values()], "d-", label="tow point surge"
    )
    axes[1].plot(hs, [s["body_heave_std"] for s in stats], "s-", label="body (CG) heave")
    axes[1].set(xlabel="Hs [m]", ylabel="standard deviation [m]")
    axes[1].set_title("motion std after the build-up")
    axes[2].plot(hs, [s["heave_ratio"] for s in stats], "o-")
    axes[2].set(xlabel="Hs [m]", ylabel="body / tow-point heave std [-]")
    axes[2].set_title("heave ratio")
    for a in axes:
        a.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[1].legend(fontsize=8)
    fig.suptitle(
        f"460 m cable, {SPEED_KNOTS:g} kn, JONSWAP head seas (gamma {GAMMA:g}, seed {SEED}),"
        f" {SEA_RUN['duration']:g} s runs: statistics vs Hs (Tp = 8, 10, 12 s)"
    )
    return save(fig, FIGURES, "sea_states_vs_hs.png")


def transfer_figure(runs: dict) -> str:
    fig, axes = plt.subplots(3, 1, figsize=(9, 11), sharex=True)
    for label, run in runs.items():
        h = run["spectra"]
        band = h["band"]
        (line,) = axes[1].plot(h["omega"][band], h["h1"][band], label=f"{label}: |S_tb|/S_tt")
        color = line.get_color()
        axes[1].plot(h["omega"][band], h["ratio"][band], ":", color=color)
        linear = run["linear_parts"]
        axes[1].plot(linear["omega"], linear["transfer"], ".", ms=3, color=color, alpha=0.6)
        axes[2].plot(h["omega"][band], h["coherence"][band], color=color, label=label)
    axes[0].plot(h["omega"], h["s_top"], "k")
    axes[0].set_ylabel("tow-point heave S_tt [m^2 s/rad]")
    axes[0].set_title(
        f"Hs {DECOUPLING_HS:g} m head seas, {SPEED_KNOTS:g} kn: body heave transfer from "
        "tow-point heave (Welch, after the build-up)"
    )
    axes[1].set_ylabel("|H| body / tow-point heave [m/m]")
    axes[1].set_title(
        "solid: |cross-spectrum| / S_tt (H1); dotted: sqrt(S_bb / S_tt);\n"
        "dots: linearized steady tow per wave component (towopt.frequency_response)"
    )
    axes[1].set_yscale("log")
    axes[2].set_ylabel("coherence [-]")
    axes[2].set_xlabel("encounter frequency [rad/s]")
    axes[2].set_xlim(0, 2.0)
    for a in axes:
        a.grid(alpha=0.3, which="both")
    axes[1].legend(fontsize=8)
    axes[2].legend(fontsize=8)
    return save(fig, FIGURES, "heave_transfer.png")


def spectra_figure(run: dict) -> str:
    """towopt's own spectra figure (plot_run's spectra.png) of one run."""
    with tempfile.TemporaryDirectory() as folder:
        paths = plot_run(run["result"], folder)
        spectra = next(p for p in paths if p.name == "spectra.png")
        name = "spectra_460m_hs4.png"
        shutil.copy(spectra, FIGURES / name)
    return name


# --- part 3: ship stop over the seabed ---------------------------------------------------


def stop_data(dt: float, output_every: int) -> dict:
    data = read_scenario(PAPER / CABLES["460 m"])
    data["environment"] = {**data.get("environment", {}), "seabed": {"depth": SEABED_DEPTH}}
    data["tow"] = {
        "type": "legs",
        "speed_knots": SPEED_KNOTS,
        "heading_deg": 0.0,
        "ramp_time": STOP_RAMP,
        "speed_changes": [{"time": STOP_TIME, "speed_knots": 0.0}],
        "legs": [{"type": "straight", "length": 100000.0}],
    }
    data["simulation"] = simulation_table({**STOP_RUN, "dt": dt, "output_every": output_every})
    return data


def footprint_depths(result, body) -> np.ndarray:
    """[n, 4] depths [m] of the rigid body's four contact points (+-l/2, +-l/8, clearance)
    of its body frame (docs/model.md §2.8), clearance 0 by default."""
    h = ca.SX.sym("h", 3)
    half, clearance = body.reference_length / 2, 0.0
    corners = ca.horzcat(
        *[ca.DM([sx * half, sy * half / 4, clearance]) for sx in (1, -1) for sy in (1, -1)]
    )
    offsets = ca.Function("corners", [h], [(global_to_body(h).T @ corners)[2, :]])
    dz = np.array(offsets.map(len(result.time))(result.body_euler.T)).reshape(-1, 4)
    return result.body_depth[:, None] + dz


def cable_on_bed(nodes: np.ndarray) -> tuple[int, float]:
    """(cable nodes within ON_BED of the bed, not counting the tow point and the body's
    attachment node; length [m] of the straight elements lying within ON_BED of it, by
    linear interpolation of depth along each element)."""
    level = SEABED_DEPTH - ON_BED
    on = int(np.count_nonzero(nodes[1:-1, 2] >= level))
    length = 0.0
    for a, b in zip(nodes[:-1], nodes[1:], strict=True):
        chord = float(np.linalg.norm(b - a))
        za, zb = a[2] - level, b[2] - level
        if za >= 0 and zb >= 0:
            length += chord
        elif za * zb < 0:
            length += chord * max(za, zb) / abs(za - zb)
    return on, length


def gauss_points(nodes: np.ndarray, points: int) -> np.ndarray:
    """Depths [m] of the quadrature points of every (straight) element, where the seabed's
    push on the cable is evaluated (docs/model.md §2.8)."""
    zeta = (np.polynomial.legendre.leggauss(points)[0] + 1) / 2
    z = nodes[:, 2]
    return (z[:-1, None] * (1 - zeta) + z[1:, None] * zeta).ravel()


def peak_after(result, first: int | None) -> tuple[float, float]:
    """(largest tow-point tension [N] from SETTLE s after touchdown on, its time [s])."""
    if first is None:
        return float("nan"), float("nan")
    start = int(np.searchsorted(result.time, result.time[first] + SETTLE))
    i = start + int(np.argmax(result.tension_tow_point[start:]))
    return float(result.tension_tow_point[i]), float(result.time[i])


def retensions(element_tension: np.ndarray, first: int | None) -> int:
    """Times an element goes from slack (tension < 1 N) to taut after sample `first`."""
    if first is None:
        return 0
    slack = element_tension[first:] < 1.0
    return int(np.count_nonzero(slack[:-1] & ~slack[1:]))


def stop_run(dt: float, output_every: int) -> dict:
    t0 = time.perf_counter()
    sc = scenario(stop_data(dt, output_every), f"ship stop over {SEABED_DEPTH:g} m", PAPER)
    result = simulate(build_system(sc), backend="compiled", throw=False)
    feet = footprint_depths(result, sc.body)
    penetration = feet.max(axis=1) - SEABED_DEPTH
    touched = np.nonzero(penetration >= 0)[0]
    on, length = cable_on_bed(result.nodes[-1])
    first = int(touched[0]) if touched.size else None
    wall = time.perf_counter() - t0
    print(f"  ship stop dt {dt:g} s: {result.status.value}, {wall:.1f} s", flush=True)
    return {
        "scenario": sc,
        "result": result,
        "penetration": penetration,
        "cg_penetration": result.body_depth - SEABED_DEPTH,
        "touchdown": None if first is None else float(result.time[first]),
        "pitch": None if first is None else math.degrees(result.body_euler[first, 1]),
        "gauss_penetration": gauss_points(result.nodes[-1], sc.cable.quadrature).max()
        - SEABED_DEPTH,
        "slack_elements": int(np.count_nonzero(result.element_tension[-1] < 1.0)),
        "peak_after": peak_after(result, first),
        "retensions": retensions(result.element_tension, first),
        "nodes_on_bed": on,
        "length_on_bed": length,
        "wall": wall,
        "dt": dt,
    }


def stop_figures(stop: dict) -> list[str]:
    return [stop_history_figure(stop), stop_snapshot_figure(stop)]


def stop_history_figure(stop: dict) -> str:
    r = stop["result"]
    fig, axes = plt.subplots(3, 1, figsize=(9, 10), sharex=True)
    axes[0].plot(r.time, r.body_depth, label="body CG depth")
    axes[0].axhline(SEABED_DEPTH, color="saddlebrown", label=f"seabed {SEABED_DEPTH:g} m")
    axes[0].set_ylabel("depth [m]")
    axes[0].invert_yaxis()
    axes[0].set_title(
        f"460 m cable, ship stops from {SPEED_KNOTS:g} kn at t = {STOP_TIME:g} s "
        f"(ramp {STOP_RAMP:g} s) over a {SEABED_DEPTH:g} m flat bed"
    )
    axes[1].plot(r.time, 100 * stop["penetration"], label="deepest footprint point")
    axes[1].plot(r.time, 100 * stop["cg_penetration"], "--", label="CG")
    top = max(5.0, 120 * float(np.max(stop["penetration"])))
    axes[1].set_ylim(-top, top)
    axes[1].set_ylabel("below the bed [cm]")
    axes[1].set_title("penetration of the body's contact points (negative: above the bed)")
    axes[2].plot(r.time, r.tension_tow_point / 1e3, label="at the tow point |F_tow|")
    axes[2].plot(r.time, r.tension_body / 1e3, label="at the body |F_body|")
    axes[2].set_ylabel("end-force tension [kN]")
    axes[2].set_xlabel("time [s]")
    for a in axes:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    return save(fig, FIGURES, "ship_stop_history.png")


def stop_snapshot_figure(stop: dict) -> str:
    r = stop["result"]
    fig, axes = plt.subplots(1, 2, figsize=(14, 5.5))
    picks = [0.0, STOP_TIME + STOP_RAMP, stop["touchdown"] or 0.0, 300.0, float(r.time[-1])]
    for t in sorted(set(picks)):
        i = int(np.argmin(np.abs(r.time - t)))
        for ax in axes:
            ax.plot(r.nodes[i, :, 0], r.nodes[i, :, 2], ".-", label=f"t = {r.time[i]:.1f} s")
    for ax in axes:
        ax.axhline(SEABED_DEPTH, color="saddlebrown", lw=2, label="seabed")
        ax.set(xlabel="X, along the tow [m]", ylabel="depth Z [m]")
        ax.invert_yaxis()
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[0].set_title("cable snapshots (nodes), whole water column")
    end = r.nodes[-1]
    axes[1].set_xlim(end[:, 0].max() - 80, end[:, 0].max() + 5)
    axes[1].set_ylim(SEABED_DEPTH + 1, SEABED_DEPTH - 30)
    axes[1].set_title(
        f"near the bed at t = {r.time[-1]:.0f} s (the last node is the body's attachment)"
    )
    fig.suptitle("ship stop over the seabed: cable shapes from towopt.simulate")
    return save(fig, FIGURES, "ship_stop_snapshots.png")


# --- report -----------------------------------------------------------------------------


def seconds(value: float | None) -> str:
    return "never" if value is None else f"{value:.1f}"


def listing(values, fmt: str) -> str:
    return ", ".join(f"{v:{fmt}}" for v in values)


def intro_lines(wall: float) -> list[str]:
    return [
        "# The 460 m system at sea: sheared current, sea states, a ship stop over the seabed",
        "",
        "Generated by `python studies/sea/run_sea.py`: every number below was computed (or read"
        f" from its input files) in that run, which took {wall:.0f} s of wall time on this"
        " machine (2 cores, shared; building, compiling the generated C of every run, solving"
        f" and analysing), with {towopt_source()}. The scenarios are"
        " built in code from `scenarios/examples/sheared_current.toml`,"
        " `scenarios/examples/sea_state.toml` and `scenarios/paper/cable{460,293,125}_straight"
        '.toml` (the paper\'s cables and calibrated body, `drag_speed = "component"`), towed at'
        f" {SPEED_KNOTS:g} kn along X. Paragraphs marked *Interpretation:* are reading, not"
        " measurement.",
        "",
        "**The ship's RAOs are ILLUSTRATIVE**, not a real ship's data:"
        " `scenarios/examples/survey_ship_raos.csv` was written by"
        " `studies/sea/survey_ship_raos.py` from textbook long-wave limits and one-degree-of-"
        "freedom resonances of a notional 80 m survey vessel. The sea-state numbers show how"
        " the cable and body filter a ship's motion, not what a particular ship would see.",
        "",
    ]


def current_lines(part1: dict, figure: str) -> list[str]:
    mean, over, cases = part1["average"], part1["over"], part1["cases"]
    lines = [
        "## 1. Sheared cross-current, steady tow",
        "",
        "Steady straight tow (`solve_steady`) of the 460 m system in three currents: the"
        " profile of `sheared_current.toml` (0.6 m/s to starboard at the surface turning to"
        " 0.4 m/s to port below 200 m), no current, and a uniform current equal to the"
        " profile's depth-average. **How the average is taken:** each horizontal component"
        " of the current towopt applies (its C1 monotone interpolation of the table,"
        " docs/model.md §2.7) is averaged over depth, (1/d) int_0^d c(z) dz, from the surface"
        f" to the sheared case's body depth d = {over:.1f} m (trapezoidal rule, 0.5 m spacing):"
        f" c = ({mean[0]:+.4f}, {mean[1]:+.4f}) m/s (towards X, towards Y). The average is"
        " over depth, not weighted by the cable's length or its drag at each depth.",
        "",
        "| current | body depth [m] | body Y (lateral offset, + starboard) [m] | layback [m] |"
        " tow-point tension [N] | body yaw [deg] | warnings |",
        "|---|---:|---:|---:|---:|---:|---|",
    ]
    for name, s in cases.items():
        lines.append(
            f"| {name} | {s.depth:.2f} | {s.body_position[1]:+.2f} | {s.layback:.2f} |"
            f" {s.tension_tow_point:.0f} | {math.degrees(s.body_euler[2]):+.2f} |"
            f" {warning_text(s.warnings)} |"
        )
    sheared, uniform = cases["sheared profile"], cases["uniform depth-average"]
    calm = cases["no current"]
    y = sheared.nodes[:, 1]
    turn = int(np.argmax(y))
    lines += [
        "",
        figure_line(figure, "steady cable in the three currents"),
        "",
        f"In the sheared current the cable first runs to starboard, to Y = {y[turn]:+.2f} m"
        f" at node {turn} (depth {sheared.nodes[turn, 2]:.0f} m), then back to port, reaching"
        f" Y = {sheared.body_position[1]:+.2f} m at the body: the S shape. The uniform average"
        f" puts the body at Y = {uniform.body_position[1]:+.2f} m"
        + (", on the other side." if y[-1] * uniform.body_position[1] < 0 else "."),
        "",
        f"{INTERPRETATION} the shallow cable is pushed to starboard by the surface current and"
        " the deep cable and body to port by the deep flow. The depth-mean current is nearly"
        " zero because the two cancel over depth, but their effects on the body do not: the"
        " deep flow acts on the steep lower cable and the body, the end that sets the offset,"
        " so the uniform 'equivalent' gets the offset wrong by"
        f" {sheared.body_position[1] - uniform.body_position[1]:+.2f} m, sign included."
        f" Depth and tension hardly change ({sheared.depth - calm.depth:+.2f} m,"
        f" {sheared.tension_tow_point - calm.tension_tow_point:+.0f} N from the calm case: the"
        " cross-flow is small against 10 kn); a current profile matters here for where the"
        " body is laterally, not for how deep it flies.",
        "",
    ]
    return lines


def tp_lines() -> list[str]:
    steep = listing([2 * math.pi * hs / (9.81 * tp**2) for hs, tp in SEA_STATES], ".3f")
    return [
        "**Tp paired with Hs.** Tp = 8, 10, 12 s for Hs = 2, 4, 6 m: the example's Hs 4 m / Tp"
        " 10 s is kept, and Tp grows with Hs as in a wind sea of about constant steepness"
        " (close to Tp = 5 sqrt(Hs), Hs in m, s), which keeps the deep-water steepness"
        f" Hs / L_p = 2 pi Hs / (g Tp^2) at {steep}: well below the 1/15 breaking limit towopt"
        " warns about, in the range of developed seas. The pairing is a choice, not a"
        " scatter-diagram fit.",
        "",
    ]


def settings_lines() -> list[str]:
    s = SEA_RUN
    return [
        "**Runs.** Head seas (`direction_deg` = 180), JONSWAP gamma"
        f" {GAMMA:g}, {COMPONENTS} components, seed {SEED} (the same seed, hence the same wave"
        " components, in every run of one Tp), long-crested; the ship's RAOs and the stern"
        " A-frame tow point of `sea_state.toml` (40 m aft of the RAO origin, 6 m up, motion"
        " ramped in over 30 s). Each run: the steady tow, then"
        f" {s['duration']:g} s, generalized-alpha rho_inf {s['rho_inf']:g}, dt {s['dt']:g} s,"
        f" output every {s['output_every']} steps ({SAMPLE:g} s), compiled backend (the"
        " example's settings). Statistics (`SimulationResult.statistics`, docs/model.md §8.7)"
        " from the end of the 30 s build-up: T is the tow-point end-force tension |F_tow|; a"
        f" slack event is the least element tension falling to {100 * SLACK_FRACTION:g} % of"
        " the mean, a snap load the tow-point tension crossing up through the threshold"
        " (default: twice the mean), both counted on the output samples. Heave: standard"
        " deviation of the tow point's and the body CG's depth. *Linear* columns:"
        " `towopt.sea_state_response`, the steady tow linearized and driven by the same wave"
        " components at their encounter frequencies (no time stepping, no drag nonlinearity).",
        "",
    ]


def sampling_lines(runs: dict) -> list[str]:
    parts = []
    for (hs, tp), run in runs.items():
        sea = run["scenario"].environment.waves
        spectrum = spectrum_function(sea, EXAMPLES)
        lo, hi, var = frequency_band(spectrum, 2 * math.pi / tp)
        error = sampling_error(spectrum, lo, hi, run["stats"]["duration"], var)
        parts.append(f"{100 * error:.1f} % (Hs {hs:g} m)")
    return [
        "**One realization.** The relative standard deviation of a variance estimated from one"
        " record of this length of the wave elevation at a fixed point (`waves.sampling_error`)"
        f" is {', '.join(parts)}; a standard deviation's is about half of it. The encounter"
        " frequencies of the moving ship are higher (more cycles in the record), so this is"
        " roughly an upper bound for the std of heave and tension. Maxima, minima and event"
        " counts of one 3-hour realization scatter far more.",
        "",
    ]


TENSION_HEADER = [
    "| case | steady depth [m] | mean depth in waves - steady [m] | T mean [N] | T std [N] |"
    " T std linear [N] | T max [N] | T min [N] | slack events | snap loads (threshold [N]) |"
    " run: status, integration wall time |",
    "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|",
]
MOTION_HEADER = [
    "| case | tow-point heave std [m] (linear theory) | tow-point surge std [m] (linear) |"
    " tow-point motion along the top element, std [m] (linear) | body heave std [m] |"
    " body heave std linear [m] | linear, from the surge alone / the heave alone [m] |"
    " share of body heave variance below 0.3 rad/s | heave ratio body / tow point |",
    "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
]


def tension_row(label: str, run: dict) -> str:
    s, r = run["stats"], run["result"]
    return (
        f"| {label} | {run['steady'].depth:.1f} | {run['mean_shift']:+.2f} |"
        f" {s['tension_mean']:.0f} | {s['tension_std']:.0f} |"
        f" {run['linear']['tension_std']:.0f} | {s['tension_max']:.0f} |"
        f" {s['tension_min']:.0f} | {s['slack_events']} |"
        f" {s['snap_events']} (> {s['snap_threshold']:.0f}) |"
        f" {r.status.value}, {r.attrs['wall_time']:.1f} s |"
    )


def motion_row(label: str, run: dict) -> str:
    s, m = run["stats"], run["motion"]
    cells = " | ".join(f"{m[k][0]:.3f} ({m[k][1]:.3f})" for k in ("heave", "surge", "along"))
    return (
        f"| {label} | {cells} | {s['body_heave_std']:.4f} |"
        f" {run['linear']['body_heave_std']:.4f} |"
        f" {run['linear_parts']['from_surge']:.4f} / {run['linear_parts']['from_heave']:.4f} |"
        f" {100 * run['slow_share']:.0f} % |"
        f" {s['heave_ratio']:.3f} |"
    )


def run_tables(runs: dict) -> list[str]:
    lines = TENSION_HEADER + [tension_row(label, run) for label, run in runs.items()]
    return lines + [""] + MOTION_HEADER + [motion_row(label, run) for label, run in runs.items()]


def warnings_lines(runs: dict) -> list[str]:
    lines = ["Warnings the runs carry (`result.attrs['warnings']`) and the steady solves':", ""]
    for run in runs.values():
        found = run["result"].attrs["warnings"] + run["steady"].warnings
        lines.append(f"- {run['label']}: {warning_text(found)}")
    return lines + [""]


def sea_state_lines(runs: dict, figures: dict) -> list[str]:
    labelled = {f"Hs {hs:g} m, Tp {tp:g} s": run for (hs, tp), run in runs.items()}
    lines = ["## 2. Sea states", ""] + tp_lines() + settings_lines() + sampling_lines(runs)
    lines += ["### 460 m cable, Hs 2, 4, 6 m", ""] + run_tables(labelled)
    lines += [
        "",
        "Linear theory of the tow point's motion: sqrt(sum |u . D_i|^2 / 2) over the wave"
        " components (`ShipMotion.harmonics`; D_i the tow point's complex displacement, u the"
        " direction), a check of the motion the run imposes. 'Along the top element': the"
        " motion projected on the steady top element's direction.",
        "",
        figure_line(figures["hs"], "statistics vs Hs"),
        "",
    ] + warnings_lines(runs)
    stats = [r["stats"] for r in runs.values()]
    surge = [r["motion"]["surge"][0] for r in runs.values()]
    first, last = runs[SEA_STATES[0]]["linear_parts"], runs[SEA_STATES[-1]]["linear_parts"]
    lines += [
        f"{INTERPRETATION} from Hs 2 to 6 m the tow-point heave std grows"
        f" {stats[-1]['tow_point_heave_std'] / stats[0]['tow_point_heave_std']:.1f}-fold, its"
        f" surge std {surge[-1] / surge[0]:.1f}-fold, but the tension std only"
        f" {stats[-1]['tension_std'] / stats[0]['tension_std']:.2f}-fold and the body heave std"
        f" {stats[-1]['body_heave_std'] / stats[0]['body_heave_std']:.1f}-fold, so the heave"
        f" ratio falls ({listing([s['heave_ratio'] for s in stats], '.3f')}). The longer"
        " periods that come with the higher seas bring more tow-point displacement (the RAOs"
        " approach 1 in long waves) but slower motion, and the tension answers the tow point's"
        " accelerations and velocities along the cable more than its displacement. The heave"
        " ratio is not a property of the cable alone: at Tp"
        f" {SEA_STATES[0][1]:g} s the ship heaves little (heave RAO"
        f" {rao_amplitude('heave', SEA_STATES[0][1]):.2f} m/m at the peak period, surge RAO"
        f" {rao_amplitude('surge', SEA_STATES[0][1]):.2f} m/m), and the linearized tow puts"
        f" {first['from_surge']:.3f} m of body heave std on the tow point's surge alone against"
        f" {first['from_heave']:.3f} m on its heave alone (at Tp {SEA_STATES[-1][1]:g} s:"
        f" {last['from_surge']:.3f} against {last['from_heave']:.3f} m): the surge, passed"
        " along the cable, drives the body's heave as much as the heave does, and the two"
        " largely cancel (together"
        f" {listing([r['linear']['body_heave_std'] for r in runs.values()], '.3f')} m). The"
        " body's mean"
        f" depth rises in waves ({listing([r['mean_shift'] for r in runs.values()], '+.2f')} m)"
        " and a slow (< 0.3 rad/s) part of its heave grows with the sea: both come from the"
        " drag's nonlinearity, which the linear estimate leaves out.",
        "",
    ]
    return lines


def step_lines(checks: list[dict]) -> list[str]:
    ref_kind, ref_dt = STEP_SETTINGS[-1]
    lines = [
        "### Step-size check (generalized-alpha vs Newmark)",
        "",
        f"The first {STEP_DURATION:g} s of two of the sea runs again with each integrator and"
        f" step below (all sampled every {SAMPLE:g} s; statistics after the build-up), and the"
        " linear frequency-domain estimate, which has no time step:",
        "",
        "| case | integrator | dt [s] | T std [N] | T max [N] | body heave std [m] |",
        "|---|---|---:|---:|---:|---:|",
    ]
    for check in checks:
        name = f"{check['cable']}, Hs {check['hs']:g} m"
        for (kind, dt), r in check["runs"].items():
            s = r.attrs["statistics"]
            lines.append(
                f"| {name} | {kind} | {dt:g} | {s['tension_std']:.0f} | {s['tension_max']:.0f} |"
                f" {s['body_heave_std']:.4f} |"
            )
        lin = check["linear"]
        lines.append(
            f"| {name} | linear (frequency domain) | - | {lin['tension_std']:.0f} | - |"
            f" {lin['body_heave_std']:.4f} |"
        )
    lines += ["", "Generalized-alpha's tension error and the tow point's acceleration:", ""]
    lines += [
        "| case | EA/h of the top element [N/m] | slope of dT on the acceleration along the top"
        " element [N/(m/s^2)] | the slope a tow point taken at t + (1 - alpha_f) dt would give,"
        " alpha_f (1 - alpha_f) dt^2 / 2 x EA/h [N/(m/s^2)] |"
        " correlation | std of dT [N] |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for check in checks:
        m = check["mechanism"]
        lines.append(
            f"| {check['cable']}, Hs {check['hs']:g} m | {m['stiffness']:.3g} |"
            f" {m['slope']:+.0f} | {m['predicted']:.0f} | {m['correlation']:+.3f} |"
            f" {m['difference_std']:.0f} |"
        )
    lines += [
        "",
        f"dT: the tension of generalized-alpha at dt {STEP_SETTINGS[0][1]:g} s minus the"
        f" reference ({ref_kind}, dt {ref_dt:g} s) at the same samples, regressed on the tow"
        " point's acceleration along the steady top element (from the tow path).",
        "",
    ]
    return lines + step_interpretation(checks)


def tension_errors(check: dict) -> dict:
    """Relative error [%] of the tension std against the reference (the last setting): of
    the first setting, of Newmark at the first setting's step, and of the linear estimate."""
    stds = {k: r.attrs["statistics"]["tension_std"] for k, r in check["runs"].items()}
    ref = stds[STEP_SETTINGS[-1]]
    coarse = STEP_SETTINGS[0][1]
    return {
        "coarse": 100 * (stds[STEP_SETTINGS[0]] / ref - 1),
        "newmark": 100 * (stds[("newmark", coarse)] / ref - 1),
        "linear": 100 * (check["linear"]["tension_std"] / ref - 1),
    }


def observed_order(check: dict) -> float:
    """log2 of the ratio of generalized-alpha's tension-std errors against the reference at
    dt 0.1 and 0.05 s."""
    ref = check["runs"][STEP_SETTINGS[-1]].attrs["statistics"]["tension_std"]
    coarse, fine = (
        abs(check["runs"][("generalized-alpha", dt)].attrs["statistics"]["tension_std"] - ref)
        for dt in (0.1, 0.05)
    )
    return math.log2(coarse / fine)


def biased(checks: list[dict]) -> bool:
    """The coarse setting's tension std is off the reference by 3 % or more somewhere."""
    return max(abs(tension_errors(c)["coarse"]) for c in checks) >= 3


def step_interpretation(checks: list[dict]) -> list[str]:
    errors = {f"{c['cable']}, Hs {c['hs']:g} m": tension_errors(c) for c in checks}
    kind, dt = STEP_SETTINGS[0]
    found = "; ".join(
        f"{name}: {e['coarse']:+.1f} % ({kind} dt {dt:g} s), {e['newmark']:+.1f} % (newmark dt"
        f" {dt:g} s), {e['linear']:+.1f} % (linear)"
        for name, e in errors.items()
    )
    text = (
        f"{INTERPRETATION} the body heave converges with the step in every scheme. Tension"
        f" std against the reference: {found}."
    )
    if not biased(checks):
        return [
            text + f" The sea-state tensions ({kind}, dt {dt:g} s) are converged to a few"
            " percent, and the tension error is far from the slope a tow point taken at the"
            " collocation time t + (1 - alpha_f) dt would leave.",
            "",
        ]
    mech = checks[0]["mechanism"]
    return [
        text + " Generalized-alpha's tension error goes down with the step at the observed"
        f" order {observed_order(checks[0]):.1f} (its scheme is second order) but with a large"
        " constant, and for the"
        f" {checks[0]['cable']} cable it is almost a multiple (correlation"
        f" {mech['correlation']:+.3f}) of the tow point's acceleration along the cable, with"
        " the slope that the offset between how generalized-alpha takes the prescribed tow"
        " point (its exact position at t + (1 - alpha_f) dt, `integrators.step_residual`) and"
        " the free nodes (interpolated, (1 - alpha_f) q1 + alpha_f q0) predicts once"
        " multiplied by the top element's axial stiffness: the free nodes lag the tow point"
        " by alpha_f (1 - alpha_f) dt^2 / 2 times its acceleration, and the stiff top element"
        " turns that lag into tension. This looks like a defect of towopt's generalized-alpha"
        " with a moving tow point (the tow state should be interpolated like the free"
        " coordinates), not of this study. The sea-state tables were run as asked"
        f" ({kind}, dt {dt:g} s), so their tension std and extremes carry this bias (compare"
        " their linear column); their heave columns do not.",
        "",
    ]


def decoupling_lines(runs: dict, figures: dict) -> list[str]:
    bare = runs[BARE_460]["scenario"].cable.sections[1]
    lines = [
        f"### Decoupling at Hs {DECOUPLING_HS:g} m: cable length and the faired section",
        "",
        "The same waves, ship and tow point for the 460, 293 and 125 m paper cables (the 125 m"
        " cable is faired only), and for the 460 m cable with its faired section replaced by"
        f" bare cable ({bare.length:g} m in {bare.elements} elements as before, with the bare"
        f" section's diameter {bare.diameter:g} m, {bare.mass_per_length:g} kg/m, EA"
        f" {bare.axial_stiffness:.4g} N, added-mass coefficient {bare.added_mass_coefficient:g}"
        f" and drag law '{bare.drag.law}' scale {bare.drag.scale:g}).",
        "",
    ] + run_tables(runs)
    lines += [
        "",
        figure_line(figures["transfer"], "body heave transfer"),
        "",
        f"Transfer: Welch segments of {WELCH_SEGMENT:g} s with half overlap over the"
        " post-build-up record; H1 = |S_tb| / S_tt (cross-spectrum of tow-point and body"
        " heave over the tow-point heave spectrum) and sqrt(S_bb / S_tt), shown where S_tt"
        f" exceeds {100 * BAND_FRACTION:g} % of its peak; the dots are the linearized steady"
        " tow's body heave per wave component over that component's tow-point heave. The"
        " frequencies are encounter frequencies (the record is taken on the moving ship), and"
        " the body answers the tow point's surge as well as its heave (both come from the same"
        " waves, fully coherent), so this is the effective transfer of this ship's motion, not"
        " the response to pure heave. towopt's own spectra figure (`plot_run`; its frequency"
        " axis is the encounter frequency) for the 460 m cable at Hs 4 m:",
        "",
        figure_line(figures["spectra"], "spectra of the 460 m run at Hs 4 m"),
        "",
    ] + warnings_lines({k: v for k, v in runs.items() if k != "460 m"})
    return lines + decoupling_interpretation(runs)


def encounter_frequency(period: float) -> float:
    """[rad/s] of a deep-water head-sea wave of `period` [s] met at the tow speed."""
    omega = 2 * math.pi / period
    return omega + omega**2 / 9.81 * SPEED_KNOTS * KNOT


def wave_band_std(run: dict) -> float:
    """The body heave std [m] of the run without its slow part (below SLOW)."""
    return run["stats"]["body_heave_std"] * math.sqrt(1 - run["slow_share"])


def decoupling_interpretation(runs: dict) -> list[str]:
    ratio = {k: r["stats"]["heave_ratio"] for k, r in runs.items()}
    order = sorted(ratio, key=ratio.get)
    steady = {k: r["steady"].depth for k, r in runs.items()}
    dip = 7.0  # [s] the illustrative heave RAO's dip between its resonance and long waves
    pairs = ", ".join(
        f"{wave_band_std(r):.4f} / {r['linear']['body_heave_std']:.4f} m ({k})"
        for k, r in runs.items()
    )
    return [
        f"{INTERPRETATION} the heave ratio orders the cases as"
        f" {' < '.join(f'{k} ({ratio[k]:.3f})' for k in order)}: going from 125 m to 293 m of"
        f" cable divides it by {ratio['125 m'] / ratio['293 m']:.1f}, going on to 460 m changes"
        f" it by a factor {ratio['460 m'] / ratio['293 m']:.2f}. Near the spectral peak the two"
        " long cables pass only a few percent to a few tens of percent of the tow point's"
        " heave to the body (the notch is where the body heave driven by the tow point's"
        " heave and that driven by its surge cancel), the 125 m cable about half. Above about"
        " 1.2 rad/s the ratio nears 1 for every cable, but not because heave passes through:"
        f" there (a {dip:g} s wave meets the ship at {encounter_frequency(dip):.2f} rad/s) the"
        f" illustrative heave RAO dips ({rao_amplitude('heave', dip):.2f} m/m at {dip:g} s)"
        f" while the surge RAO stays {rao_amplitude('surge', dip):.2f} m/m, so the tow point"
        " hardly heaves and the body's heave there is surge carried along the cable."
        " Replacing the fairing by bare cable leaves the ratio almost unchanged"
        f" ({ratio[BARE_460]:.3f} against {ratio['460 m']:.3f}) although it lifts the steady"
        f" body from {steady['460 m']:.1f} m to {steady[BARE_460]:.1f} m: in this model the"
        " faired section does not decouple the body's heave; the length of cable, and its"
        " shape, do. The tension std does not fall with length (the 460 m cable's is the"
        " highest of the paper cables); this study does not separate its causes. The"
        " time-domain body heave without its slow part and the linear estimate agree: "
        + pairs
        + ".",
        "",
    ]


def stop_lines(stop: dict, check: dict, figures: list[str]) -> list[str]:
    sc = stop["scenario"]
    env = sc.environment
    total_wet = sum(wet_weight_per_length(s, env.water_density, env.gravity) * s.length
                    for s in sc.cable.sections)  # fmt: skip
    s = STOP_RUN
    lines = [
        f"## 3. Ship stop over a {SEABED_DEPTH:g} m seabed",
        "",
        f"The 460 m system towed at {SPEED_KNOTS:g} kn over a flat bed at {SEABED_DEPTH:g} m"
        f" (`[environment.seabed] depth = {SEABED_DEPTH:g}`, default contact stiffness and"
        " damping, `body_clearance` 0); a `legs` tow whose speed ramps to 0 kn from t ="
        f" {STOP_TIME:g} s over {STOP_RAMP:g} s. {s['duration']:g} s, generalized-alpha"
        f" rho_inf {s['rho_inf']:g}, dt {s['dt']:g} s, output every {s['output_every']} steps"
        f" ({s['dt'] * s['output_every']:g} s), compiled backend; repeated with dt"
        f" {STOP_CHECK_DT:g} s (output every step, the same sampling) as a step check.",
        "",
        "**What 'penetration' means here.** The bed pushes the rigid body at four footprint"
        " points of its body frame, (+-l/2, +-l/8, body_clearance) with l its reference length"
        f" ({sc.body.reference_length:g} m), each with a quarter of the default body stiffness"
        " (the body's wet weight over 3 cm, so a resting body sinks about 3 cm;"
        " docs/model.md §2.8). With `body_clearance` 0 the footprint lies at the CG's level,"
        " so the body 'rests' with its CG on the bed. The penetration measured is the deepest"
        " footprint point's depth minus the bed depth (what the penalty acts on; for a level"
        " body, the CG depth minus 400 m); touchdown is the first output sample at which it"
        " is >= 0.",
        "",
        "| dt [s] | status | touchdown [s] | pitch at touchdown [deg] | largest penetration"
        " [m] | largest CG depth - 400 m [m] | final penetration [m] | largest \\|F_tow\\|"
        f" from {SETTLE:g} s after touchdown [N] (at [s]) | final \\|F_tow\\| [N] |"
        " final \\|F_body\\| [N] |"
        f" cable nodes on the bed | cable length within {ON_BED:g} m of the bed [m] | deepest"
        " cable quadrature point below the bed [m] | slack elements at the end | chunks"
        " replayed / halvings | wall [s] |",
        "|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|",
    ]
    lines += [stop_row(run) for run in (stop, check)]
    return lines + stop_notes(stop, check, total_wet, figures)


def stop_row(run: dict) -> str:
    r = run["result"]
    status = f"{r.status.value} {r.message}".strip()
    pitch = "-" if run["pitch"] is None else f"{run['pitch']:+.2f}"
    peak, when = run["peak_after"]
    return (
        f"| {run['dt']:g} | {status} | {seconds(run['touchdown'])} | {pitch} |"
        f" {run['penetration'].max():.4f} | {run['cg_penetration'].max():.4f} |"
        f" {run['penetration'][-1]:.4f} | {peak:.0f} ({when:.1f}) |"
        f" {r.tension_tow_point[-1]:.0f} | {r.tension_body[-1]:.0f} | {run['nodes_on_bed']} |"
        f" {run['length_on_bed']:.1f} | {run['gauss_penetration']:.4f} |"
        f" {run['slack_elements']} | {r.attrs['replayed_chunks']} / {r.attrs['halvings']} |"
        f" {run['wall']:.1f} |"
    )


def stop_notes(stop: dict, check: dict, total_wet: float, figures: list[str]) -> list[str]:
    r, sc = stop["result"], stop["scenario"]
    ship_x, body_x = r.tow_point[-1, 0], r.body_position[-1, 0]
    lowest = r.nodes[-1, 1:-1, 2].max()
    bare, faired = sc.cable.sections
    wet = wet_weight_per_length(bare, sc.environment.water_density, sc.environment.gravity)
    return [
        "",
        f"Warnings of the runs: dt {stop['dt']:g} s: {warning_text(r.attrs['warnings'])};"
        f" dt {check['dt']:g} s: {warning_text(check['result'].attrs['warnings'])}.",
        "",
        f"At the end (t = {r.time[-1]:g} s) the ship is stopped at X = {ship_x:.1f} m and the"
        f" body lies {ship_x - body_x:.1f} m astern of it, still sliding at"
        f" {float(np.linalg.norm(r.body_velocity[-1])):.4f} m/s (the bed has no friction,"
        f" §2.8). The deepest cable node is {lowest - SEABED_DEPTH:.3f} m below the bed, while"
        f" the deepest quadrature point is {stop['gauss_penetration']:.4f} m below it: the bed"
        f" pushes on the cable only at the {sc.cable.quadrature} quadrature points of each"
        " element, so a node at a kink of the resting cable can sit well inside the bed while"
        " the points the penalty sees barely touch it (for comparison, a bare cable lying flat"
        f" on the default stiffness would sink its wet weight {wet:.1f} N/m over 1e5 N/m^2,"
        f" {1000 * wet / 1e5:.2f} mm). The whole cable's wet weight is {total_wet:.0f} N."
        f" Elements are {bare.length / bare.elements:.1f} m (bare) and"
        f" {faired.length / faired.elements:.1f} m (faired) long, so the cable on the bed is"
        " resolved to about an element.",
        "",
        figure_line(figures[0], "ship stop: body depth, penetration and tension vs time"),
        "",
        figure_line(figures[1], "ship stop: cable snapshots with the bed"),
        "",
    ] + stop_interpretation(stop, check, total_wet)


def stop_interpretation(stop: dict, check: dict, total_wet: float) -> list[str]:
    r = stop["result"]
    fine, coarse = stop["penetration"].max(), check["penetration"].max()
    steps = (
        "the two steps agree on it"
        if abs(coarse - fine) < 0.1 * fine
        else f"it depends on the step ({100 * coarse:.2f} cm at dt {check['dt']:g} s), as a"
        " short contact impact resolved by a few steps does, while touchdown time and the"
        " state at rest agree"
    )
    return [
        f"{INTERPRETATION} after the stop the body sinks and swings forward under the ship"
        f" until it lands (t = {seconds(stop['touchdown'])} s, pitched"
        f" {stop['pitch']:+.1f} deg, so one end of its footprint touches first); the tow-point"
        f" tension then drops to about the weight of the hanging cable"
        f" ({r.tension_tow_point[-1]:.0f} N at the end, of the {total_wet:.0f} N of the whole"
        " cable), since the bed carries the body. The largest penetration of the footprint,"
        f" {100 * fine:.2f} cm at dt {stop['dt']:g} s, is the landing impact on top of the"
        " ~3 cm static sink the default body stiffness is designed for; " + steps + ". After"
        f" touchdown elements turn from slack to taut {stop['retensions']} times (output"
        " samples): the short tension bursts are the lowest elements snapping as the cable"
        " settles onto the bed, damped out by generalized-alpha rho_inf 0.5."
        " Only the last element's worth of cable reaches the bed (460 m of cable over 400 m"
        " of water, hanging nearly straight down from the stopped ship); with no friction"
        " nothing holds the body, which keeps creeping.",
        "",
    ]


def limitations_lines(checks: list[dict]) -> list[str]:
    kind, dt = STEP_SETTINGS[0]
    accuracy = "biased high" if biased(checks) else "converged to a few percent"
    return [
        "## Limitations",
        "",
        "- Waves move only the ship's tow point: no wave kinematics act on the cable or the"
        " body (docs/model.md §5.5, D31); the sea surface stays at Z = 0 for the surface check.",
        "- The RAOs are illustrative (see above): in particular their surge is the wave"
        " particles' motion without the hull's averaging of short waves (heave and pitch have"
        f" it), {rao_amplitude('surge', 5.0):.2f} and {rao_amplitude('surge', 6.0):.2f} m/m at"
        " 5 and 6 s, likely too large for an 80 m ship; the tension"
        " std and the body heave at higher encounter frequencies owe much to it. They are"
        " read at each component's wave frequency, as a zero-speed table.",
        "- The ship's motion axes stay those of its initial heading (straight tows here, so"
        " this does not matter in part 2); the ship is not influenced by the cable.",
        "- Statistics and event counts are of the output samples (0.2 s in part 2), after the"
        " 30 s build-up, from one realization (one seed) per sea state; maxima and event"
        " counts of one 3-hour record are themselves random.",
        f"- The sea-state tensions are from {kind} at dt {dt:g} s, {accuracy} (see the"
        " step-size check).",
        "- The cable has 12 elements (37-42 m): the S shape of part 1 and the cable on the"
        " bed in part 3 are resolved only to an element.",
        "- The seabed is frictionless and its push vertical; the body's footprint is four"
        " points at `body_clearance` 0 (the CG's level), not its hull shape.",
        "- The uniform 'equivalent' current of part 1 is one choice (depth mean over the"
        " sheared case's body depth); other weightings (by cable length or drag) differ.",
        "",
    ]


def main():
    t0 = time.perf_counter()
    print("part 1: sheared current (steady)", flush=True)
    part1 = current_cases()
    current_fig = current_figure(part1)
    print("part 2: sea states", flush=True)
    sea_states = sea_state_runs()
    decoupling = decoupling_runs(sea_states)
    sea_figs = {
        "hs": sea_state_figure(sea_states),
        "transfer": transfer_figure(decoupling),
        "spectra": spectra_figure(decoupling["460 m"]),
    }
    checks = [step_case(cable, hs) for cable, hs in STEP_CASES]
    print("part 3: ship stop over the seabed", flush=True)
    stop = stop_run(STOP_RUN["dt"], STOP_RUN["output_every"])
    stop_check = stop_run(STOP_CHECK_DT, 1)
    stop_figs = stop_figures(stop)
    wall = time.perf_counter() - t0
    report = intro_lines(wall) + current_lines(part1, current_fig)
    report += sea_state_lines(sea_states, sea_figs) + step_lines(checks)
    report += decoupling_lines(decoupling, sea_figs)
    report += stop_lines(stop, stop_check, stop_figs) + limitations_lines(checks)
    (HERE / "REPORT.md").write_text("\n".join(report) + "\n")
    print("\n".join(report))
    print(f"wall time {wall:.0f} s", flush=True)


if __name__ == "__main__":
    main()
