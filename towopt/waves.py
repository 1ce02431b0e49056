"""The sea state and the ship's wave-frequency motion at the tow point (docs/model.md §5.5).

A wave spectrum S(omega) [m^2 s/rad] (JONSWAP, Pierson-Moskowitz, a table, or one regular
wave) is cut into components with random phases (and, with a spread, random directions)
drawn from a stated seed. The ship answers each component through its displacement RAOs;
the tow point, at a lever arm from the RAO origin, moves by the translation plus the small
rotation times the lever arm. A measured motion record replaces the spectrum and RAOs.
Everything here is numeric except `motion_expression`, which writes the motion as a
closed-form CasADi expression of time for the tow path.
"""

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from .errors import ScenarioError

DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")
Z_UP_SIGNS = np.array([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])
"""Sign changes from ship axes x forward, y port, z up (OrcaFlex's) to towopt's x forward,
y starboard, z down, per degree of freedom (a rotation about a reversed axis reverses)."""
VARIANCE_KEPT = 0.999
"""The components span the frequencies holding this fraction of the spectrum's variance;
the rest (half below, half above) is left out."""


# --- spectra ----------------------------------------------------------------------------


def _pm_shape(omega, omega_p):
    w = np.maximum(np.asarray(omega, float), 1e-9)
    return w**-5 * np.exp(-1.25 * (omega_p / w) ** 4)


def jonswap(omega, hs: float, tp: float, gamma: float = 3.3) -> np.ndarray:
    """JONSWAP spectrum S(omega) [m^2 s/rad] at omega [rad/s]: the Pierson-Moskowitz shape
    times gamma^r, r = exp(-(omega - omega_p)^2 / (2 sigma^2 omega_p^2)), sigma 0.07 below
    the peak and 0.09 above, scaled so that its area is exactly hs^2 / 16 (DNV-RP-C205's
    factor 1 - 0.287 ln(gamma) approximates this scale to about 1 %). gamma = 1 is
    Pierson-Moskowitz."""
    omega_p = 2 * math.pi / tp
    w = np.asarray(omega, float)
    return hs**2 / 16 * _jonswap_shape(w, omega_p, gamma) / _jonswap_area(omega_p, gamma)


def _jonswap_shape(w, omega_p, gamma):
    sigma = np.where(w <= omega_p, 0.07, 0.09)
    r = np.exp(-((w - omega_p) ** 2) / (2 * sigma**2 * omega_p**2))
    return _pm_shape(w, omega_p) * gamma**r


def _jonswap_area(omega_p, gamma):
    if gamma == 1.0:
        return 1 / (5 * omega_p**4)  # the Pierson-Moskowitz shape integrates in closed form
    # the peak factor differs from 1 only near the peak: integrate it there, finely
    w = np.linspace(0.3 * omega_p, 3.0 * omega_p, 20001)
    extra = np.trapezoid(_jonswap_shape(w, omega_p, gamma) - _pm_shape(w, omega_p), w)
    return 1 / (5 * omega_p**4) + extra


def pierson_moskowitz(omega, hs: float, tp: float) -> np.ndarray:
    """Pierson-Moskowitz spectrum S(omega) [m^2 s/rad] of significant height hs [m] and
    peak period tp [s]: 5/16 hs^2 omega_p^4 omega^-5 exp(-5/4 (omega_p / omega)^4)."""
    return jonswap(omega, hs, tp, 1.0)


def csv_rows(path: Path, what: str) -> list[list[str]]:
    """The non-blank rows of a UTF-8 CSV file, lines starting with '#' skipped; a missing
    or unreadable file is a ScenarioError naming the file and what it was for."""
    try:
        text = path.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise ScenarioError(f"{path}: no such {what} file") from None
    except UnicodeDecodeError:
        raise ScenarioError(f"{path}: {what} file is not UTF-8 text") from None
    lines = [line for line in text.splitlines() if not line.lstrip().startswith("#")]
    return [r for r in csv.reader(lines) if r and any(c.strip() for c in r)]


