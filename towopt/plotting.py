"""Figures: steady cable profiles, and plan views, time histories and snapshots of runs."""

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot_profiles(
    results, labels, path: str | Path, title: str = "", current=None, seabed=None
) -> Path:
    """Cable profiles in the vertical plane of the tow: layback (m) vs depth (m, down); with
    `current` (rows depth [m], cx, cy [m/s, global]) the current profile beside them, along
    and across the first result's tow direction; with `seabed` (rows distance astern [m],
    depth [m]) the bed under the first result."""
    panels = 2 if current is not None else 1
    widths = [3, 1] if panels == 2 else [1]
    fig, axes = plt.subplots(1, panels, figsize=(7 + 2 * (panels - 1), 5), sharey=True,
                             width_ratios=widths, squeeze=False)  # fmt: skip
    ax = axes[0, 0]
    directions = []
    for res, label in zip(results, labels, strict=True):
        u = res.velocity[:2] / max(np.linalg.norm(res.velocity[:2]), 1e-12)
        if np.linalg.norm(res.velocity[:2]) == 0:
            u = np.array([1.0, 0.0])
        directions.append(u)
        aft = -(res.nodes[:, :2] - res.tow_point[:2]) @ u
        (line,) = ax.plot(aft, res.nodes[:, 2], ".-", label=label)
        body_aft = -(res.body_position[:2] - res.tow_point[:2]) @ u
        ax.plot(body_aft, res.body_position[2], "s", color=line.get_color(), ms=8)
    if seabed is not None:
        bed = np.asarray(seabed, float)
        ax.fill_between(bed[:, 0], bed[:, 1], bed[:, 1].max() + 20.0, color="0.8", label="seabed")
    ax.set_xlabel("distance astern of the tow point [m]")
    ax.set_ylabel("depth [m]")
    ax.invert_yaxis()
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend()
    ax.set_title(title or "steady cable profile (squares: body)")
    if current is not None:
        rows = np.asarray(current, float)
        u = directions[0]
        side = np.array([-u[1], u[0]])  # to starboard of the tow direction
        cax = axes[0, 1]
        cax.plot(rows[:, 1:3] @ u, rows[:, 0], label="along the tow")
        cax.plot(rows[:, 1:3] @ side, rows[:, 0], label="to starboard")
        cax.axvline(0.0, color="k", lw=0.5)
        cax.set_xlabel("current [m/s]")
        cax.set_title("current profile")
        cax.grid(True, alpha=0.3)
        cax.legend(fontsize="small")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return _save(fig, path)


