"""Figures: steady profiles and turns; a run's plan view, time histories, yaw, cable snapshots,
winch and spectra; a sweep's envelopes (docs/model.md §8).

Titles say what was computed, read off the results themselves (the cable length used, the tow
speed and manoeuvre, what holds the lower end), never the scenario's name: that only names the
input, on the title's last line. Every axis names a quantity and its unit; tensions are drawn
in kN (the files stay SI). Figures are `matplotlib.figure.Figure` objects outside pyplot's
registry: nothing is left open and no backend is chosen.
"""

import json
import re
import typing
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .frames import KNOT


@dataclass(frozen=True)
class Quantity:
    """A plotted quantity: its `name`, the `unit` it is drawn in, and `scale` from SI."""

    name: str
    unit: str
    scale: float = 1.0

    @property
    def label(self) -> str:
        """'name [unit]': an axis label."""
        return f"{self.name} [{self.unit}]"

    def of(self, si) -> np.ndarray:
        """Values in the drawn unit, from SI values."""
        return np.asarray(si, float) * self.scale


TIME = Quantity("time", "s")
DEPTH = Quantity("depth", "m")
ASTERN = Quantity("distance astern of the tow point, along the ship's heading", "m")
"""The profile's horizontal axis: at the body, the layback (docs/model.md §8.1)."""
PLAN_X, PLAN_Y = Quantity("X, forward", "m"), Quantity("Y, to starboard", "m")
COURSE = Quantity("angle from X towards starboard", "deg")


def tension(where: str) -> Quantity:
    """A cable tension `where` (e.g. 'at the tow point'), in kN."""
    return Quantity(f"tension {where}".strip(), "kN", 1e-3)


@dataclass(frozen=True)
class End:
    """What holds the cable's lower end: the scenario's [body] type (rigid, point, free,
    fixed; '' when unknown)."""

    kind: str

    @property
    def noun(self) -> str:
        """In labels: 'tension at the anchor', 'body depth'."""
        return {"fixed": "anchor", "free": "cable end"}.get(self.kind, "body")

    @property
    def title(self) -> str:
        """In titles: 'rigid body', 'anchored end'."""
        names = {"rigid": "rigid body", "point": "point body", "free": "free end"}
        return names.get(self.kind, "anchored end" if self.kind == "fixed" else "towed body")

    @property
    def has_attitude(self) -> bool:
        """A rigid body has roll, pitch and yaw; a point, a free end or an anchor does not."""
        return self.kind in ("rigid", "")

    @property
    def moves(self) -> bool:
        return self.kind != "fixed"


def _metres(x: float) -> str:
    return f"{round(float(x), 1):g}"


def _knots(u: float) -> str:
    return f"{float(u) / KNOT:.1f}"


def _span(values: Iterable[float], unit: str, show: Callable[[float], str]) -> str:
    """'v unit', or 'low to high unit' when the values differ as shown."""
    shown = sorted({show(v) for v in values}, key=float)
    return f"{shown[0]} {unit}" if len(shown) == 1 else f"{shown[0]} to {shown[-1]} {unit}"


def _wrapped(degrees):
    """Angles [deg] wrapped to (-180, 180]."""
    return 180.0 - np.mod(180.0 - np.asarray(degrees, float), 360.0)


def _title(fig: Figure, subject: str, state: str, note: str = "") -> None:
    """The figure's title: its subject, what was computed, and a `note` naming the input."""
    fig.suptitle("\n".join([subject, state] + [note] * bool(note)), fontsize=10)


def _input(name: str) -> str:
    """The title's note on the scenario a result came from (its name or file)."""
    return f"scenario: {name}" if name else ""


def _finish(ax, legend: bool = True) -> None:
    ax.grid(True, alpha=0.3)
    if legend and ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize="small")


