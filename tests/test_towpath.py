"""Tow paths (docs/model.md §5): position, velocity and acceleration consistent and continuous."""

import math

import numpy as np
import pytest

from towopt import KNOT, ScenarioError, parse_scenario
from towopt.towpath import Leg, build_tow_path, legs_path, read_track, track_path

from .conftest import scenario_dict


def _fd_consistent(path, times, h=1e-3):
    for t in times:
        x, v, a = path.state(t)
        xp, vp, _ = path.state(t + h)
        xm, vm, _ = path.state(t - h)
        np.testing.assert_allclose((xp - xm) / (2 * h), v, atol=1e-5 * (1 + np.abs(v).max()))
        np.testing.assert_allclose((vp - vm) / (2 * h), a, atol=1e-4)


def test_uturn_has_the_published_geometry():
    tow = {"type": "uturn", "speed_knots": 10.0, "radius": 1000.0, "turn_start": 100.0}
    path = build_tow_path(parse_scenario(scenario_dict(tow=tow)).tow)
    u = 10 * KNOT
    t_turn = 100.0
    t_half = math.pi * 1000.0 / u
    x, v, a = path.state(t_turn + t_half)  # end of the turn: back on the reciprocal course
    np.testing.assert_allclose(x, [u * t_turn, 2000.0, 0.0], atol=1e-6)
    np.testing.assert_allclose(v, [-u, 0, 0], atol=1e-9)
    x, v, a = path.state(t_turn + t_half / 2)  # mid-turn: centripetal acceleration U^2/R
    np.testing.assert_allclose(np.linalg.norm(a), u**2 / 1000.0, rtol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(v), u, rtol=1e-12)
    _fd_consistent(path, [50.0, t_turn + 10, t_turn + t_half / 2, t_turn + t_half + 50])


def test_port_turn_mirrors_starboard():
    base = {"type": "turn", "speed_knots": 12.0, "radius": 500.0, "angle_deg": 270.0}
    stbd = build_tow_path(parse_scenario(scenario_dict(tow=base)).tow)
    port = build_tow_path(parse_scenario(scenario_dict(tow={**base, "direction": "port"})).tow)
    for t in (0.0, 100.0, 250.0, 400.0):
        np.testing.assert_allclose(port.state(t)[0] * [1, -1, 1], stbd.state(t)[0], atol=1e-9)


def test_speed_changes_are_ramped_smoothly_and_continuous_at_joins():
    legs = [
        Leg(300.0, speed=5.0),
        Leg(400.0, 200.0, 1),
        Leg(300.0, speed=2.0),
        Leg(100.0, 50.0, -1),
    ]
    path = legs_path(legs, speed=3.0, heading=0.3, ramp_time=30.0)
    times = np.linspace(0.0, 600.0, 241)
    _fd_consistent(path, times[1:-1])
    speeds = np.array([np.linalg.norm(path.state(t)[1]) for t in times])
    assert speeds[0] == pytest.approx(3.0) and speeds.max() == pytest.approx(5.0, rel=1e-9)
    # position is continuous everywhere: a chord between samples 0.01 s apart is at most
    # the arc, at most 5 m/s x 0.01 s; round-off of positions ~1e3 m is ~1e-12 m
    fine = np.linspace(0.0, 600.0, 60001)
    xs = path.sample(fine)
    steps = np.linalg.norm(np.diff(xs, axis=0), axis=1)
    assert steps.max() < 5.0 * 0.01 + 1e-9


def test_recorded_track_is_interpolated_smoothly(tmp_path):
    t = np.linspace(0, 200, 41)
    x, y = 5.0 * t, 200 * np.sin(t / 60.0)
    csv = tmp_path / "track.csv"
    csv.write_text(
        "time,x,y\n" + "\n".join(f"{a},{b},{c}" for a, b, c in zip(t, x, y, strict=True))
    )
    path = track_path(read_track(csv))
    for ti in (17.3, 100.0, 181.1):
        p, v, _ = path.state(ti)
        np.testing.assert_allclose(p, [5 * ti, 200 * np.sin(ti / 60), 0], atol=0.05)
        np.testing.assert_allclose(v, [5, 200 / 60 * np.cos(ti / 60), 0], atol=0.02)
    _fd_consistent(path, [20.0, 99.0, 150.0])


def test_a_track_holds_its_course_a_rounding_error_past_its_last_time():
    # a run that ends on the track's last time can take its last step there plus a rounding
    # error: the path must still be the track's end (a bare B-spline is zero past its knots,
    # which threw the tow point back to the origin for one step)
    t = np.linspace(0, 100, 51)
    path = track_path(np.column_stack([t, 2.0 * t, 0 * t, 0 * t]))
    end = [np.asarray(w, float).ravel() for w in path.state(100.0)]
    for past in (1e-12, 1e-6):
        state = [np.asarray(w, float).ravel() for w in path.state(100.0 + past)]
        np.testing.assert_allclose(state[0], end[0] + [2.0 * past, 0, 0], atol=1e-9)
        np.testing.assert_allclose(state[1], [2.0, 0, 0], atol=1e-9)


@pytest.mark.parametrize(
    "text, message",
    [
        ("0,0,0\n1,1,0\n1,2,0\n3,3,0\n4,4,0\n5,5,0\n", "time must increase strictly"),
        ("0,0,0\n1,nan,0\n2,2,0\n3,3,0\n4,4,0\n5,5,0\n", "NaN"),
        ("0,0,0\n1,1,0\n2,2,0\n", "at least 6"),
        ("0,0\n1,1\n", "need 3 or 4 numbers"),
    ],
)
def test_bad_track_files_are_rejected_clearly(tmp_path, text, message):
    csv = tmp_path / "bad.csv"
    csv.write_text(text)
    with pytest.raises(ScenarioError, match=message):
        read_track(csv)