def read_csv_table(path: Path, what: str) -> tuple[list[str], np.ndarray]:
    """A CSV file of numbers with one header row, lines starting with '#' skipped:
    (column names, rows [n, columns]). Errors name the file, the row and the rule."""
    rows = csv_rows(path, what)
    if not rows:
        raise ScenarioError(f"{path}: the {what} file is empty")
    header = [c.strip() for c in rows[0]]
    data = []
    for i, row in enumerate(rows[1:], start=2):
        try:
            values = [float(c) for c in row]
        except ValueError:
            raise ScenarioError(f"{path}: row {i} = {row!r}: not all numbers") from None
        if len(values) != len(header):
            raise ScenarioError(
                f"{path}: row {i} has {len(values)} values, the header names {len(header)}"
            )
        if not all(math.isfinite(v) for v in values):
            raise ScenarioError(f"{path}: row {i} = {row!r}: NaN or infinite value")
        data.append(values)
    if not data:
        raise ScenarioError(f"{path}: the {what} file has a header and no rows")
    return header, np.array(data)


def _columns(path: Path, header: list[str], names: tuple[str, ...], what: str) -> list[int]:
    missing = [n for n in names if n not in header]
    if missing:
        raise ScenarioError(f"{path}: the {what} file has no column {missing[0]!r} (needs {names})")
    return [header.index(n) for n in names]


class TableSpectrum:
    """A user's spectrum: CSV with columns omega [rad/s] (strictly increasing) and S
    [m^2 s/rad]; linear between rows, zero outside."""

    def __init__(self, path: Path):
        header, data = read_csv_table(path, "spectrum")
        i, j = _columns(path, header, ("omega", "S"), "spectrum")
        self.omega, self.density = data[:, i], data[:, j]
        bad = np.nonzero(np.diff(self.omega) <= 0)[0]
        if len(self.omega) < 2 or bad.size:
            row = (bad[0] + 3) if bad.size else 2
            raise ScenarioError(f"{path}: omega must increase strictly (row {row}), >= 2 rows")
        if np.any(self.density < 0) or np.any(self.omega < 0):
            raise ScenarioError(f"{path}: omega and S must be >= 0")
        if not np.any(self.density > 0):
            raise ScenarioError(f"{path}: S is zero everywhere")

    def __call__(self, omega):
        return np.interp(omega, self.omega, self.density, left=0.0, right=0.0)


# --- components -------------------------------------------------------------------------


@dataclass(frozen=True)
class Components:
    """A wave field as a sum of long-crested components: elevation at global (X, Y)
    eta = sum a cos(omega t - k (X cos mu + Y sin mu) + phase) [m, up]. omega [rad/s],
    amplitude [m], phase [rad], wavenumber k [rad/m], mu [rad]: the direction each
    travels towards, global, from X towards Y."""

    omega: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray
    wavenumber: np.ndarray
    direction: np.ndarray

    @property
    def variance(self) -> float:
        """The ensemble variance of the elevation [m^2]: sum a^2 / 2."""
        return float(np.sum(self.amplitude**2) / 2)

    def elevation(self, t, x=0.0, y=0.0) -> np.ndarray:
        """eta [m, up] at times t [s] and a fixed point (x, y) [m, global]."""
        t = np.asarray(t, float)[..., None]
        k = self.wavenumber
        arg = self.omega * t - k * (x * np.cos(self.direction) + y * np.sin(self.direction))
        return np.sum(self.amplitude * np.cos(arg + self.phase), axis=-1)


def wavenumber(omega, depth: float | None, g: float) -> np.ndarray:
    """k [rad/m] from omega^2 = g k tanh(k depth) (deep water, k = omega^2 / g, when depth
    is None), by Newton from the deep-water value."""
    w = np.asarray(omega, float)
    k = w**2 / g
    if depth is None:
        return k
    k = np.maximum(k, w / math.sqrt(g * depth))  # the shallow-water value bounds it below
    for _ in range(50):
        th = np.tanh(k * depth)
        f = g * k * th - w**2
        df = g * th + g * k * depth * (1 - th**2)
        step = f / df
        k = k - step
        if np.all(np.abs(step) <= 1e-13 * k):
            break
    return k


def spectrum_function(waves, base_dir: Path):
    """S(omega) [m^2 s/rad] of an [environment.waves] table other than a regular wave."""
    if waves.spectrum == "jonswap":
        return lambda w: jonswap(w, waves.hs, waves.tp, waves.gamma)
    if waves.spectrum == "pierson-moskowitz":
        return lambda w: pierson_moskowitz(w, waves.hs, waves.tp)
    return TableSpectrum(base_dir / waves.file)