def _save(fig: Figure, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


# --- steady profiles and turns ---------------------------------------------------------------


def _steady_state(results: Sequence) -> str:
    """What steady results computed: 'steady starboard turn of radius 500 m at 10.0 kn;
    460 m cable, rigid body' (ranges where they differ)."""
    speeds = [r.speed for r in results]
    turns = {
        "straight tow"
        if not r.turn_rate
        else f"{'starboard' if r.turn_rate > 0 else 'port'} turn of radius "
        f"{_metres(r.speed / abs(r.turn_rate))} m"
        for r in results
    }
    how = f"steady {turns.pop()}" if len(turns) == 1 else "steady tows and turns"
    how += f" at {_span(speeds, 'kn', _knots)}"
    if max(speeds) == 0:
        how = "static equilibrium, tow point at rest"
    ends = {End(r.body_type).title for r in results}
    what = [ends.pop() if len(ends) == 1 else "several ends"]
    lengths = [r.cable_length for r in results if np.isfinite(r.cable_length)]
    if lengths:  # a SteadyResult made by hand may not know its length
        what.insert(0, f"{_span(lengths, 'm', _metres)} cable")
    return f"{how}; {', '.join(what)}"


def _heading(res) -> np.ndarray:
    """Unit horizontal vector [2] of the ship's heading (the tow point's velocity); with no
    speed, from the body towards the tow point, else X."""
    for u in (res.velocity[:2], res.tow_point[:2] - res.body_position[:2]):
        if np.linalg.norm(u) > 0:
            return u / np.linalg.norm(u)
    return np.array([1.0, 0.0])


def _profile_panel(ax, results, labels, seabed) -> None:
    """Depth against the distance astern along each result's heading."""
    for res, label in zip(results, labels, strict=True):
        u = _heading(res)
        (line,) = ax.plot(
            -(res.nodes[:, :2] - res.tow_point[:2]) @ u, res.nodes[:, 2], ".-", label=label
        )
        body_aft = -(res.body_position[:2] - res.tow_point[:2]) @ u
        ax.plot(body_aft, res.body_position[2], "s", color=line.get_color(), ms=8)
    end = End(results[0].body_type)
    marker = f"{end.noun} (astern: the layback)" if end.moves else end.noun
    ax.plot([], [], "s", color="0.3", label=marker)
    if seabed is not None:
        bed = np.asarray(seabed, float)
        ax.fill_between(bed[:, 0], bed[:, 1], bed[:, 1].max() + 20.0, color="0.8", label="seabed")
    ax.set_xlabel(ASTERN.label)
    ax.set_ylabel(DEPTH.label)
    ax.invert_yaxis()
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title("cable in the vertical plane of the heading", fontsize="medium")
    _finish(ax)


def _circle(centre, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """(Y, X) of a horizontal circle, for a plan view."""
    a = np.linspace(0.0, 2 * np.pi, 361)
    return centre[1] + radius * np.sin(a), centre[0] + radius * np.cos(a)


def _turn_plan_panel(ax, res, label: str) -> None:
    """Plan view of a steady turn: the cable, the ship's and the body's circles about the
    turning centre, and the layback measured along the ship's heading."""
    centre, radius = res.turning_centre, res.speed / abs(res.turn_rate)
    end = End(res.body_type)
    (line,) = ax.plot(res.nodes[:, 1], res.nodes[:, 0], ".-", label=f"cable, {label}")
    ax.plot(
        *_circle(centre, radius), color="k", lw=0.8, label=f"ship's circle, R = {_metres(radius)} m"
    )
    if end.moves:
        r_body = res.body_turning_radius
        ax.plot(
            *_circle(centre, r_body),
            "--",
            color=line.get_color(),
            lw=0.8,
            label=f"{end.noun}'s circle, r = {r_body:.1f} m",
        )
    ax.plot(
        res.body_position[1],
        res.body_position[0],
        "s",
        color=line.get_color(),
        ms=8,
        label=end.noun,
    )
    u, tow = _heading(res), res.tow_point[:2]
    bow = tow + 0.15 * abs(res.layback) * u
    ax.annotate(
        "",
        xy=bow[::-1],
        xytext=tow[::-1],
        arrowprops={"arrowstyle": "->", "color": "k"},
    )
    foot = tow - res.layback * u  # the body's foot on the line astern along the heading
    ax.plot(
        [tow[1], foot[1], res.body_position[1]],
        [tow[0], foot[0], res.body_position[0]],
        ":",
        color="0.3",
        lw=1.0,
        label=f"layback along the heading, {res.layback:.1f} m",
    )
    extent = np.vstack([res.nodes[:, :2], foot, bow])
    if np.linalg.norm(centre[:2] - tow) < 1.5 * np.ptp(extent, axis=0).max():
        ax.plot(centre[1], centre[0], "k+", ms=10, label="turning centre")
        extent = np.vstack([extent, centre[:2]])
    middle = (extent.min(axis=0) + extent.max(axis=0)) / 2
    half = 0.6 * max(np.ptp(extent, axis=0).max(), 1.0)  # a square window, 20 % margin
    ax.set_xlim(middle[1] - half, middle[1] + half)
    ax.set_ylim(middle[0] - half, middle[0] + half)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(PLAN_Y.label)
    ax.set_ylabel(PLAN_X.label)
    ax.set_title("plan view (arrow: the ship's heading)", fontsize="medium")
    _finish(ax, legend=False)
    ax.legend(fontsize="small", loc="upper center", bbox_to_anchor=(0.5, -0.13), ncols=2)


def _current_panel(ax, current, u: np.ndarray) -> None:
    """The current profile (rows depth [m], cx, cy [m/s, global]) along and across `u`."""
    rows = np.asarray(current, float)
    side = np.array([-u[1], u[0]])  # to starboard of the heading
    ax.plot(rows[:, 1:3] @ u, rows[:, 0], label="along the heading")
    ax.plot(rows[:, 1:3] @ side, rows[:, 0], label="to starboard")
    ax.axvline(0.0, color="k", lw=0.5)
    ax.set_xlabel(Quantity("current", "m/s").label)
    ax.set_title("current profile", fontsize="medium")
    _finish(ax)


def profile_figure(results, labels=None, source: str = "", current=None, seabed=None) -> Figure:
    """Steady states: the cable in the vertical plane of the ship's heading, depth against
    distance astern [m]; a plan view beside it for a steady turn (the first turning result);
    with `current` (rows depth [m], cx, cy [m/s, global]) the current profile along and across
    the first result's heading; with `seabed` (rows distance astern [m], depth [m]) the bed.
    labels: one per result (default the tow speed); source: the input, as a subtitle."""
    results = list(results)
    labels = list(labels) if labels is not None else [f"{_knots(r.speed)} kn" for r in results]
    turning = next((k for k, r in enumerate(results) if r.turn_rate), None)
    widths = ([3] if turning is not None else []) + [3] + ([1] if current is not None else [])
    width = 7.5 + 2.5 * (current is not None) + 5.5 * (turning is not None)
    fig = Figure(figsize=(width, 6.0 if turning is not None else 5.5))
    grid = fig.add_gridspec(1, len(widths), width_ratios=widths)
    at = 0
    if turning is not None:
        _turn_plan_panel(fig.add_subplot(grid[0]), results[turning], labels[turning])
        at = 1
    profile = fig.add_subplot(grid[at])
    _profile_panel(profile, results, labels, seabed)
    if current is not None:
        _current_panel(fig.add_subplot(grid[at + 1], sharey=profile), current, _heading(results[0]))
    subject = "plan view and cable profile" if turning is not None else "cable profile"
    _title(fig, subject, _steady_state(results), _input(source))
    return fig


def plot_profiles(
    results, labels, path: str | Path, source: str = "", current=None, seabed=None
) -> Path:
    """`profile_figure` saved to `path` (its folder made)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return _save(profile_figure(results, labels, source, current, seabed), path)


# --- runs ------------------------------------------------------------------------------------


def _dataset(run):
    return run.to_dataset() if hasattr(run, "to_dataset") else run


def _scenario(ds) -> dict:
    return json.loads(ds.attrs.get("scenario", "{}"))


def _run_end(ds) -> End:
    return End(_scenario(ds).get("body", {}).get("type", ""))


def _smoothed(x: np.ndarray, n: int) -> np.ndarray:
    """Moving average over n samples (ends: over what there is)."""
    kernel = np.ones(max(1, n))
    return np.convolve(x, kernel, "same") / np.convolve(np.ones_like(x), kernel, "same")


def _manoeuvre(t: np.ndarray, velocity: np.ndarray, waves: bool) -> str:
    """The tow point's motion, read off its velocities [m/s, global] at times t [s]: speed and
    course at the start and at the end, and whether it turned. With the ship's motion in
    `waves`, the speeds are means over 30 s, the courses medians over 10 s and the turn is
    judged on the course smoothed over 30 s, so that the wave motion does not count."""
    speed = np.hypot(velocity[:, 0], velocity[:, 1])
    if speed.max() < 1e-6:
        return "tow point at rest"
    moving = speed > 1e-3 * speed.max()
    t, speed, velocity = t[moving], speed[moving], velocity[moving]
    course = np.degrees(np.unwrap(np.arctan2(velocity[:, 1], velocity[:, 0])))
    step = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
    k, w = (max(1, min(int(s / step), len(t) // 4)) if waves else 1 for s in (10.0, 30.0))
    first, last = float(np.median(course[:k])), float(np.median(course[-k:]))
    excursion = np.abs(_smoothed(course, w) - first).max()
    start, end = speed[:w].mean(), speed[-w:].mean()
    steady = abs(end - start) < (0.2 * KNOT if waves else 0.05 * KNOT)  # waves: surge
    held = speed.mean() if waves else start
    at = f"{_knots(held)} kn" if steady else f"{_knots(start)} to {_knots(end)} kn"
    if excursion < 2.0:
        return f"straight tow at {at}, course {_wrapped(first):.0f}°"
    if abs(last - first) < 2.0:
        return f"{at}, course {_wrapped(first):.0f}°, off it by up to {excursion:.0f}° and back"
    side = "starboard" if last > first else "port"
    return (
        f"{at}, course {_wrapped(first):.0f}° to {_wrapped(last):.0f}° "
        f"({abs(last - first):.0f}° turn to {side})"
    )


def _run_state(ds) -> str:
    """What a run computed: its duration, manoeuvre, cable length and lower end."""
    t, length = ds["time"].values, ds["cable_length"].values
    waves = _scenario(ds).get("ship") is not None  # the tow point moves with the ship's heave
    state = (
        f"run of {t[-1] - t[0]:g} s, {_manoeuvre(t, ds['tow_point_velocity'].values, waves)}; "
        f"{_span((length.min(), length.max()), 'm', _metres)} cable, {_run_end(ds).title}"
    )
    return state if int(ds.attrs.get("complete", 1)) else f"{state} [INCOMPLETE RUN]"


def _seabed_under(ds, x):
    """The scenario's seabed depth [m] at global X positions x (a table's rows joined
    linearly: the drawing, not the model's C1 curve), or None without a seabed."""
    bed = _scenario(ds).get("environment", {}).get("seabed")
    if not bed:
        return None
    if isinstance(bed["depth"], list):
        return np.interp(x, bed["x"], bed["depth"])
    return np.full(np.shape(x), float(bed["depth"]))


def _plan_view(ds, end: End) -> Figure:
    """The tracks of the tow point and of the lower end (X up, Y to starboard), joined every
    eighth of the run."""
    t = ds["time"].values
    ship, body = ds["tow_point_position"].values, ds["body_position"].values
    fig = Figure(figsize=(6.5, 6))
    ax = fig.add_subplot()
    ax.plot(ship[:, 1], ship[:, 0], label="ship's tow point")
    if end.moves:
        ax.plot(body[:, 1], body[:, 0], label=end.noun)
    else:
        ax.plot(body[0, 1], body[0, 0], "kx", ms=9, label=end.noun)
    every = max(1, len(t) // 8)
    for i in range(0, len(t), every):
        ax.plot([ship[i, 1], body[i, 1]], [ship[i, 0], body[i, 0]], color="0.7", lw=0.6)
    ax.plot([], [], color="0.7", lw=0.6, label=f"tow point to {end.noun}")
    ax.set_xlabel(PLAN_Y.label)
    ax.set_ylabel(PLAN_X.label)
    ax.set_aspect("equal", adjustable="datalim")
    _finish(ax)
    return fig


def _time_histories(ds, end: End) -> Figure:
    """Stacked panels against time: the lower end's depth (if it moves), a rigid body's roll
    and pitch, the end-force tensions [kN]."""
    t = ds["time"].values
    panels = ["depth"] * end.moves + ["attitude"] * end.has_attitude + ["tension"]
    fig = Figure(figsize=(8, 2.2 + 2.0 * len(panels)))
    axes = fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0]
    for ax, panel in zip(axes, panels, strict=True):
        if panel == "depth":
            ax.plot(t, ds["body_depth"].values, label=end.noun)
            bed = _seabed_under(ds, ds["body_position"].values[:, 0])
            if bed is not None:
                ax.plot(t, bed, color="0.4", ls="--", label=f"seabed under the {end.noun}")
            ax.set_ylabel(Quantity(f"{end.noun} depth", "m").label)
            ax.invert_yaxis()
        elif panel == "attitude":
            for i, name in enumerate(("roll", "pitch")):
                ax.plot(t, ds["body_euler"].values[:, i], label=name)
            ax.set_ylabel(Quantity("body angle", "deg").label)
        else:
            q = tension("")
            ax.plot(t, q.of(ds["tension_tow_point"].values), label="at the tow point")
            ax.plot(t, q.of(ds["tension_body"].values), label=f"at the {end.noun}")
            ax.set_ylabel(Quantity("end-force tension", q.unit).label)
        ax.ticklabel_format(axis="y", useOffset=False)  # 112.41 m, not +1.124e2 and 0.01
        _finish(ax, legend=panel != "depth" or len(ax.lines) > 1)
    axes[-1].set_xlabel(TIME.label)
    return fig


def _yaw(ds, end: End) -> Figure | None:
    """A rigid body's yaw and the ship's course over ground, wrapped to (-180, 180] deg; None
    when there is neither (no rigid body and the tow point at rest)."""
    t = ds["time"].values
    velocity = ds["tow_point_velocity"].values
    lines = [(ds["body_euler"].values[:, 2], "-", "body yaw")] if end.has_attitude else []
    speed = np.hypot(velocity[:, 0], velocity[:, 1])
    if speed.max() > 1e-6:
        course = np.degrees(np.arctan2(velocity[:, 1], velocity[:, 0]))
        lines.append((np.where(speed > 1e-3 * speed.max(), course, np.nan), "--", "ship's course"))
    if not lines:
        return None
    fig = Figure(figsize=(7, 4))
    ax = fig.add_subplot()
    for angle, style, label in lines:
        ax.plot(t, _wrapped(angle), style, label=label)
    ax.set_xlabel(TIME.label)
    ax.set_ylabel(COURSE.label)
    ax.set_ylim(-185, 185)
    ax.set_yticks(np.arange(-180, 181, 60))
    _finish(ax)
    return fig


def _snapshots(ds, end: End) -> Figure:
    """The cable's shape at six times, relative to the tow point, with the seabed."""
    t = ds["time"].values
    nodes = ds["node_position"].values
    fig = Figure(figsize=(7, 5))
    ax = fig.add_subplot()
    for i in np.linspace(0, len(t) - 1, min(6, len(t))).astype(int):
        rel = nodes[i] - nodes[i, 0]
        ax.plot(np.hypot(rel[:, 0], rel[:, 1]), rel[:, 2], ".-", label=f"t = {t[i]:.0f} s")
    bed = _seabed_under(ds, nodes[-1, :, 0])
    if bed is not None and np.ptp(bed) == 0:
        ax.axhline(bed[0] - nodes[-1, 0, 2], color="k", ls="--", label="seabed")
    elif bed is not None:  # a bathymetry profile, under the last snapshot's nodes
        rel = nodes[-1] - nodes[-1, 0]
        ax.plot(np.hypot(rel[:, 0], rel[:, 1]), bed - nodes[-1, 0, 2], "k--", label="seabed")
    ax.set_xlabel(Quantity("horizontal distance from the tow point", "m").label)
    ax.set_ylabel(Quantity("depth below the tow point", "m").label)
    ax.invert_yaxis()
    _finish(ax)
    return fig


def _winch(ds, end: End) -> Figure:
    """The cable's length and payout rate against time, with the lower end's depth."""
    t, length = ds["time"].values, ds["cable_length"].values
    fig = Figure(figsize=(8, 7))
    axes = fig.subplots(2 + end.moves, 1, sharex=True)
    axes[0].plot(t, length)
    axes[0].set_ylabel(Quantity("cable length", "m").label)
    axes[1].plot(t, np.gradient(length, t))
    axes[1].set_ylabel(Quantity("payout rate", "m/s").label)
    if end.moves:
        axes[2].plot(t, ds["body_depth"].values)
        axes[2].set_ylabel(Quantity(f"{end.noun} depth", "m").label)
        axes[2].invert_yaxis()
    axes[-1].set_xlabel(TIME.label)
    for ax in axes:
        _finish(ax)
    return fig


def _spectra(ds, end: End) -> Figure:
    """Power spectral densities (Welch, one-sided, per rad/s) after the wave build-up of the
    tow point's heave, the lower end's heave (if it moves) and the tow-point tension."""
    from scipy.signal import welch

    t = ds["time"].values
    after = t >= float(ds.attrs["statistics_start"])
    dt = float(np.median(np.diff(t)))
    series = [("tow point heave", ds["tow_point_position"].values[after, 2], "m$^2$ s/rad")]
    if end.moves:
        series.append((f"{end.noun} heave", ds["body_depth"].values[after], "m$^2$ s/rad"))
    pull = tension("").of(ds["tension_tow_point"].values[after])
    series.append(("tow-point tension", pull, "kN$^2$ s/rad"))
    fig = Figure(figsize=(8, 2.2 + 2.0 * len(series)))
    axes = fig.subplots(len(series), 1, sharex=True)
    kept = int(np.count_nonzero(after))
    n = min(kept, max(64, kept // 8))  # 8 segments
    for ax, (name, x, unit) in zip(axes, series, strict=True):
        f, pxx = welch(x - np.mean(x), fs=1 / dt, nperseg=n)
        ax.plot(2 * np.pi * f, pxx / (2 * np.pi))
        ax.set_ylabel(f"{name} PSD\n[{unit}]")
        _finish(ax)
    axes[-1].set_xlabel(Quantity("encounter frequency", "rad/s").label)
    axes[-1].set_xlim(0, min(np.pi / dt, 3.0))
    return fig


def run_figures(run) -> dict[str, Figure]:
    """The figures of a run (a SimulationResult or its saved Dataset), by file stem:
    plan_view, time_histories, yaw (a rigid body's yaw and the ship's course), cable_snapshots;
    winch when the cable's length changed, spectra after a sea's build-up."""
    ds = _dataset(run)
    end = _run_end(ds)
    state, note = _run_state(ds), _input(ds.attrs.get("scenario_name", ""))
    figures = {
        "plan_view": ("plan view", _plan_view(ds, end)),
        "time_histories": ("time histories", _time_histories(ds, end)),
        "yaw": ("", _yaw(ds, end)),  # titled by what it draws
        "cable_snapshots": ("cable shape snapshots", _snapshots(ds, end)),
    }
    if "cable_length" in ds and np.ptp(ds["cable_length"].values) > 0:  # a winch ran
        figures["winch"] = ("winch", _winch(ds, end))
    if "statistics_start" in ds.attrs and _scenario(ds).get("ship"):
        start = float(ds.attrs["statistics_start"])
        figures["spectra"] = (f"spectra after t = {start:.0f} s", _spectra(ds, end))
    out = {}
    for name, (subject, fig) in figures.items():
        if fig is not None:
            drawn = " and ".join(str(h.get_label()) for h in fig.axes[0].lines)
            _title(fig, subject or drawn, state, note)
            out[name] = fig
    return out


def plot_run(run, folder: str | Path) -> list[Path]:
    """`run_figures` saved into `folder` as <name>.png."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    return [_save(fig, folder / f"{name}.png") for name, fig in run_figures(run).items()]


def plan_figures(plan, replay, flown, folder: str | Path) -> list[Path]:
    """An optimal plan's figures into `folder`: its controls (ship speed and turn rate, the
    winch's length when it pays out) and its body depth and tow-point tension against the
    plan flown from its controls (`ocp.fly`), then the run figures of the plan itself
    (`replay`, the plan as a run on its own grid, docs/model.md §10.6)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    winch = np.ptp(plan.cable_length) > 0
    fig = Figure(figsize=(8, 7.5 if winch else 6))
    axes = fig.subplots(3 + winch, 1, sharex=True)
    speed, rate = Quantity("ship speed", "kn", 1 / KNOT), Quantity("turn rate", "deg/s")
    axes[0].plot(plan.time, speed.of(plan.speed), "o-", ms=2, label="plan")
    axes[0].set_ylabel(speed.label)
    axes[1].plot(plan.time, np.degrees(plan.turn_rate), "o-", ms=2)
    axes[1].set_ylabel(rate.label)
    axes[2].plot(plan.time, plan.body_depth, "o-", ms=2, label="plan")
    axes[2].plot(flown.time, flown.body_depth, label="flown from its controls")
    axes[2].set_ylabel(Quantity("body depth", "m").label)
    axes[2].invert_yaxis()
    if winch:
        axes[3].plot(plan.time, plan.cable_length, "o-", ms=2)
        axes[3].set_ylabel(Quantity("top section length", "m").label)
    axes[-1].set_xlabel(TIME.label)
    for ax in axes:
        _finish(ax)
    state = f"optimum T = {plan.final_time:.1f} s, {len(plan.time) - 1} intervals"
    _title(fig, "optimal plan: controls and body depth", state)
    pull = tension("at the tow point")
    other = Figure(figsize=(8, 4))
    ax = other.subplots()
    ax.plot(plan.time, pull.of(plan.tension_tow_point), "o-", ms=2, label="plan")
    ax.plot(flown.time, pull.of(flown.tension_tow_point), label="flown from its controls")
    ax.set(xlabel=TIME.label, ylabel=pull.label)
    _finish(ax)
    _title(other, "optimal plan: tension at the tow point", state)
    paths = [_save(fig, folder / "plan_controls.png"), _save(other, folder / "plan_tension.png")]
    return paths + plot_run(replay, folder)


# --- sweeps ----------------------------------------------------------------------------------

PARAMETERS = {
    "tow.speed_knots": Quantity("tow speed", "kn"),
    "tow.heading_deg": Quantity("initial heading", "deg"),
    "tow.radius": Quantity("turn radius", "m"),
    "tow.angle_deg": Quantity("turn angle", "deg"),
    "tow.turn_start": Quantity("straight run before the turn", "s"),
    "turn.radius": Quantity("steady-turn radius", "m"),
    "environment.current": Quantity("current", "m/s"),
    "environment.water_density": Quantity("water density", "kg/m$^3$"),
    "environment.current_profile.scale": Quantity("current-profile factor", "-"),
    "environment.current_profile.rotation_deg": Quantity("current-profile rotation", "deg"),
    "environment.seabed.depth": Quantity("seabed depth", "m"),
    "environment.waves.hs": Quantity("significant wave height", "m"),
    "environment.waves.tp": Quantity("peak period", "s"),
    "environment.waves.height": Quantity("wave height", "m"),
    "environment.waves.period": Quantity("wave period", "s"),
    "environment.waves.direction_deg": Quantity("wave direction (180: head seas)", "deg"),
    "cable.sections.*.length": Quantity("{section} section length", "m"),
    "cable.sections.*.diameter": Quantity("{section} section diameter", "m"),
    "cable.sections.*.mass_per_length": Quantity("{section} section mass per length", "kg/m"),
    "cable.sections.*.axial_stiffness": Quantity("{section} section EA", "MN", 1e-6),
    "cable.sections.*.breaking_load": Quantity("{section} section breaking load", "kN", 1e-3),
    "cable.sections.*.drag.scale": Quantity("{section} section drag scale D0", "-"),
    "body.mass": Quantity("body mass", "kg"),
    "body.volume": Quantity("body volume", "m$^3$"),
    "body.drag_area": Quantity("body drag area CdA", "m$^2$"),
    "body.lift_area": Quantity("body lift area CLA", "m$^2$"),
    "winch.target_tension": Quantity("winch target tension", "kN", 1e-3),
    "simulation.dt": Quantity("time step", "s"),
    "simulation.duration": Quantity("simulated time", "s"),
}
"""Human names and units of the commonly swept scenario paths ('*': a section's index)."""


def _models(annotation) -> list:
    """The pydantic models inside a type annotation (through unions, lists, Annotated)."""
    from pydantic import BaseModel

    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [m for arg in typing.get_args(annotation) for m in _models(arg)]


def _schema_description(path: str, scenario: dict) -> str:
    """The scenario schema's description of the field at dotted `path` ('' if none): the
    union member each step takes is the one `scenario`'s data selects by its type or law."""
    from .scenario import Scenario

    models, node = [Scenario], scenario
    keys = path.split(".")
    for i, key in enumerate(keys):
        if key.isdigit():  # an item of a list
            node = node[int(key)] if isinstance(node, list) and int(key) < len(node) else {}
            continue
        model = _member(models, node)
        if model is None or key not in model.model_fields:
            return ""
        field = model.model_fields[key]
        if i == len(keys) - 1:
            from .reference import description

            return description(model, key)
        models = _models(field.annotation)
        node = node.get(key, {}) if isinstance(node, dict) else {}
    return ""


def _member(models: list, node):
    """The model of a union's `models` that the data `node` is: the only one, or the one
    whose `type` or `law` it names; None if none is."""
    if len(models) == 1:
        return models[0]
    if not isinstance(node, dict):
        return None
    for model in models:
        for tag in ("type", "law"):
            field = model.model_fields.get(tag)
            if field and node.get(tag) in typing.get_args(field.annotation):
                return model
    return None


def parameter_quantity(path: str, scenario: dict | None = None) -> Quantity:
    """The human name and unit of a swept scenario path (a sweep axis), e.g.
    'cable.sections.0.length' -> 'bare section length [m]' (the section's own name from the
    `scenario` data): PARAMETERS, else the schema's description of the field, else the path's
    words (units from a _deg / _knots suffix, otherwise the scenario's SI unit)."""
    scenario = scenario or {}
    keys = path.split(".")
    owner = ""
    if keys[:2] == ["cable", "sections"] and len(keys) > 3 and keys[2].isdigit():
        sections = scenario.get("cable", {}).get("sections", [])
        k = int(keys[2])
        name = sections[k].get("name", "") if k < len(sections) else ""
        owner = name if name and name != "section" else f"section {k}"
        keys[2] = "*"
    known = PARAMETERS.get(".".join(keys))
    if known is not None:
        return Quantity(known.name.format(section=owner), known.unit, known.scale)
    prefix = f"{owner} section " if owner else "body " if keys[0] == "body" else ""
    described = re.match(r"\s*([^\[\n]+?)\s*\[([^\]]+)\]", _schema_description(path, scenario))
    if described:
        name = described.group(1)
        name = name if name[1:2].isupper() else name[:1].lower() + name[1:]
        return Quantity(name if prefix.strip() in name else prefix + name, described.group(2))
    words = [k for k in keys if k not in ("*", "cable", "sections", "environment")]
    last = words[-1] if words else path
    unit = "deg" if last.endswith("_deg") else "kn" if last.endswith("_knots") else "SI"
    last = last.removesuffix("_deg").removesuffix("_knots")
    return Quantity(prefix + " ".join([*words[:-1], last]).replace("_", " "), unit)


OUTPUTS = {
    "body_depth": Quantity("{end} depth", "m"),
    "layback": Quantity("layback, astern along the ship's heading", "m"),
    "tension_tow_point": tension("at the tow point"),
    "tension_body": tension("at the {end}"),
    "tow_point_declination_deg": Quantity("cable's declination at the tow point", "deg"),
    "tow_point_azimuth_deg": Quantity("cable's azimuth at the tow point (180: astern)", "deg"),
    "max_utilization": Quantity("peak tension / breaking load", "%", 100.0),
    "roll_deg": Quantity("body roll", "deg"),
    "pitch_deg": Quantity("body pitch", "deg"),
    "yaw_deg": Quantity("body yaw", "deg"),
    "body_speed_through_water": Quantity("{end} speed through the water", "m/s"),
    "body_turning_radius": Quantity("{end}'s turning radius", "m"),
}
"""Human names and drawn units of a sweep's outputs ('{end}': body, anchor, cable end)."""
STATISTICS = {"max": "max", "min": "min", "final": "final", "mean": "mean", "std": "std of"}


def output_quantity(name: str, end: End = End("")) -> Quantity:
    """The human name and unit of a sweep output: 'tension_tow_point' -> 'tension at the tow
    point [kN]', 'max:body_depth' -> 'max body depth [m]', 'at:300:body_depth' -> 'body depth
    at t = 300 s [m]'."""
    parts = name.split(":")
    base = OUTPUTS.get(parts[-1], Quantity(parts[-1].replace("_", " "), "SI"))
    base = Quantity(base.name.format(end=end.noun), base.unit, base.scale)
    if len(parts) == 3:
        return Quantity(f"{base.name} at t = {parts[1]} s", base.unit, base.scale)
    if len(parts) == 2:
        return Quantity(f"{STATISTICS.get(parts[0], parts[0])} {base.name}", base.unit, base.scale)
    return base


def _direction(d: np.ndarray) -> str:
    """A unit vector in words: '+X', '-Y', or its components."""
    for i, axis in enumerate("XYZ"):
        if abs(abs(d[i]) - 1.0) < 1e-9:
            return f"{'+' if d[i] > 0 else '-'}{axis}"
    return "(" + ", ".join(f"{c:.2f}" for c in d) + ")"


def _sweep_axis(ds, dim: str, base: dict) -> tuple[Quantity, np.ndarray, list[str] | None]:
    """(quantity, drawn values, tick labels or None) of a sweep dimension. Vector values
    (a current) along one direction are drawn as their component along it; others one case
    after the other, the vectors as tick labels."""
    q = parameter_quantity(dim, base)
    coord = ds[dim]
    if "values" not in coord.attrs:
        return q, q.of(coord.values), None
    vectors = np.asarray(json.loads(coord.attrs["values"]), float)
    biggest = vectors[np.argmax(np.linalg.norm(vectors, axis=1))]
    if np.linalg.norm(biggest) > 0:
        d = biggest / np.linalg.norm(biggest)
        along = vectors @ d
        if np.allclose(vectors, np.outer(along, d)):
            return Quantity(f"{q.name} towards {_direction(d)}", q.unit, q.scale), q.of(along), None
    ticks = ["(" + ", ".join(f"{c * q.scale:g}" for c in v) + ")" for v in vectors]
    return q, np.arange(len(vectors)), ticks


def _sweep_state(ds, base: dict) -> str:
    """What a sweep's cases computed, with what it held fixed: 'steady straight tows at
    10.0 kn; 460 m cable, rigid body'."""
    spec = json.loads(ds.attrs.get("sweep", "{}"))
    swept = list(ds["status"].dims)
    compute = ds.attrs.get("compute", spec.get("compute", "steady"))
    if compute == "steady-turn":
        turn = spec.get("turn", {})
        how = f"steady {turn.get('direction', 'starboard')} turns"
        if "turn.radius" not in swept and "radius" in turn:
            how += f" of radius {turn['radius']:g} m"
    elif compute == "simulation":
        duration = spec.get("simulation", {}).get("duration")
        duration = duration or base.get("simulation", {}).get("duration", 600.0)
        how = "runs" if "simulation.duration" in swept else f"runs of {duration:g} s"
    else:
        how = "steady straight tows"
    speed = base.get("tow", {}).get("speed_knots")
    if speed is not None and "tow.speed_knots" not in swept:
        how += f" at {speed:.1f} kn"
    what = []
    if not any(re.fullmatch(r"cable\.sections\.\d+\.length", d) for d in swept):
        sections = base.get("cable", {}).get("sections", [])
        if sections:
            what.append(f"{_metres(sum(s['length'] for s in sections))} m cable")
    what.append(End(base.get("body", {}).get("type", "")).title)
    return f"{how}; {', '.join(what)}"


def envelope_figures(ds) -> dict[str, Figure]:
    """Envelope figures of a sweep, by file stem (envelope_<output>): each output against the
    first sweep dimension, one line per value of the second (further ones at their first
    value); the sweep file's limits shaded; failed cases left out of the lines, marked x."""
    base = json.loads(ds.attrs.get("base_scenario", "{}"))
    end = End(base.get("body", {}).get("type", ""))
    dims = list(ds["status"].dims)
    xq, x, ticks = _sweep_axis(ds, dims[0], base)
    groups: list[dict] = [{}]
    labels: list[str | None] = [None]
    if len(dims) > 1:  # one line per value of the second dimension
        gq, gx, gticks = _sweep_axis(ds, dims[1], base)
        groups = [{dims[1]: v} for v in ds[dims[1]].values]
        labels = [f"{gq.name} = {v} {gq.unit}" for v in gticks or [f"{v:g}" for v in gx]]
    limits = {
        "tension": ds.attrs.get("max_tension_limit", 0.0),
        "depth": ds.attrs.get("max_depth_limit", 0.0),
    }
    state, note = _sweep_state(ds, base), f"sweep: {ds.attrs.get('name', 'sweep')}"
    figures = {}
    for name in (v for v in ds.data_vars if ds[v].dtype.kind in "fiu"):  # not status, error
        if not np.any(np.isfinite(ds[name].values)):  # nothing to draw (no breaking load)
            continue
        q = output_quantity(name, end)
        fig = Figure(figsize=(7.5, 4.8))
        ax = fig.add_subplot()
        values = q.of(ds[name].values)
        failed: str | None = "failed case"  # the legend entry, once
        for sel, label in zip(groups, labels, strict=True):
            line, status = ds[name].sel(sel), ds["status"].sel(sel)
            rest = {d: 0 for d in line.dims if d != dims[0]}
            line, status = q.of(line.isel(rest).values), status.isel(rest).values
            (h,) = ax.plot(x, line, ".-", label=label)
            bad = status != "ok"
            if bad.any():
                low = np.full(bad.sum(), np.nanmin(values))
                ax.plot(x[bad], low, "x", color=h.get_color(), label=failed)
                failed = None
        stat = name.split(":")[0] if ":" in name else ""
        kind = next((k for k in limits if k in name), None)
        if kind and limits[kind] and stat != "std":
            limit = limits[kind] * q.scale
            ax.axhspan(
                limit,
                max(limit, np.nanmax(values)) * 1.05,
                color="red",
                alpha=0.15,
                label=f"above the {kind} limit, {limit:g} {q.unit}",
            )
        if ticks:
            ax.set_xticks(x, ticks)
        ax.set_xlabel(xq.label)
        ax.set_ylabel(q.label)
        if "depth" in name:
            ax.invert_yaxis()
        _finish(ax)
        _title(fig, f"{q.name} against {xq.name}", state, note)
        figures[f"envelope_{name.replace(':', '_')}"] = fig
    return figures


def plot_envelope(ds, folder: str | Path) -> list[Path]:
    """`envelope_figures` of a sweep saved into `folder` as <name>.png."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    return [_save(fig, folder / f"{name}.png") for name, fig in envelope_figures(ds).items()]
