"""The ship's tow point as a prescribed moving boundary (docs/model.md §5).

Every path is a CasADi Function t [s] -> (x [m], v [m/s], a [m/s^2]), global frame, built from
closed-form expressions (so it can be differentiated, and exported as C). Analytic paths
(`straight`, `turn`, `uturn`, `legs`) are a chain of straight runs and circular arcs, with a
speed profile U(t) whose changes are ramped by the C2 polynomial 6x^5 - 15x^4 + 10x^3;
position and velocity are continuous everywhere, and acceleration too except for the
centripetal step U^2/R where a straight run meets an arc. A recorded `track` (CSV of time,
X, Y[, Z]) is fitted with a quintic B-spline, so x, v, a are continuous.
"""

import math
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from . import waves
from .errors import InputError, ScenarioError
from .evaluation import evaluate_samples
from .frames import KNOT


@dataclass(frozen=True)
class ShipMotion:
    """The wave-frequency part of a tow path (docs/model.md §5.5): the wave components (None
    for a measured record), the tow point's complex response per unit amplitude [3, n, ship
    axes], the build-up time [s] and the findings worth a warning."""

    components: "waves.Components | None"
    response: np.ndarray | None
    ramp_time: float
    warnings: tuple[str, ...]
    heading: float = 0.0  # [rad] of the ship's axes

    def harmonics(self, velocity) -> tuple[np.ndarray, np.ndarray]:
        """(encounter frequencies [n, rad/s], complex tow-point displacements [n, 3, m,
        global]) of the wave motion met on a straight course at `velocity` [m/s]: each
        component's phase at the moving RAO origin advances at omega - k n.V (docs/model.md
        §5.5); the displacements' phases are left out (they do not change a variance)."""
        comps = self.components
        assert comps is not None and self.response is not None
        c, s = math.cos(self.heading), math.sin(self.heading)
        to_global = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        n = np.column_stack([np.cos(comps.direction), np.sin(comps.direction)])
        omega = comps.omega - comps.wavenumber * (n @ np.asarray(velocity, float)[:2])
        return omega, (to_global @ (self.response * comps.amplitude)).T


@dataclass(frozen=True)
class Leg:
    """A straight run (`radius` = 0) of `length` [m], or an arc of `radius` [m] through
    `angle` [rad] to starboard (`turn` = +1) or port (-1); `speed` [m/s] is the speed the
    ship ramps to on entering the leg (None: keep the current speed)."""

    length: float
    radius: float = 0.0
    turn: int = 1
    speed: float | None = None