def frequency_band(spectrum, omega_hint: float) -> tuple[float, float, float]:
    """(omega_lo, omega_hi, variance of the whole spectrum) [rad/s, rad/s, m^2]: the band
    holding VARIANCE_KEPT of the variance, found on a fine grid."""
    if isinstance(spectrum, TableSpectrum):
        w = np.linspace(spectrum.omega[0], spectrum.omega[-1], 200001)
    else:
        w = np.linspace(0.05 * omega_hint, 20 * omega_hint, 400001)
    density = spectrum(w)
    cumulative = np.concatenate([[0.0], np.cumsum(np.diff(w) * (density[1:] + density[:-1]) / 2)])
    total = cumulative[-1]
    lost = (1 - VARIANCE_KEPT) / 2 * total
    lo = float(np.interp(lost, cumulative, w))
    hi = float(np.interp(total - lost, cumulative, w))
    return lo, hi, float(total)


def components(waves, heading: float, depth: float | None, g: float, base_dir: Path) -> Components:
    """The components of an [environment.waves] table for a ship on `heading` [rad, global]
    (docs/model.md §5.5). A regular wave is one component of amplitude height / 2 and phase
    0. A spectrum is cut into `components` bins of equal width over the band holding
    VARIANCE_KEPT of its variance; each bin's component has the bin's exact variance
    (amplitude sqrt(2 int S)), a frequency drawn uniformly inside the bin (so the sum does
    not repeat after 2 pi / d_omega), a uniform random phase and, with a spreading exponent
    s > 0, a direction drawn from D(theta) ~ cos^(2s)(theta) within 90 degrees of the mean.
    All draws come from numpy's default generator seeded with `seed`."""
    mean = heading - math.radians(waves.direction_deg)  # relative: measured towards port
    if waves.spectrum == "regular":
        omega = np.array([2 * math.pi / waves.period])
        k = wavenumber(omega, depth, g)
        return Components(omega, np.array([waves.height / 2]), np.zeros(1), k, np.array([mean]))
    spectrum = spectrum_function(waves, base_dir)
    hint = 2 * math.pi / waves.tp if waves.tp else float(np.mean(spectrum.omega))
    lo, hi, _ = frequency_band(spectrum, hint)
    n = waves.components
    edges = np.linspace(lo, hi, n + 1)
    fine = edges[:-1, None] + np.diff(edges)[:, None] * np.linspace(0.0, 1.0, 65)
    energy = np.trapezoid(spectrum(fine), fine, axis=1)  # each bin's variance [m^2]
    rng = np.random.default_rng(waves.seed)
    omega = edges[:-1] + (edges[1:] - edges[:-1]) * rng.uniform(size=n)
    phase = rng.uniform(0.0, 2 * math.pi, size=n)
    direction = np.full(n, mean)
    if waves.spreading > 0:
        direction = mean + _spread_draws(waves.spreading, rng.uniform(size=n))
    return Components(omega, np.sqrt(2 * energy), phase, wavenumber(omega, depth, g), direction)


def _spread_draws(s: float, u: np.ndarray) -> np.ndarray:
    """Directions [rad] from the mean, distributed as cos^(2s)(theta) on |theta| < pi/2, by
    inverting the cumulative distribution tabulated on a fine grid."""
    theta = np.linspace(-math.pi / 2, math.pi / 2, 4001)
    density = np.cos(theta) ** (2 * s)
    cumulative = np.concatenate([[0.0], np.cumsum(0.5 * (density[1:] + density[:-1]))])
    return np.interp(u, cumulative / cumulative[-1], theta)


def sampling_error(spectrum, lo: float, hi: float, duration: float, variance: float) -> float:
    """Relative standard deviation of a variance estimated from one record of `duration`
    [s] of a Gaussian process with this spectrum (one-sided S(omega)):
    sqrt(2 pi int S^2 domega / T) / m0 (the record's autocovariance squared, integrated)."""
    w = np.linspace(lo, hi, 20001)
    return math.sqrt(2 * math.pi * np.trapezoid(spectrum(w) ** 2, w) / duration) / variance


# --- the ship's response ----------------------------------------------------------------


