"""The loads that size equipment and the checks that a solution means what it says
(docs/model.md §8.3-§8.5): section tensions against breaking load, and plausibility flags.

Works on any number of samples: arrays carry leading axes (time) before the last one(s)
(elements [..., N], nodes [..., N+1, 3], vectors [..., 3]); maxima are over all of them.
"""

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .body import PITCH_LIMIT
from .frames import KNOT
from .scenario import Scenario

STRAIN_LIMIT = 0.01
"""Strain above which a state is flagged when a section gives no breaking load: 1 %, past
the elastic range of steel and synthetic tow cables (their strain at MBL is ~0.5-2 %)."""
SPEED_LIMIT = 25 * KNOT
"""[m/s] Tow speeds above this are flagged: no cable-towed body is towed faster."""
SURFACE_TOLERANCE = 1e-6
"""[m] A node this far above the surface (Z < 0) is flagged: the model keeps it wet."""


@dataclass(frozen=True)
class SectionLoad:
    """The largest tension [N] a cable section carries (its elements' tensions and, for
    the first and last section, the end forces), against its breaking load (MBL) [N]."""

    name: str
    max_tension: float
    breaking_load: float | None

    @property
    def utilization(self) -> float | None:
        """max tension / MBL [-] (None without an MBL)."""
        return None if self.breaking_load is None else self.max_tension / self.breaking_load

    @property
    def safety_factor(self) -> float | None:
        """MBL / max tension [-] (None without an MBL; inf for a slack section)."""
        if self.breaking_load is None:
            return None
        return math.inf if self.max_tension <= 0 else self.breaking_load / self.max_tension

    def to_dict(self) -> dict:
        """Plain JSON: utilization and safety factor null without an MBL (or, the safety
        factor, for a slack section)."""
        return {
            "name": self.name,
            "max_tension": self.max_tension,
            "breaking_load": self.breaking_load,
            "utilization": self.utilization,
            "safety_factor": None if self.safety_factor in (None, math.inf) else self.safety_factor,
        }


def section_peaks(
    scenario: Scenario,
    element_tension: np.ndarray,
    tension_tow_point: np.ndarray | float,
    tension_body: np.ndarray | float,
) -> np.ndarray:
    """Each section's largest tension [..., sections] (N) at every sample: over its element
    tensions [..., N] and, for the first section, the tow point's end force, for the last,
    the body's (magnitudes [...])."""
    sections = scenario.cable.sections
    T = np.asarray(element_tension, float)
    peaks, first = [], 0
    for s, sec in enumerate(sections):
        peak = np.max(T[..., first : first + sec.elements], axis=-1)
        if s == 0:
            peak = np.maximum(peak, tension_tow_point)
        if s == len(sections) - 1 and scenario.body.type != "free":
            peak = np.maximum(peak, tension_body)
        peaks.append(peak)
        first += sec.elements
    return np.stack(peaks, axis=-1)


def section_loads(
    scenario: Scenario,
    element_tension: np.ndarray,
    tension_tow_point: np.ndarray | float,
    tension_body: np.ndarray | float,
) -> list[SectionLoad]:
    """Per-section maximum tension over elements and samples (see `section_peaks`)."""
    peaks = section_peaks(scenario, element_tension, tension_tow_point, tension_body)
    return section_loads_of(scenario, peaks)


def section_loads_of(scenario: Scenario, peaks: np.ndarray) -> list[SectionLoad]:
    """`section_loads` from the sections' peaks at every sample [..., sections] (N)."""
    peak = np.max(np.reshape(peaks, (-1, peaks.shape[-1])), axis=0)
    return [
        SectionLoad(sec.name, float(t), sec.breaking_load)
        for sec, t in zip(scenario.cable.sections, peak, strict=True)
    ]


def plausibility_warnings(
    scenario: Scenario,
    *,
    values: Mapping[str, float] | None = None,
    when: np.ndarray | None = None,
    **fields: Any,
) -> list[str]:
    """Warnings for a solution outside what the model means (docs/model.md §8.5): nodes or
    body above the surface, strain past the section's limit, tension past its MBL, body
    pitch or roll at the run's limit, tow speed past SPEED_LIMIT, the body further from the
    tow point than the cable reaches. Strain is judged by the section's peak tension / EA.
    fields: `sample_checks`'s, by name; `when` [...] (sample times [s]) names the first
    time."""
    return judged(scenario, sample_checks(scenario, **fields), values, when)