class TowPath:
    """A tow path: `function(t) -> (x, v, a)`, plus its numeric evaluation `state(t)`.
    `end_time` [s]: where a recorded path ends (runs may not go beyond it; the path's
    function would extrapolate); None for analytic paths, defined for all t >= 0."""

    def __init__(self, function: ca.Function, description: str, end_time: float | None = None):
        self.function = function
        self.description = description
        self.end_time = end_time
        self.ship_motion: ShipMotion | None = None  # the wave-frequency part, if any

    def state(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(position [m], velocity [m/s], acceleration [m/s^2]) at time t [s]."""
        x, v, a = self.function(t)
        return (np.array(x).ravel(), np.array(v).ravel(), np.array(a).ravel())

    def sample(self, times) -> np.ndarray:
        """Positions [len(times), 3] at the given times [s]."""
        return states_at(self.function, times)[:, :3]


def states_at(function: ca.Function, times) -> np.ndarray:
    """A tow path's function (or its compiled twin) at many times [s]: [len(times), 9],
    each row the position, velocity and acceleration (`evaluation.evaluate_samples`)."""
    times = np.asarray(times, float).reshape(-1, 1)
    return np.hstack(evaluate_samples(function, len(times), [times]))


def _from_position(x_of_t, t, name, description) -> TowPath:
    v = ca.jacobian(x_of_t, t)
    a = ca.jacobian(v, t)
    return TowPath(ca.Function(name, [t], [x_of_t, v, a], ["t"], ["x", "v", "a"]), description)


def _ramp_integral(x):
    """Integral from 0 to x of the C2 smoothstep (0 for x <= 0, x - 1/2 for x >= 1)."""
    return ca.if_else(x <= 0, 0, ca.if_else(x >= 1, x - 0.5, x**4 * (2.5 - 3 * x + x**2)))


def _smoothstep_np(x):
    x = np.clip(np.asarray(x, float), 0.0, 1.0)
    return x**3 * (10 - 15 * x + 6 * x**2)


def _ramp_integral_np(x):
    x = np.asarray(x, float)
    inside = x**4 * (2.5 - 3 * x + x**2)
    return np.where(x <= 0, 0.0, np.where(x >= 1, x - 0.5, inside))


def legs_path(
    legs: list[Leg],
    speed: float,
    heading: float,
    ramp_time: float,
    origin=(0.0, 0.0, 0.0),
    speed_changes: tuple[tuple[float, float], ...] = (),
) -> TowPath:
    """The tow point running the legs in order from `origin` at initial `speed` [m/s] and
    `heading` [rad from X towards Y]; the last leg is extended straight for ever.
    speed_changes: (time [s], speed [m/s]) ramps at given times, e.g. a stop and restart."""
    if ramp_time <= 0:
        raise ValueError("ramp_time must be > 0")
    # geometry by arc length s: start point and heading of each leg
    starts, psis, s_starts = [np.asarray(origin, float)[:2]], [heading], [0.0]
    for leg in legs:
        p, psi = starts[-1], psis[-1]
        if leg.radius == 0:
            end, psi_end = p + leg.length * np.array([math.cos(psi), math.sin(psi)]), psi
        else:
            n = np.array([-math.sin(psi), math.cos(psi)])
            centre = p + leg.turn * leg.radius * n
            psi_end = psi + leg.turn * leg.length / leg.radius
            end = centre - leg.turn * leg.radius * np.array([-math.sin(psi_end), math.cos(psi_end)])
        starts.append(end)
        psis.append(psi_end)
        s_starts.append(s_starts[-1] + leg.length)

    # speed profile U(t) = speed + sum du S((t - t0)/ramp_time): timed changes as given,
    # leg changes starting when the ship enters the leg (found by root finding on s(t))
    ramps = [(t0, 0.0) for t0, _ in speed_changes]  # (start time, speed change)
    level = speed
    for k, (t0, target) in enumerate(sorted(speed_changes)):
        ramps[k] = (t0, target - level)
        level = target

    def distance(t):
        return speed * t + sum(
            du * ramp_time * _ramp_integral_np((t - t0) / ramp_time) for t0, du in ramps
        )

    def speed_at(t):
        return speed + sum(du * _smoothstep_np((t - t0) / ramp_time) for t0, du in ramps)

    for leg, s0 in zip(legs, s_starts[:-1], strict=True):
        if leg.speed is None:
            continue
        if speed + sum(du for _, du in ramps) <= 0:
            break  # the ship stops for good before reaching this leg
        hi = max([r[0] + ramp_time for r in ramps] + [1.0])
        while distance(hi) < s0:
            hi *= 2
        from scipy.optimize import brentq  # only here: scipy takes ~1 s to import

        t0 = 0.0 if s0 == 0 else brentq(lambda t, s0=s0: distance(t) - s0, 0.0, hi, xtol=1e-12)
        du = leg.speed - speed_at(t0 + ramp_time)  # relative to where the ramps were heading
        if du != 0:
            ramps.append((t0, du))

    t = ca.SX.sym("t")
    s = speed * t + sum(du * ramp_time * _ramp_integral((t - t0) / ramp_time) for t0, du in ramps)
    pieces = []
    for leg, p, psi, s0 in zip(legs, starts, psis, s_starts, strict=False):
        ds = s - s0
        if leg.radius == 0:
            xy = ca.vertcat(p[0] + ds * math.cos(psi), p[1] + ds * math.sin(psi))
        else:
            n = np.array([-math.sin(psi), math.cos(psi)])
            c = p + leg.turn * leg.radius * n
            ang = psi + leg.turn * ds / leg.radius
            xy = ca.vertcat(
                c[0] + leg.turn * leg.radius * ca.sin(ang),
                c[1] - leg.turn * leg.radius * ca.cos(ang),
            )
        pieces.append(xy)
    p, psi = starts[-1], psis[-1]
    ds = s - s_starts[-1]
    xy = ca.vertcat(p[0] + ds * math.cos(psi), p[1] + ds * math.sin(psi))
    for piece, s_end in zip(reversed(pieces), reversed(s_starts[1:]), strict=True):
        xy = ca.if_else(s < s_end, piece, xy)
    x = ca.vertcat(xy, origin[2])
    return _from_position(x, t, "tow_path", f"{len(legs)} legs from {speed / KNOT:.2f} kn")


def fixed_path(position) -> TowPath:
    t = ca.SX.sym("t")
    x = ca.DM(np.asarray(position, float)) + 0 * t
    return _from_position(x, t, "tow_path", "fixed tow point")


def read_track(path: Path) -> np.ndarray:
    """A recorded track: CSV with columns time [s], x [m], y [m] and optionally z [m]
    (a header row is allowed). Returns [n, 4] with z = 0 when absent."""
    rows = waves.csv_rows(path, "track")
    if rows and not _is_number(rows[0][0]):
        rows = rows[1:]
    data = []
    for i, row in enumerate(rows, start=1):
        if len(row) not in (3, 4) or not all(_is_number(c) for c in row):
            raise ScenarioError(
                f"{path}: row {i} = {row!r}: need 3 or 4 numbers "
                "(time [s], x [m], y [m], optional z [m])"
            )
        vals = [float(c) for c in row] + ([0.0] if len(row) == 3 else [])
        if not all(math.isfinite(v) for v in vals):
            raise ScenarioError(f"{path}: row {i} = {row!r}: NaN or infinite value")
        data.append(vals)
    if len(data) < 6:
        raise ScenarioError(f"{path}: {len(data)} track points; at least 6 are needed")
    arr = np.array(data)
    bad = np.nonzero(np.diff(arr[:, 0]) <= 0)[0]
    if bad.size:
        raise ScenarioError(
            f"{path}: time must increase strictly; row {bad[0] + 2} has "
            f"t = {arr[bad[0] + 1, 0]} after t = {arr[bad[0], 0]}"
        )
    return arr


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def track_path(data: np.ndarray) -> TowPath:
    """Smooth interpolation of a recorded track (time, x, y, z) by quintic B-splines; the
    path starts at t = 0 at the first point and ends at the last (`end_time`): runs past it
    are refused, never extrapolated."""
    t = ca.SX.sym("t")
    times = data[:, 0] - data[0, 0]
    x = quintic_spline(times, data[:, 1:], "track")(t)
    path = _from_position(x, t, "tow_path", f"recorded track of {len(data)} points")
    path.end_time = float(times[-1])
    return path


def quintic_spline(times, values, name: str):
    """t -> the columns of values [n, m] at t, each a quintic B-spline through the samples
    at `times` [s] (so its first four derivatives are continuous). Three samples extended
    straight on past each end keep it defined there: a B-spline is zero outside its knots,
    and a run's last step can end a rounding error past a record's last time."""
    times, values = np.asarray(times, float), np.asarray(values, float)
    ahead = np.arange(1, 4)[:, None]
    step = (times[1] - times[0], times[-1] - times[-2])
    slope = ((values[1] - values[0]) / step[0], (values[-1] - values[-2]) / step[1])
    times = np.concatenate(
        [times[0] - step[0] * ahead[::-1, 0], times, times[-1] + step[1] * ahead[:, 0]]
    )
    values = np.vstack(
        [
            values[0] - step[0] * ahead[::-1] * slope[0],
            values,
            values[-1] + step[1] * ahead * slope[1],
        ]
    )
    splines = [
        ca.interpolant(f"{name}_{i}", "bspline", [list(times)], list(col), {"degree": [5]})
        for i, col in enumerate(values.T)
    ]
    return lambda t: ca.vertcat(*(s(t) for s in splines))


def sampled_path(times, states) -> TowPath:
    """A tow path through given states (x, v, a) [n, 9] at `times` [s], each component
    interpolated linearly: exact at the samples (for replaying a computed trajectory on its
    own grid), not differentiable between them."""
    t = ca.SX.sym("t")
    grid = [list(np.asarray(times, float))]
    parts = [
        ca.interpolant(f"tow_{i}", "linear", grid, list(np.asarray(states)[:, i]))(t)
        for i in range(9)
    ]
    x, v, a = ca.vertcat(*parts[:3]), ca.vertcat(*parts[3:6]), ca.vertcat(*parts[6:])
    f = ca.Function("tow_path", [t], [x, v, a], ["t"], ["x", "v", "a"])
    return TowPath(f, f"sampled tow point, {len(times)} samples", float(np.max(times)))


def build_tow_path(tow, base_dir: Path | None = None) -> TowPath:
    """The TowPath for a scenario's [tow] table."""
    kind = tow.type
    if kind == "fixed":
        return fixed_path(tow.position)
    if kind == "track":
        return track_path(read_track((base_dir or Path(".")) / tow.file))
    speed = tow.speed_knots * KNOT
    heading = math.radians(tow.heading_deg)
    if kind == "straight":
        legs = []
    elif kind in ("turn", "uturn"):
        angle = math.pi if kind == "uturn" else math.radians(tow.angle_deg)
        turn = 1 if tow.direction == "starboard" else -1
        legs = [Leg(speed * tow.turn_start), Leg(tow.radius * angle, tow.radius, turn)]
    elif kind == "legs":
        legs = []
        for leg in tow.legs:
            u = None if leg.speed_knots is None else leg.speed_knots * KNOT
            if leg.type == "straight":
                legs.append(Leg(leg.length, speed=u))
            else:
                turn = 1 if leg.direction == "starboard" else -1
                length = leg.radius * math.radians(leg.angle_deg)
                legs.append(Leg(length, leg.radius, turn, u))
        changes = tuple((c.time, c.speed_knots * KNOT) for c in tow.speed_changes)
        return legs_path(legs, speed, heading, tow.ramp_time, speed_changes=changes)
    else:
        raise InputError(f"unknown tow type {kind!r}")
    return legs_path(legs, speed, heading, 60.0)


def start_position(scenario) -> np.ndarray:
    """The tow point at t = 0 [m, global] of a scenario's tow: the origin for analytic
    paths, the anchor position of a fixed one, a recorded track's first point."""
    tow = scenario.tow
    if tow.type == "fixed":
        return np.asarray(tow.position, float)
    if tow.type == "track":
        return build_tow_path(tow, Path(scenario.source or ".")).state(0.0)[0]
    return np.zeros(3)


def start_velocity(scenario) -> np.ndarray:
    """The tow point velocity at t = 0 [m/s, global] of a scenario's tow (a recorded
    track: its spline's)."""
    tow = scenario.tow
    if tow.type == "fixed":
        return np.zeros(3)
    if tow.type == "track":
        return build_tow_path(tow, Path(scenario.source or ".")).state(0.0)[1]
    u, psi = tow.speed_knots * KNOT, math.radians(tow.heading_deg)
    return np.array([u * math.cos(psi), u * math.sin(psi), 0.0])


def _ramp(x):
    """The C2 smoothstep 6x^5 - 15x^4 + 10x^3 on [0, 1], 0 before and 1 after."""
    return ca.if_else(x <= 0, 0, ca.if_else(x >= 1, 1, x**3 * (10 - 15 * x + 6 * x**2)))


def with_ship_motion(path: TowPath, displacement, motion: ShipMotion, end_time=None) -> TowPath:
    """The path plus the ship's wave-frequency motion: displacement(t, track_x) [3, global]
    is a CasADi expression, built up over motion.ramp_time by the C2 smoothstep so that the
    path's position, velocity and acceleration at t = 0 are the track's own."""
    t = ca.SX.sym("t")
    track_x = path.function(t)[0]
    x = track_x + _ramp(t / motion.ramp_time) * displacement(t, track_x)
    ends = [e for e in (path.end_time, end_time) if e is not None]
    what = "measured motion" if motion.components is None else "waves"
    out = _from_position(x, t, "tow_path", f"{path.description}, with the ship's {what}")
    out.end_time = min(ends) if ends else None
    out.ship_motion = motion
    return out


def ship_heading(scenario) -> float:
    """The ship's heading at t = 0 [rad, from X towards Y]: its course (a fixed tow: X)."""
    if scenario.tow.type in ("fixed", "track"):
        v = start_velocity(scenario)
        return math.atan2(v[1], v[0])  # 0 (along X) when it does not move
    return math.radians(scenario.tow.heading_deg)


def scenario_tow_path(scenario) -> TowPath:
    """The tow path of a scenario: its [tow] track, plus the ship's wave-frequency motion
    when [environment.waves] or a [ship] motion record is given (docs/model.md §5.5)."""
    base = Path(scenario.source or ".")
    path = build_tow_path(scenario.tow, base)
    ship, sea = scenario.ship, scenario.environment.waves
    if ship is None or (sea is None and ship.motion is None):
        return path
    heading = ship_heading(scenario)
    signs = waves.Z_UP_SIGNS[:3] if ship.axes == "z-up" else np.ones(3)
    lever = np.asarray(ship.tow_point, float) * signs  # towopt ship axes
    notes = []
    if scenario.tow.type in ("turn", "uturn", "legs", "track"):
        notes.append(
            "the ship's wave motion is computed in the axes of its initial heading "
            f"({math.degrees(heading):.0f} deg) with the RAOs of the initial wave direction: "
            "not re-evaluated as the ship turns"
        )
    if ship.motion is not None:
        file = base / ship.motion
        record = waves.read_motion(file, ship.motion_columns, ship.axes, ship.tow_point)
        times = record[:, 0] - record[0, 0]
        offsets = quintic_spline(times, record[:, 1:], "motion")
        c, s = math.cos(heading), math.sin(heading)
        to_global = ca.DM([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

        def recorded(t, _track_x):
            return ca.mtimes(to_global, offsets(t))

        motion = ShipMotion(None, None, ship.ramp_time, tuple(notes), heading)
        return with_ship_motion(path, recorded, motion, end_time=float(times[-1]))
    assert sea is not None and ship.raos is not None
    g = scenario.environment.gravity
    bed = scenario.environment.seabed
    depth = bed.depth if bed is not None and not isinstance(bed.depth, list) else None
    comps = waves.components(sea, heading, depth, g, base)
    table = waves.RaoTable(base / ship.raos, ship.axes, ship.rao_phase, ship.rao_rotation_units)
    relative = np.degrees(heading - comps.direction)  # back to the table's convention
    response = waves.tow_point_response(table(comps.omega, relative), lever)
    notes += _sea_state_notes(sea, table, comps, g)
    motion = ShipMotion(comps, response, ship.ramp_time, tuple(notes), heading)

    def wave_motion(t, track_x):
        return waves.motion_expression(comps, response, heading, lever, t, track_x)

    return with_ship_motion(path, wave_motion, motion)


def _sea_state_notes(sea, table, comps, g) -> list[str]:
    notes = []
    if sea.spectrum in ("jonswap", "pierson-moskowitz"):
        steepness = sea.hs / (g * sea.tp**2 / (2 * math.pi))
        if steepness > 1 / 15:
            notes.append(
                f"sea state Hs {sea.hs:g} m, Tp {sea.tp:g} s: steepness Hs/L_p = "
                f"{steepness:.3f} above 1/15, where waves break (DNV-RP-C205)"
            )
    outside = (comps.omega < table.omega[0]) | (comps.omega > table.omega[-1])
    share = float(np.sum(comps.amplitude[outside] ** 2) / max(np.sum(comps.amplitude**2), 1e-300))
    if share > 0.01:
        notes.append(
            f"{100 * share:.1f} % of the wave variance lies outside the RAO table's "
            f"frequencies {table.omega[0]:.3f}-{table.omega[-1]:.3f} rad/s (end values held)"
        )
    return notes
