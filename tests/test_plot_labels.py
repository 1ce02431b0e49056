"""Figures say what they show (issue 18): titles from the state computed, not the scenario's
name; every axis a quantity and a unit; sweep axes in human names; tensions in kN; a plan view
of the steady turn; an anchor called an anchor and panels only for what exists; yaw wrapped."""

import re
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest

from towopt import (
    KNOT,
    build_system,
    load_sweep,
    parse_scenario,
    run_sweep,
    simulate,
    solve_steady,
    solve_steady_turn,
)
from towopt.plotting import (
    envelope_figures,
    parameter_quantity,
    plot_envelope,
    plot_profiles,
    plot_run,
    profile_figure,
    run_figures,
)

from .conftest import BARE, PAPER, scenario_dict

NAME = "460 m paper cable, straight tow at 10 kn"
BASE = Path("scenarios/paper/cable460_straight.toml").resolve()
SHORT = {"sections": [dict(BARE, length=100.0, elements=4)]}  # a cable quick to run
TURN = {"type": "turn", "speed_knots": 10.0, "radius": 100.0, "angle_deg": 200.0}
LABELLED = re.compile(r"\S.* \[[^\]]+\]$", re.S)  # "a quantity [its unit]"


def title(fig) -> str:
    return fig.get_suptitle()


def legend(ax) -> list[str]:
    return [t.get_text() for t in ax.get_legend().get_texts()] if ax.get_legend() else []


def unlabelled_axes(fig) -> list[str]:
    """Axes of a figure without 'quantity [unit]' on y, or on x (unless they share x with an
    axes that has it, as stacked panels do)."""
    bad = []
    for ax in fig.axes:
        xs = [a.get_xlabel() for a in ax.get_shared_x_axes().get_siblings(ax)]
        if not any(LABELLED.match(x) for x in xs):
            bad.append(f"x of {ax.get_title() or ax.get_ylabel()!r}: {ax.get_xlabel()!r}")
        if not LABELLED.match(ax.get_ylabel()):
            bad.append(f"y: {ax.get_ylabel()!r}")
    return bad


def line(ax, label: str):
    return next(h for h in ax.lines if h.get_label().startswith(label))


@pytest.fixture(scope="module")
def paper():
    return build_system(parse_scenario(scenario_dict(PAPER, name=NAME)))


@pytest.fixture(scope="module")
def turn(paper):
    return solve_steady_turn(paper, 500.0, "starboard")


def test_the_steady_title_is_the_state_solved_not_the_scenario_name(paper):
    res = solve_steady(paper, (3 * KNOT, 0.0, 0.0))
    fig = profile_figure([res], source="cable460_straight.toml")
    subject, state, note = title(fig).split("\n")
    assert state == "steady straight tow at 3.0 kn; 460 m cable, rigid body"
    assert note == "scenario: cable460_straight.toml" and "10 kn" not in title(fig)
    assert unlabelled_axes(fig) == []


def test_a_designed_cable_length_is_the_one_in_the_title(paper):
    p = paper.with_parameters({"cable.sections.0.length": 476.8})  # as `design` sets it
    res = solve_steady(paper, p=p)
    assert "; 601.8 m cable, rigid body" in title(profile_figure([res]))


def test_the_steady_turn_has_a_plan_view_with_the_ships_circle_and_the_layback(turn):
    fig = profile_figure([turn])
    plan, profile = fig.axes
    assert "steady starboard turn of radius 500 m at 10.0 kn" in title(fig)
    assert (plan.get_xlabel(), plan.get_ylabel()) == ("Y, to starboard [m]", "X, forward [m]")
    circle = line(plan, "ship's circle")
    centre = turn.turning_centre
    radii = np.hypot(circle.get_xdata() - centre[1], circle.get_ydata() - centre[0])
    np.testing.assert_allclose(radii, 500.0)
    cable = line(plan, "cable")  # the cable in plan: global (Y, X) of the nodes
    np.testing.assert_allclose(cable.get_xydata(), turn.nodes[:, [1, 0]])
    # the layback is the body's distance astern along the heading, on both panels
    assert f"{turn.layback:.1f} m" in line(plan, "layback along the heading").get_label()
    assert profile.get_xlabel().endswith("along the ship's heading [m]")
    body = next(h for h in profile.lines if h.get_marker() == "s" and len(h.get_xdata()))
    assert body.get_xdata()[0] == pytest.approx(turn.layback)
    astern = profile.lines[0].get_xdata()  # the cable: from the tow point back to the body
    assert astern[0] == 0 and np.all(np.diff(astern) > 0)
    assert astern[-1] == pytest.approx(turn.layback, abs=2.0)  # the body's tow point, near G
    assert unlabelled_axes(fig) == []