def sample_checks(
    scenario: Scenario,
    *,
    nodes: np.ndarray,
    element_tension: np.ndarray,
    body_position: np.ndarray,
    body_euler: np.ndarray,
    tension_tow_point: np.ndarray | float,
    tension_body: np.ndarray | float,
    tow_point_velocity: np.ndarray,
) -> dict[str, np.ndarray]:
    """What `plausibility_warnings` judges, at every sample [...]: the wet nodes above the
    surface (count) and the shallowest one's Z [m], the body's Z [m], each section's peak
    tension [..., sections] (N), |roll| and |pitch| [..., 2] (rad), the tow speed [m/s], the
    body's horizontal distance from the tow point [m]; and the least element tension [N]
    (for the statistics). A few numbers per sample: a long run keeps them, not its nodes."""
    nodes = np.asarray(nodes, float)
    wet = nodes[..., 1:, 2]  # the tow point itself may sit above the water
    ends = np.asarray(body_position, float)[..., :2] - nodes[..., 0, :2]
    return {
        "nodes_above": np.sum(wet < -SURFACE_TOLERANCE, axis=-1),
        "shallowest": np.min(wet, axis=-1),
        "body_z": np.asarray(body_position, float)[..., 2],
        "peaks": section_peaks(scenario, element_tension, tension_tow_point, tension_body),
        "roll_pitch": np.abs(np.asarray(body_euler, float)[..., :2]),
        "speed": np.linalg.norm(np.asarray(tow_point_velocity, float)[..., :2], axis=-1),
        "apart": np.linalg.norm(ends, axis=-1),
        "least_tension": np.min(np.asarray(element_tension, float), axis=-1),
    }


def judged(
    scenario: Scenario,
    checks: Mapping[str, np.ndarray],
    values: Mapping[str, float] | None = None,
    when: np.ndarray | None = None,
) -> list[str]:
    """The warnings of `plausibility_warnings` from its `sample_checks` (parameters `values`
    by name, default the scenario's; `when` the sample times [s])."""
    values = values or {}
    warnings = []

    def value(name: str, default: float) -> float:
        return float(values.get(name, default))

    def first(mask: np.ndarray) -> str:
        if when is None or not np.ndim(mask):
            return ""
        hit = np.argwhere(np.reshape(mask, (len(when), -1)).any(axis=1))
        return f" (first at t = {float(when[hit[0, 0]]):.1f} s)" if hit.size else ""

    above = checks["nodes_above"]
    if np.any(above > 0):
        warnings.append(
            f"{int(np.max(above))} cable node(s) above the sea surface, up to "
            f"{-float(np.min(checks['shallowest'])):.2f} m{first(above > 0)}: the model keeps "
            "them submerged (buoyancy and drag of water)"
        )
    body_z = checks["body_z"]
    if scenario.body.type != "fixed" and np.any(body_z < -SURFACE_TOLERANCE):
        warnings.append(
            f"the body is above the sea surface, up to {-float(np.min(body_z)):.2f} m"
            f"{first(body_z < -SURFACE_TOLERANCE)}: the model keeps it submerged"
        )
    peaks = checks["peaks"]
    for k, sec in enumerate(scenario.cable.sections):
        peak = peaks[..., k]
        ea = value(f"cable.sections.{k}.axial_stiffness", sec.axial_stiffness)
        mbl = sec.breaking_load
        limit = STRAIN_LIMIT if mbl is None else mbl / ea
        if mbl is not None and np.any(peak > mbl):
            warnings.append(
                f"section {sec.name!r}: tension {float(np.max(peak)):.4g} N exceeds its breaking "
                f"load {mbl:.4g} N (utilization {float(np.max(peak)) / mbl:.3g}){first(peak > mbl)}"
                ": the cable would part"
            )
        elif np.any(peak > limit * ea):
            why = "its strain at breaking load" if mbl else "the default limit"
            strained = peak > limit * ea
            warnings.append(
                f"section {sec.name!r}: strain {float(np.max(peak)) / ea:.3%} "
                f"above {limit:.3%} ({why}){first(strained)}: beyond the linear-elastic cable "
                "of the model"
            )
    if scenario.body.type == "rigid":
        euler = checks["roll_pitch"]
        for k, angle in enumerate(("roll", "pitch")):
            bad = euler[..., k] >= PITCH_LIMIT
            if np.any(bad):
                warnings.append(
                    f"body |{angle}| reaches {math.degrees(float(np.max(euler[..., k]))):.1f} deg"
                    f"{first(bad)}, at or beyond the {math.degrees(PITCH_LIMIT):.0f} deg limit "
                    "runs enforce: the body model is not valid there"
                )
    speed = checks["speed"]
    if np.any(speed > SPEED_LIMIT):
        warnings.append(
            f"tow speed {float(np.max(speed)) / KNOT:.1f} kn{first(speed > SPEED_LIMIT)} is "
            f"beyond {SPEED_LIMIT / KNOT:.0f} kn, outside the range the model was meant for"
        )
    if scenario.body.type != "fixed":
        sections = enumerate(scenario.cable.sections)
        reach = sum(value(f"cable.sections.{k}.length", s.length) for k, s in sections)
        if scenario.body.type == "rigid":
            arm = zip("xyz", scenario.body.tow_point, strict=True)
            reach += math.hypot(*(value(f"body.tow_point_{c}", x) for c, x in arm))
        apart = checks["apart"]
        if np.any(apart > reach):
            warnings.append(
                f"the body is {float(np.max(apart)):.1f} m from the tow point horizontally"
                f"{first(apart > reach)}, further than the unstretched cable reaches "
                f"({reach:.1f} m): the cable is stretched past any physical strain"
            )
    return warnings