def _spectra_figure(ds, title: str, note: str):
    """Power spectral densities (Welch, one-sided, per rad/s) after the wave build-up of the
    tow point's heave, the body's heave and the tow-point tension."""
    from scipy.signal import welch

    t = ds["time"].values
    after = t >= float(ds.attrs["statistics_start"])
    dt = float(np.median(np.diff(t)))
    series = (
        ("tow point heave", ds["tow_point_position"].values[after, 2], "m$^2$ s/rad", 1.0),
        ("body heave", ds["body_depth"].values[after], "m$^2$ s/rad", 1.0),
        ("tow-point tension", ds["tension_tow_point"].values[after] / 1e3, "kN$^2$ s/rad", 1.0),
    )
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    kept = int(np.count_nonzero(after))
    n = min(kept, max(64, kept // 8))  # 8 segments
    for ax, (name, x, unit, _) in zip(axes, series, strict=True):
        f, pxx = welch(x - np.mean(x), fs=1 / dt, nperseg=n)
        ax.plot(2 * np.pi * f, pxx / (2 * np.pi))
        ax.set_ylabel(f"{name}\n[{unit}]")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("frequency [rad/s]")
    axes[-1].set_xlim(0, min(np.pi / dt, 3.0))
    axes[0].set_title(f"spectra after t = {t[after][0]:.0f} s {title}{note}")
    return fig


def _winch_figure(ds, title: str, note: str):
    """The cable's length and payout rate against time, with the body's depth."""
    t, length = ds["time"].values, ds["cable_length"].values
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    axes[0].plot(t, length)
    axes[0].set_ylabel("cable length [m]")
    axes[1].plot(t, np.gradient(length, t))
    axes[1].set_ylabel("payout rate [m/s]")
    axes[2].plot(t, ds["body_depth"].values)
    axes[2].set_ylabel("body depth [m]")
    axes[2].invert_yaxis()
    axes[2].set_xlabel("time [s]")
    for a in axes:
        a.grid(True, alpha=0.3)
    axes[0].set_title(f"winch {title}{note}")
    return fig


def _seabed_under(ds, x):
    """The scenario's seabed depth [m] at global X positions x (a table's rows joined
    linearly: the drawing, not the model's C1 curve), or None without a seabed."""
    bed = json.loads(ds.attrs.get("scenario", "{}")).get("environment", {}).get("seabed")
    if not bed:
        return None
    if isinstance(bed["depth"], list):
        return np.interp(x, bed["x"], bed["depth"])
    return np.full(np.shape(x), float(bed["depth"]))


def _wrapped(degrees):
    """Angles [deg] wrapped to (-180, 180]."""
    return 180.0 - np.mod(180.0 - np.asarray(degrees, float), 360.0)


def _dataset(run):
    return run.to_dataset() if hasattr(run, "to_dataset") else run


def plot_run(run, folder: str | Path) -> list[Path]:
    """Figures of a run (a SimulationResult or its saved Dataset) into `folder`:
    plan view of ship and body tracks, time histories, cable shape snapshots."""
    ds = _dataset(run)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    t = ds["time"].values
    ship, body = ds["tow_point_position"].values, ds["body_position"].values
    title = ds.attrs.get("scenario_name", "")
    note = "" if int(ds.attrs.get("complete", 1)) else "  [INCOMPLETE RUN]"
    paths = []

    fig, ax = plt.subplots(figsize=(6.5, 6))
    ax.plot(ship[:, 1], ship[:, 0], label="ship tow point")
    ax.plot(body[:, 1], body[:, 0], label="towed body")
    every = max(1, len(t) // 8)
    for i in range(0, len(t), every):
        ax.plot([ship[i, 1], body[i, 1]], [ship[i, 0], body[i, 0]], color="0.7", lw=0.6)
    ax.set_xlabel("Y, starboard [m]")
    ax.set_ylabel("X, forward [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend()
    ax.set_title(f"plan view {title}{note}")
    paths.append(_save(fig, folder / "plan_view.png"))

    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    axes[0].plot(t, ds["body_depth"].values, label="body")
    bed = _seabed_under(ds, body[:, 0])
    if bed is not None:
        axes[0].plot(t, bed, color="0.4", ls="--", label="seabed under the body")
        axes[0].legend()
    axes[0].set_ylabel("body depth [m]")
    axes[0].invert_yaxis()
    euler = ds["body_euler"].values
    for i, name in enumerate(("roll", "pitch")):
        axes[1].plot(t, euler[:, i], label=name)
    axes[1].set_ylabel("angle [deg]")
    axes[1].legend()
    axes[2].plot(t, ds["tension_tow_point"].values / 1e3, label="at tow point")
    axes[2].plot(t, ds["tension_body"].values / 1e3, label="at body")
    axes[2].set_ylabel("end-force tension [kN]")
    axes[2].set_xlabel("time [s]")
    axes[2].legend()
    for a in axes:
        a.grid(True, alpha=0.3)
    axes[0].set_title(f"time histories {title}{note}")
    paths.append(_save(fig, folder / "time_histories.png"))

    fig, ax = plt.subplots(figsize=(7, 4))
    velocity = ds["tow_point_velocity"].values
    heading = np.degrees(np.arctan2(velocity[:, 1], velocity[:, 0]))
    for angle, style, label in ((euler[:, 2], "-", "body yaw"), (heading, "--", "ship course")):
        ax.plot(t, _wrapped(angle), style, label=label)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("angle from X towards starboard [deg]")
    ax.set_ylim(-185, 185)
    ax.grid(True, alpha=0.3)
    ax.legend()
    ax.set_title(f"body yaw and ship course {title}{note}")
    paths.append(_save(fig, folder / "yaw.png"))

    fig, ax = plt.subplots(figsize=(7, 5))
    nodes = ds["node_position"].values
    for i in np.linspace(0, len(t) - 1, min(6, len(t))).astype(int):
        rel = nodes[i] - nodes[i, 0]
        ax.plot(np.hypot(rel[:, 0], rel[:, 1]), rel[:, 2], ".-", label=f"t = {t[i]:.0f} s")
    bed = _seabed_under(ds, nodes[-1, :, 0])
    if bed is not None and np.ptp(bed) == 0:
        ax.axhline(bed[0] - nodes[-1, 0, 2], color="k", ls="--", label="seabed")
    elif bed is not None:  # a bathymetry profile, under the last snapshot's nodes
        rel = nodes[-1] - nodes[-1, 0]
        ax.plot(np.hypot(rel[:, 0], rel[:, 1]), bed - nodes[-1, 0, 2], "k--", label="seabed")
    ax.set_xlabel("horizontal distance from the tow point [m]")
    ax.set_ylabel("depth [m]")
    ax.invert_yaxis()
    ax.grid(True, alpha=0.3)
    ax.legend()
    ax.set_title(f"cable shape snapshots {title}{note}")
    paths.append(_save(fig, folder / "cable_snapshots.png"))
    if "cable_length" in ds and np.ptp(ds["cable_length"].values) > 0:  # a winch ran
        paths.append(_save(_winch_figure(ds, title, note), folder / "winch.png"))
    if "statistics_start" in ds.attrs and json.loads(ds.attrs.get("scenario", "{}")).get("ship"):
        paths.append(_save(_spectra_figure(ds, title, note), folder / "spectra.png"))
    return paths


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_envelope(ds, folder: str | Path) -> list[Path]:
    """Envelope figures of a sweep: each output against the first sweep dimension, one line
    per value of the second (if any); limits from the sweep file shaded; failed cases left
    out of the lines and marked with x."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    dims = list(ds["status"].dims)
    x = dims[0]
    outputs = [v for v in ds.data_vars if v not in ("status", "error")]
    limit = {
        "tension": ds.attrs.get("max_tension_limit", 0.0),
        "depth": ds.attrs.get("max_depth_limit", 0.0),
    }
    paths = []
    for name in outputs:
        fig, ax = plt.subplots(figsize=(7, 4.5))
        da = ds[name]
        other = [d for d in dims if d != x]
        groups = [{}] if not other else [{other[0]: v} for v in ds[other[0]].values]
        for sel in groups:
            line = da.sel(sel) if sel else da
            status = ds["status"].sel(sel) if sel else ds["status"]
            rest = [d for d in line.dims if d != x]
            if rest:  # further dimensions: their first value
                line = line.isel({d: 0 for d in rest})
                status = status.isel({d: 0 for d in rest})
            label = ", ".join(f"{k} = {v:g}" for k, v in sel.items()) or None
            (h,) = ax.plot(ds[x].values, line.values, ".-", label=label)
            bad = status.values != "ok"
            ax.plot(
                ds[x].values[bad],
                np.zeros(bad.sum()) + np.nanmin(da.values),
                "x",
                color=h.get_color(),
            )
        kind = "tension" if "tension" in name else "depth" if "depth" in name else None
        if kind and limit[kind]:
            ax.axhspan(
                limit[kind],
                max(limit[kind], np.nanmax(da.values)) * 1.05,
                color="red",
                alpha=0.15,
                label=f"above the {kind} limit",
            )
        ax.set_xlabel(x)
        ax.set_ylabel(f"{name} [{da.attrs.get('units', '')}]")
        if "depth" in name:
            ax.invert_yaxis()
        ax.grid(alpha=0.3)
        if other or (kind and limit[kind]):
            ax.legend(fontsize=8)
        ax.set_title(ds.attrs.get("name", "sweep"))
        paths.append(_save(fig, folder / f"envelope_{name.replace(':', '_')}.png"))
    return paths