def test_figures_are_saved_and_none_is_left_open(tmp_path, turn):
    before = plt.get_fignums()
    path = plot_profiles([turn], ["10 kn"], tmp_path / "turn.png", "cable460_straight.toml")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and plt.get_fignums() == before


def test_run_figures_are_saved_and_none_is_left_open(tmp_path):
    system = build_system(parse_scenario(scenario_dict(PAPER, cable=SHORT)))
    run = simulate(system, duration=2.0, dt=0.5, backend="vm")
    before = plt.get_fignums()
    paths = plot_run(run, tmp_path / "figures")
    assert [p.name for p in paths] == [
        "plan_view.png",
        "time_histories.png",
        "yaw.png",
        "cable_snapshots.png",
    ]
    assert plt.get_fignums() == before


def run_of(tmp_path, duration=4.0, **changes):
    """A short run of a small system, its saved file's figures (after the round trip)."""
    from towopt import load_result

    system = build_system(parse_scenario(scenario_dict(PAPER, name=NAME, **changes)))
    run = simulate(system, duration=duration, dt=0.5, backend="vm")
    return run, run_figures(load_result(run.write(tmp_path / "run.nc")))


def test_a_run_is_titled_by_its_own_track_and_yaw_is_wrapped(tmp_path):
    run, figures = run_of(tmp_path, cable=SHORT, tow=dict(TURN, turn_start=5.0), duration=90.0)
    assert set(figures) == {"plan_view", "time_histories", "yaw", "cable_snapshots"}
    state = title(figures["plan_view"]).split("\n")[1]
    assert state == (
        "run of 90 s, 10.0 kn, course 0° to -160° (200° turn to starboard); 100 m cable, rigid body"
    )
    yaw = figures["yaw"]
    assert title(yaw).startswith("body yaw and ship's course\n")
    (ax,) = yaw.axes
    assert ax.get_ylabel() == "angle from X towards starboard [deg]"
    for angle in ("body yaw", "ship's course"):
        values = line(ax, angle).get_ydata()
        values = values[np.isfinite(values)]
        assert np.all((values > -180) & (values <= 180)), angle
    # the course past 180 deg is drawn wrapped, not unwrapped to 200
    assert line(ax, "ship's course").get_ydata()[-1] == pytest.approx(-160.0, abs=0.5)
    for name, fig in figures.items():
        assert unlabelled_axes(fig) == [], name
        assert title(fig).endswith(f"scenario: {NAME}"), name
    tension = figures["time_histories"].axes[-1]
    assert tension.get_ylabel() == "end-force tension [kN]"
    shown = line(tension, "at the tow point").get_ydata()
    np.testing.assert_allclose(shown, run.tension_tow_point / 1e3)


def test_a_slowing_run_says_from_which_speed_to_which(tmp_path):
    tow = {
        "type": "legs",
        "speed_knots": 10.0,
        "ramp_time": 20.0,
        "legs": [{"type": "straight", "length": 2000.0}],
        "speed_changes": [{"time": 5.0, "speed_knots": 5.0}],
    }
    _, figures = run_of(tmp_path, cable=SHORT, tow=tow, duration=90.0)
    assert "run of 90 s, straight tow at 10.0 to 5.0 kn, course 0°;" in title(figures["yaw"])


def test_an_anchored_end_is_called_an_anchor_and_gets_no_empty_panels(tmp_path):
    _, figures = run_of(
        tmp_path,
        cable={"sections": [dict(BARE, length=60.0, elements=3)]},
        body={"type": "fixed", "position": [50.0, 0.0, 20.0]},
        tow={"type": "fixed"},
    )
    assert set(figures) == {"plan_view", "time_histories", "cable_snapshots"}  # no yaw at all
    assert "60 m cable, anchored end" in title(figures["plan_view"])
    (tension,) = figures["time_histories"].axes  # no depth, no attitude: only the tension
    assert legend(tension) == ["at the tow point", "at the anchor"]
    assert "anchor" in legend(figures["plan_view"].axes[0])
    for fig in figures.values():
        assert "body" not in " ".join(legend(fig.axes[0]) + [title(fig)]).replace(NAME, "")