class RaoTable:
    """Displacement RAOs (docs/model.md §5.5): CSV with columns direction_deg, period_s or
    omega (rad/s), and for each of surge, sway, heave, roll, pitch, yaw an amplitude
    `<dof>_amp` and a phase `<dof>_phase_deg`. Every direction lists the same periods or
    frequencies, strictly monotone. Conventions (the [ship] table says which apply):
    `axes` "z-up" (x forward, y port, z up, OrcaFlex's) or "z-down" (x forward, y
    starboard, z down, towopt's); translations [m/m], rotations [deg/m] or [rad/m]; phase a
    lag ("lag": response = R a cos(omega t - phase) for a wave a cos(omega t) at the RAO
    origin) or a lead. Directions are the way the waves travel relative to the bow,
    measured towards port: 0 following seas, 90 travelling to port, 180 head seas."""

    def __init__(self, path: Path, axes: str, phase: str, rotation_units: str):
        header, data = read_csv_table(path, "RAO")
        freq = "omega" if "omega" in header else "period_s"
        names = ("direction_deg", freq) + tuple(
            f"{d}_{part}" for d in DOFS for part in ("amp", "phase_deg")
        )
        cols = _columns(path, header, names, "RAO")
        direction, x = data[:, cols[0]], data[:, cols[1]]
        if np.any(x <= 0):
            raise ScenarioError(f"{path}: {freq} must be > 0")
        headings = list(dict.fromkeys(direction.tolist()))
        grids = [x[direction == h] for h in headings]
        for h, grid in zip(headings, grids, strict=True):
            step = np.diff(grid)
            if not (np.all(step > 0) or np.all(step < 0)):
                raise ScenarioError(
                    f"{path}: direction {h:g} deg: {freq} must be strictly monotone, "
                    f"got {grid.tolist()}"
                )
            if len(grid) != len(grids[0]) or not np.allclose(np.sort(grid), np.sort(grids[0])):
                raise ScenarioError(
                    f"{path}: direction {h:g} deg lists {freq} {sorted(grid.tolist())}; every "
                    f"direction must list the same ones as direction {headings[0]:g} "
                    f"({sorted(grids[0].tolist())})"
                )
        if any(b <= a for a, b in zip(headings, headings[1:], strict=False)):
            raise ScenarioError(f"{path}: direction_deg must increase from block to block")
        if headings[0] < -180 or headings[-1] > 360 or headings[-1] - headings[0] > 360:
            raise ScenarioError(f"{path}: directions {headings} must span at most 360 deg")
        omega = np.sort(2 * math.pi / grids[0] if freq == "period_s" else grids[0])
        scale = np.where(np.arange(6) >= 3, math.pi / 180 if rotation_units == "deg" else 1.0, 1.0)
        signs = Z_UP_SIGNS if axes == "z-up" else np.ones(6)
        lag = -1.0 if phase == "lag" else 1.0
        table = np.zeros((6, len(headings), len(omega)), complex)
        for ih, h in enumerate(headings):
            rows = data[direction == h]
            w = 2 * math.pi / rows[:, cols[1]] if freq == "period_s" else rows[:, cols[1]]
            order = np.argsort(w)
            for j in range(6):
                amp, ph = rows[order, cols[2 + 2 * j]], rows[order, cols[3 + 2 * j]]
                table[j, ih] = signs[j] * scale[j] * amp * np.exp(1j * lag * np.radians(ph))
        self.path, self.directions, self.omega, self.table = path, np.array(headings), omega, table

    def __call__(self, omega, direction_deg) -> np.ndarray:
        """Complex RAOs [6, n] in towopt ship axes (x forward, y starboard, z down; [m/m],
        [rad/m]), response = Re(H a exp(i phase)): linear in omega (end values held
        outside the table) and in direction (round the circle), real and imaginary parts
        apart. Raises ScenarioError for a direction the table does not cover."""
        omega = np.atleast_1d(np.asarray(omega, float))
        d = np.atleast_1d(np.asarray(direction_deg, float))
        h = self.directions
        at = np.array(  # [6, directions, n]: each listed direction at the wanted frequencies
            [
                [
                    np.interp(omega, self.omega, t.real) + 1j * np.interp(omega, self.omega, t.imag)
                    for t in dof
                ]
                for dof in self.table
            ]
        )
        if len(h) == 1:
            off = np.abs((d - h[0] + 180) % 360 - 180) > 1e-6
            if np.any(off):
                raise ScenarioError(
                    f"{self.path}: the RAOs are for direction {h[0]:g} deg only; the waves need "
                    f"{float(d[off][0] % 360):g} deg"
                )
            return at[:, 0]
        ring = np.concatenate([h, [h[0] + 360]])
        gaps = np.diff(ring)
        rel = (d - h[0]) % 360 + h[0]
        slot = np.clip(np.searchsorted(ring, rel, side="right") - 1, 0, len(h) - 1)
        wide = gaps[slot] > np.max(np.diff(h)) + 1e-9  # only the wrap-round gap can be wider
        if np.any(wide):
            i = int(np.argmax(wide))
            raise ScenarioError(
                f"{self.path}: the RAO table has no directions around {float(rel[i] % 360):g} deg "
                f"(between {ring[slot[i]]:g} and {ring[slot[i] + 1]:g}); the waves need it"
            )
        frac = (rel - ring[slot]) / gaps[slot]
        n = np.arange(len(omega))
        return (1 - frac) * at[:, slot, n] + frac * at[:, (slot + 1) % len(h), n]