SLACK_FRACTION = 0.01
"""The cable counts as slack when its least element tension falls to this fraction of the
mean tow-point tension (the slack blend leaves a slack element a few N, not exactly 0)."""
SNAP_FACTOR = 2.0
"""A snap load, by default: a tow-point tension peak above this many times the mean."""


def _crossings(mask: np.ndarray) -> int:
    """How many times a condition turns true (counting a true first sample)."""
    m = np.asarray(mask, bool)
    return int(m[0]) + int(np.sum(m[1:] & ~m[:-1])) if m.size else 0


def tension_statistics(
    time: np.ndarray,
    tension_tow_point: np.ndarray,
    element_tension: np.ndarray,
    body_depth: np.ndarray,
    tow_point_depth: np.ndarray,
    *,
    start: float = 0.0,
    snap_threshold: float | None = None,
) -> dict:
    """Statistics of a run after `start` [s] (docs/model.md §8.7): the tow-point tension's
    mean, standard deviation, max and min [N]; slack events (the least element tension
    falling to SLACK_FRACTION of the mean) and snap loads (the tow-point tension crossing
    up through `snap_threshold` [N], default SNAP_FACTOR x the mean); the body's and the
    tow point's heave (standard deviation of depth [m], significant = 4 std) and their
    ratio. Counted on the output samples only: a run sampled coarser than the events
    misses some."""
    t = np.asarray(time, float)
    after = t >= start
    if np.count_nonzero(after) < 2:
        raise ValueError(f"statistics from t = {start:g} s: fewer than 2 samples after it")
    tension = np.asarray(tension_tow_point, float)[after]
    least = np.min(np.asarray(element_tension, float)[after], axis=-1)
    mean = float(np.mean(tension))
    threshold = SNAP_FACTOR * mean if snap_threshold is None else float(snap_threshold)
    body = np.asarray(body_depth, float)[after]
    top = np.asarray(tow_point_depth, float)[after]
    top_std = float(np.std(top))
    return {
        "start": float(t[after][0]),
        "duration": float(t[after][-1] - t[after][0]),
        "tension_mean": mean,
        "tension_std": float(np.std(tension)),
        "tension_max": float(np.max(tension)),
        "tension_min": float(np.min(tension)),
        "slack_events": _crossings(least <= SLACK_FRACTION * mean),
        "snap_threshold": threshold,
        "snap_events": _crossings(tension > threshold),
        "body_heave_std": float(np.std(body)),
        "body_heave_significant": 4 * float(np.std(body)),
        "tow_point_heave_std": top_std,
        "heave_ratio": float(np.std(body)) / top_std if top_std > 0 else None,
    }