def test_a_point_body_has_depth_and_tension_but_no_attitude(tmp_path):
    body = {"type": "point", "mass": 300.0, "volume": 0.02, "drag_area": 0.3}
    _, figures = run_of(tmp_path, cable=SHORT, body=body)
    depth, tension = figures["time_histories"].axes
    assert (depth.get_ylabel(), tension.get_ylabel()) == (
        "body depth [m]",
        "end-force tension [kN]",
    )
    assert title(figures["yaw"]).startswith("ship's course\n")
    assert [h.get_label() for h in figures["yaw"].axes[0].lines] == ["ship's course"]
    assert "point body" in title(figures["plan_view"])


def test_a_point_body_in_the_steady_profile_is_named_so():
    sc = parse_scenario(
        scenario_dict(PAPER, cable=SHORT, body={"type": "point", "mass": 300.0}),
    )
    fig = profile_figure([solve_steady(build_system(sc))])
    assert title(fig).split("\n")[1].endswith("; 100 m cable, point body")


@pytest.fixture(scope="module")
def envelope(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("envelope")
    sweep = tmp / "s.toml"
    sweep.write_text(
        f'name = "speed and bare length"\nscenario = "{BASE}"\n[parameters]\n'
        '"tow.speed_knots" = [5.0, 10.0]\n"cable.sections.0.length" = [168.0, 335.0]\n'
        "[limits]\nmax_tension = 70000.0\n"
    )
    ds = run_sweep(load_sweep(sweep), tmp / "s.nc")
    return ds, envelope_figures(ds)


def test_sweep_axes_have_human_names_and_tensions_are_in_kn(envelope):
    ds, figures = envelope
    fig = figures["envelope_tension_tow_point"]
    (ax,) = fig.axes
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("tow speed [kn]", "tension at the tow point [kN]")
    assert legend(ax)[:2] == ["bare section length = 168 m", "bare section length = 335 m"]
    assert "above the tension limit, 70 kN" in legend(ax)
    shown = line(ax, "bare section length = 335 m").get_ydata()
    np.testing.assert_allclose(shown, ds["tension_tow_point"].values[:, 1] / 1e3)
    subject, state, note = title(fig).split("\n")
    assert subject == "tension at the tow point against tow speed"
    assert state == "steady straight tows; rigid body"  # the cable's length is swept
    assert note == "sweep: speed and bare length"
    for name, each in figures.items():
        assert unlabelled_axes(each) == [], name
        assert "." not in each.axes[0].get_xlabel() + each.axes[0].get_ylabel(), name


def test_envelope_figures_are_saved_and_none_is_left_open(tmp_path, envelope):
    before = plt.get_fignums()
    paths = plot_envelope(envelope[0], tmp_path)
    assert {p.name for p in paths} >= {"envelope_body_depth.png", "envelope_layback.png"}
    assert plt.get_fignums() == before


def test_a_vector_sweep_axis_is_drawn_along_its_direction(tmp_path):
    sweep = tmp_path / "c.toml"
    sweep.write_text(
        f'scenario = "{BASE}"\n[parameters]\n"environment.current" = [[0.0, 0.0, 0.0], '
        "[-0.5, 0.0, 0.0]]\n"
    )
    ds = run_sweep(load_sweep(sweep), tmp_path / "c.nc")
    (ax,) = envelope_figures(ds)["envelope_body_depth"].axes
    assert ax.get_xlabel() == "current towards -X [m/s]"
    np.testing.assert_allclose(ax.lines[0].get_xdata(), [0.0, 0.5])


@pytest.mark.parametrize(
    "path, label",
    [
        ("tow.speed_knots", "tow speed [kn]"),
        ("cable.sections.1.length", "fairing section length [m]"),
        ("cable.sections.0.axial_stiffness", "bare section EA [MN]"),
        ("environment.current", "current [m/s]"),
        ("environment.waves.hs", "significant wave height [m]"),
        ("turn.radius", "steady-turn radius [m]"),
        ("winch.target_tension", "winch target tension [kN]"),
    ],
)
def test_common_swept_paths_have_human_names(path, label):
    base = scenario_dict(PAPER)
    assert parameter_quantity(path, base).label == label


@pytest.mark.parametrize(
    "path", ["body.coefficients.CZa", "cable.sections.0.added_mass_coefficient", "tow.ramp_time"]
)
def test_other_swept_paths_read_as_words_with_a_unit(path):
    label = parameter_quantity(path, scenario_dict(PAPER)).label
    assert LABELLED.match(label) and "." not in label and "_" not in label, label