def tow_point_response(raos: np.ndarray, lever_arm) -> np.ndarray:
    """Complex tow-point displacement per unit wave amplitude [3, n, ship axes]: the RAO
    origin's translation plus the rotation vector times the lever arm [m] (linear, small
    rotations)."""
    r = np.asarray(lever_arm, float)
    trans, rot = raos[:3], raos[3:]
    return trans + np.cross(rot.T, r).T


def motion_expression(comps: Components, response, heading: float, lever_arm, t, track_x):
    """The tow point's wave-frequency displacement [3, global, Z down] as a CasADi
    expression of time t [s] and of the track's tow-point position track_x [3]: each
    component's phase is taken at the RAO origin (the tow point less the lever arm), so
    encounter frequencies follow the ship's actual speed and course. response: [3, n]
    complex per unit amplitude, ship axes; the ship's axes stay at `heading` [rad]."""
    c, s = math.cos(heading), math.sin(heading)
    to_global = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    origin = track_x - ca.DM(to_global @ np.asarray(lever_arm, float))
    kx = comps.wavenumber * np.cos(comps.direction)
    ky = comps.wavenumber * np.sin(comps.direction)
    theta = ca.DM(comps.omega) * t - ca.DM(kx) * origin[0] - ca.DM(ky) * origin[1]
    theta = theta + ca.DM(comps.phase)
    amplitude = to_global @ (np.asarray(response) * comps.amplitude)
    return ca.mtimes(ca.DM(amplitude.real), ca.cos(theta)) - ca.mtimes(
        ca.DM(amplitude.imag), ca.sin(theta)
    )


def read_motion(path: Path, columns: str, axes: str, lever_arm) -> np.ndarray:
    """A measured motion record [n, 4]: time [s] and the tow point's displacement [m, ship
    axes towopt's]. columns "offsets": time, x, y, z of the tow point; "ship": time, surge,
    sway, heave [m], roll, pitch, yaw [deg] at the RAO origin, moved to the tow point by the
    exact rotation of the lever arm (towopt's yaw-pitch-roll sequence)."""
    from .frames import global_to_body

    header, data = read_csv_table(path, "motion")
    names = ("time", "x", "y", "z") if columns == "offsets" else ("time",) + DOFS
    cols = _columns(path, header, names, "motion")
    data = data[:, cols]
    bad = np.nonzero(np.diff(data[:, 0]) <= 0)[0]
    if bad.size:
        raise ScenarioError(f"{path}: time must increase strictly (row {bad[0] + 3})")
    if len(data) < 6:
        raise ScenarioError(f"{path}: {len(data)} motion rows; at least 6 are needed")
    signs = Z_UP_SIGNS if axes == "z-up" else np.ones(6)
    if columns == "offsets":
        return np.column_stack([data[:, 0], data[:, 1:4] * signs[:3]])
    r_arm = np.asarray(lever_arm, float) * signs[:3]
    motion = data[:, 1:] * signs
    out = np.empty((len(data), 4))
    out[:, 0] = data[:, 0]
    for i, row in enumerate(motion):
        rotate = np.array(ca.DM(global_to_body(np.radians(row[3:])))).T  # ship -> mean axes
        out[i, 1:] = row[:3] + rotate @ r_arm - r_arm
    return out
