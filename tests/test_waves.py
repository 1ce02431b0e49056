"""The sea state and the ship's motion at the tow point (docs/model.md §5.5).

Spectra against their definitions, the generated tow-point motion against the spectrum it
was drawn from (variance within the sampling error of one record), the RAO conventions
against rigid-body kinematics worked by hand (heave, pitch times the lever arm, phase lags,
encounter frequency), measured motion records, run statistics, and bad input.
"""

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad

from towopt import build_system, load_scenario, parse_scenario, simulate
from towopt.errors import ScenarioError
from towopt.loads import tension_statistics
from towopt.towpath import scenario_tow_path
from towopt.waves import (
    VARIANCE_KEPT,
    frequency_band,
    jonswap,
    pierson_moskowitz,
    sampling_error,
)

from .conftest import run_cli, scenario_dict

DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")


def rao_csv(path, directions=(0, 90, 180, 270), periods=(2, 5, 10, 20, 40), **dofs):
    """An RAO table with constant amplitudes and phases: dofs = {"heave": (amp, phase)}."""
    header = ["direction_deg", "period_s"] + [
        f"{d}_{p}" for d in DOFS for p in ("amp", "phase_deg")
    ]
    rows = [",".join(header)]
    for h in directions:
        for T in periods:
            cells = [str(h), str(T)]
            for d in DOFS:
                amp, phase = dofs.get(d, (0.0, 0.0))
                cells += [str(amp), str(phase)]
            rows.append(",".join(cells))
    path.write_text("\n".join(rows) + "\n")
    return path.name


def sea_scenario(tmp_path, waves, ship, tow=None, **changes):
    data = scenario_dict(**changes)
    data["environment"] = {**data.get("environment", {}), "waves": waves}
    data["ship"] = ship
    data["tow"] = tow or {"type": "fixed"}
    return parse_scenario(data, "sea.toml", str(tmp_path))


def heave_path(tmp_path, waves, tow=None, **dofs):
    raos = rao_csv(tmp_path / "raos.csv", **(dofs or {"heave": (1.0, 0.0)}))
    return scenario_tow_path(sea_scenario(tmp_path, waves, {"raos": raos, "ramp_time": 20.0}, tow))


def test_spectra_hold_the_variance_of_their_significant_height():
    # m0 = Hs^2 / 16 by definition of Hs = 4 sqrt(m0), integrated independently here
    for gamma in (1.0, 2.0, 3.3, 7.0):
        m0, _ = quad(lambda w, g=gamma: jonswap(w, 3.0, 9.0, g), 0.05, 20, limit=400, points=[0.7])
        assert m0 == pytest.approx(9.0 / 16, rel=1e-5)
    # gamma = 1 is the closed-form Pierson-Moskowitz spectrum
    w, wp = np.linspace(0.2, 3, 50), 2 * np.pi / 9.0
    pm = 5 / 16 * 3.0**2 * wp**4 * w**-5 * np.exp(-1.25 * (wp / w) ** 4)
    np.testing.assert_allclose(pierson_moskowitz(w, 3.0, 9.0), pm, rtol=1e-12)
    # DNV-RP-C205's approximate normalisation 1 - 0.287 ln(gamma) agrees to about 1 %
    dnv = (
        (1 - 0.287 * np.log(3.3))
        * pm
        * 3.3 ** np.exp(-((w - wp) ** 2) / (2 * np.where(w <= wp, 0.07, 0.09) ** 2 * wp**2))
    )
    np.testing.assert_allclose(jonswap(w, 3.0, 9.0, 3.3), dnv, rtol=0.02)
    assert np.argmax(jonswap(w, 3.0, 9.0, 3.3)) == np.argmin(np.abs(w - wp))


@pytest.mark.parametrize("speed_knots", [0.0, 6.0])
def test_tow_point_heave_has_the_variance_of_the_spectrum(tmp_path, speed_knots):
    # heave RAO 1: the tow point heaves with the sea surface at the ship; its variance over a
    # 3-hour record is m0 = Hs^2/16 (less the VARIANCE_KEPT tails) within the sampling
    # error of one record of a Gaussian process (4 standard deviations). Underway in head
    # seas the encounter frequencies are higher: the variance is unchanged and the
    # record holds more independent cycles, so the zero-speed sampling error bounds it.
    hs, tp, duration = 3.0, 9.0, 3 * 3600.0
    waves = {"spectrum": "jonswap", "hs": hs, "tp": tp, "gamma": 3.3, "seed": 7}
    tow = {"type": "straight", "speed_knots": speed_knots} if speed_knots else None
    path = heave_path(tmp_path, waves, tow)
    t = np.arange(20.0, duration, 0.5)
    z = path.sample(t)[:, 2]
    m0 = hs**2 / 16
    lo, hi, _ = frequency_band(lambda w: jonswap(w, hs, tp, 3.3), 2 * np.pi / tp)
    error = sampling_error(lambda w: jonswap(w, hs, tp, 3.3), lo, hi, duration, m0)
    # the components hold the band's variance (each bin integrated by a 64-interval
    # trapezoid rule: ~1e-5 relative)
    assert path.ship_motion.components.variance == pytest.approx(VARIANCE_KEPT * m0, rel=1e-4)
    assert np.var(z) == pytest.approx(VARIANCE_KEPT * m0, rel=4 * error)
    assert 0.01 < error < 0.1  # the bound means something: a few per cent for 3 hours


def test_the_seed_reproduces_the_sea_and_another_seed_changes_it(tmp_path):
    waves = {"spectrum": "pierson-moskowitz", "hs": 2.0, "tp": 8.0, "components": 50}
    t = np.linspace(30, 300, 200)
    a = heave_path(tmp_path, {**waves, "seed": 3}).sample(t)
    b = heave_path(tmp_path, {**waves, "seed": 3}).sample(t)
    c = heave_path(tmp_path, {**waves, "seed": 4}).sample(t)
    np.testing.assert_array_equal(a, b)
    assert np.max(np.abs(a - c)) > 0.5


def regular(height=2.0, period=10.0, direction=180.0):
    return {"spectrum": "regular", "height": height, "period": period, "direction_deg": direction}


def test_heave_rao_phase_lag_and_lead(tmp_path):
    # a regular wave a cos(w t) at the RAO origin (a fixed ship at X = 0): heave RAO 1 with
    # a 90 deg lag is a cos(w t - 90) = a sin(w t) upwards, i.e. Z = -a sin(w t) (Z down);
    # a 90 deg lead is Z = +a sin(w t)
    a, w = 1.0, 2 * np.pi / 10.0
    t = np.linspace(25.0, 80.0, 40)  # after the 20 s build-up
    lag = heave_path(tmp_path, regular(), heave=(1.0, 90.0)).sample(t)[:, 2]
    np.testing.assert_allclose(lag, -a * np.sin(w * t), atol=1e-12)
    raos = rao_csv(tmp_path / "lead.csv", heave=(1.0, 90.0))
    ship = {"raos": raos, "ramp_time": 20.0, "rao_phase": "lead"}
    lead = scenario_tow_path(sea_scenario(tmp_path, regular(), ship)).sample(t)[:, 2]
    np.testing.assert_allclose(lead, a * np.sin(w * t), atol=1e-12)


def test_pitch_times_the_lever_arm_moves_a_stern_tow_point(tmp_path):
    # OrcaFlex axes (x forward, y port, z up): pitch is positive bow down, so a stern point
    # at x = -50 m rises by 50 m x theta. The tow point is fixed at X = 0, so the RAO origin
    # (the phase reference) is 50 m ahead, at X = 50, where the head sea (travelling
    # towards -X) has eta = a cos(w t + 50 k). With 1 deg/m and a = 1 m, theta =
    # (pi/180) cos(w t + 50 k), and towopt's Z (down) is -50 theta. The same in towopt's own
    # axes (z down, pitch positive bow up) with the signs of pitch and lever arm as they read.
    w = 2 * np.pi / 10.0
    k = w**2 / 9.81
    t = np.linspace(25.0, 80.0, 40)
    raos = rao_csv(tmp_path / "pitch.csv", pitch=(1.0, 0.0))
    ship = {"raos": raos, "ramp_time": 20.0, "tow_point": [-50.0, 0.0, 0.0]}
    theta = np.pi / 180 * np.cos(w * t + 50 * k)
    x = scenario_tow_path(sea_scenario(tmp_path, regular(), ship)).sample(t)
    np.testing.assert_allclose(x[:, 2], -50 * theta, atol=1e-12)
    np.testing.assert_allclose(x[:, :2], 0.0, atol=1e-12)  # small rotation: no horizontal part
    ship |= {"axes": "z-down"}  # +1 deg/m bow up at x = -50: the stern goes down, Z > 0
    x = scenario_tow_path(sea_scenario(tmp_path, regular(), ship)).sample(t)
    np.testing.assert_allclose(x[:, 2], 50 * theta, atol=1e-12)


def test_heave_underway_is_at_the_encounter_frequency(tmp_path):
    # head seas: a deep-water wave of frequency w met at speed U has the encounter frequency
    # w_e = w + k U, k = w^2 / g; the heave (RAO 1) at the tow point oscillates at w_e
    w, U, g = 2 * np.pi / 8.0, 8 * 0.514444, 9.81
    path = heave_path(tmp_path, regular(1.0, 8.0), {"type": "straight", "speed_knots": 8.0})
    t = np.linspace(40.0, 400.0, 3001)
    z = path.sample(t)[:, 2]
    we = w + w**2 / g * U
    for freq, expect in ((we, 0.5), (w, 0.0)):  # the amplitude found at each frequency
        basis = np.column_stack([np.cos(freq * t), np.sin(freq * t)])
        coef = np.linalg.lstsq(basis, z, rcond=None)[0]
        assert np.hypot(*coef) == pytest.approx(expect, abs=0.02)


def test_a_directional_spread_draws_directions_from_cos_2s(tmp_path):
    # the drawn directions about the mean have the variance of the cos^(2s) law on +-90 deg
    s = 4.0
    waves = {"spectrum": "jonswap", "hs": 2.0, "tp": 8.0, "spreading": s, "components": 2000}
    comps = heave_path(tmp_path, waves, directions=tuple(range(0, 360, 15))).ship_motion.components
    theta = comps.direction - np.pi  # the mean travels towards -X: head seas at heading 0
    theta = (theta + np.pi) % (2 * np.pi) - np.pi
    density = lambda x: np.cos(x) ** (2 * s)  # noqa: E731
    norm = quad(density, -np.pi / 2, np.pi / 2)[0]
    var = quad(lambda x: x**2 * density(x), -np.pi / 2, np.pi / 2)[0] / norm
    # sampling error of a variance from n draws: sqrt((E x^4 - var^2) / n)
    m4 = quad(lambda x: x**4 * density(x), -np.pi / 2, np.pi / 2)[0] / norm
    assert np.var(theta) == pytest.approx(var, abs=4 * math.sqrt((m4 - var**2) / 2000))
    assert np.max(np.abs(theta)) <= np.pi / 2


def test_a_measured_motion_record_is_followed(tmp_path):
    # offsets of the tow point itself (z-down axes): the path passes through the record's
    # samples after the build-up; pitch read from a 6-DOF record moves the lever arm by the
    # exact rotation (1 deg bow up, z-down axes, stern at x = -40: Z = +40 sin 1 deg)
    t = np.arange(0.0, 200.0, 0.5)
    z = 0.8 * np.sin(0.7 * t)
    lines = ["time,x,y,z"] + [f"{a},0,0,{b}" for a, b in zip(t, z, strict=True)]
    (tmp_path / "offsets.csv").write_text("\n".join(lines))
    ship = {"motion": "offsets.csv", "motion_columns": "offsets", "axes": "z-down"}
    path = scenario_tow_path(sea_scenario(tmp_path, None, {**ship, "ramp_time": 10.0}))
    assert path.end_time == pytest.approx(199.5)
    keep = t > 10
    np.testing.assert_allclose(path.sample(t[keep])[:, 2], z[keep], atol=1e-9)
    lines = ["time,surge,sway,heave,roll,pitch,yaw"] + [f"{a},0,0,0,0,1,0" for a in t]
    (tmp_path / "ship.csv").write_text("\n".join(lines))
    ship = {"motion": "ship.csv", "axes": "z-down", "tow_point": [-40.0, 0.0, 0.0]}
    x = scenario_tow_path(sea_scenario(tmp_path, None, {**ship, "ramp_time": 10.0})).sample([50.0])
    d = math.radians(1.0)
    np.testing.assert_allclose(x[0], [-40 * math.cos(d) + 40, 0, 40 * math.sin(d)], atol=1e-9)


def test_tension_statistics_count_slack_and_snap_events():
    t = np.arange(0.0, 10.0, 1.0)
    tension = np.array([100, 100, 400, 100, 100, 250, 260, 100, 100, 100.0])
    least = np.array([50, 0.1, 50, 50, 0.5, 50, 50, 50, 0.0, 50.0])[:, None]
    depth = np.linspace(100, 101, 10)
    stats = tension_statistics(t, tension, least, depth, 0 * depth, start=1.0)
    assert stats["start"] == 1.0 and stats["tension_max"] == 400
    # mean 167.8: slack below 1.68 N at t = 1, 4, 8; snaps above 2 x mean: the peak at t = 2
    assert stats["slack_events"] == 3 and stats["snap_events"] == 1
    assert (
        tension_statistics(t, tension, least, depth, depth, snap_threshold=200)["snap_events"] == 2
    )
    assert stats["heave_ratio"] is None  # a tow point that does not heave


def test_a_run_in_waves_reports_statistics_after_the_build_up(tmp_path):
    raos = rao_csv(tmp_path / "raos.csv", heave=(1.0, 0.0))
    sc = sea_scenario(
        tmp_path,
        {"spectrum": "jonswap", "hs": 2.0, "tp": 8.0, "components": 60},
        {"raos": raos, "ramp_time": 20.0},
        {"type": "straight", "speed_knots": 6.0},
    )
    run = simulate(build_system(sc), duration=120.0, dt=0.2, output_every=1, backend="vm")
    stats = run.attrs["statistics"]
    assert run.attrs["statistics_start"] == 20.0 and stats["start"] == 20.0
    assert stats["tow_point_heave_std"] == pytest.approx(np.std(run.tow_point[run.time >= 20, 2]))
    assert 0 < stats["tension_std"] < stats["tension_mean"]
    assert run.tow_point[0, 2] == 0.0  # the run starts from the calm steady tow


def bad(tmp_path, waves=None, ship=None, raos=None):
    raos = raos or rao_csv(tmp_path / "raos.csv", heave=(1.0, 0.0))
    waves = {"spectrum": "jonswap", "hs": 2.0, "tp": 8.0, **(waves or {})}
    ship = {"raos": raos, **(ship or {})}
    with pytest.raises(ScenarioError) as err:
        scenario_tow_path(sea_scenario(tmp_path, waves, ship))
    return str(err.value)


def test_bad_sea_states_and_rao_tables_name_the_field_and_the_rule(tmp_path):
    assert "environment.waves.gamma = 9.0" in bad(tmp_path, {"gamma": 9.0})
    assert "environment.waves.hs = -1.0" in bad(tmp_path, {"hs": -1.0})
    assert "environment.waves.tp = 0.0" in bad(tmp_path, {"tp": 0.0})
    assert "takes ['hs', 'tp']" in bad(tmp_path, {"tp": None})
    half = rao_csv(tmp_path / "half.csv", directions=(0, 45, 90, 135, 180), heave=(1.0, 0.0))
    msg = bad(tmp_path, {"direction_deg": 270.0}, raos=half)
    assert "half.csv" in msg and "no directions around 270" in msg
    (tmp_path / "order.csv").write_text(
        (tmp_path / "raos.csv").read_text().replace("\n0,5,", "\n0,1,", 1)
    )
    assert "strictly monotone" in bad(tmp_path, raos="order.csv")
    (tmp_path / "cols.csv").write_text((tmp_path / "raos.csv").read_text().replace("yaw_amp", "y"))
    assert "no column 'yaw_amp'" in bad(tmp_path, raos="cols.csv")
    assert "no such RAO file" in bad(tmp_path, raos="missing.csv")
    with pytest.raises(ScenarioError, match="ship's response is missing"):
        sea_scenario(tmp_path, {"spectrum": "regular", "height": 1.0, "period": 8.0}, None)
    with pytest.raises(ScenarioError, match="give raos"):
        sea_scenario(tmp_path, None, {"ramp_time": 10.0})


def test_steep_seas_and_turning_tows_are_flagged(tmp_path):
    raos = rao_csv(tmp_path / "raos.csv", heave=(1.0, 0.0))
    steep = {"spectrum": "jonswap", "hs": 8.0, "tp": 6.0}  # Hs / L_p = 0.14
    tow = {"type": "uturn", "speed_knots": 5.0, "radius": 300.0}
    notes = scenario_tow_path(
        sea_scenario(tmp_path, steep, {"raos": raos}, tow)
    ).ship_motion.warnings
    assert any("steepness" in n for n in notes) and any("initial heading" in n for n in notes)


def test_the_cli_reports_sea_statistics_and_refuses_a_missing_rao_file(tmp_path):
    out = tmp_path / "sea.nc"
    sea = "scenarios/examples/sea_state.toml"
    done = run_cli("run", sea, "-o", str(out), "--duration", "60", "--backend", "vm", "--quiet")
    assert done.returncode == 0, done.stderr
    assert "after t = 30 s: tow-point tension mean" in done.stdout
    assert "heave std: tow point" in done.stdout
    text = open(sea).read().replace("survey_ship_raos.csv", "nowhere.csv")
    (tmp_path / "bad.toml").write_text(text)
    bad = run_cli("run", str(tmp_path / "bad.toml"), "-o", str(tmp_path / "bad.nc"))
    assert bad.returncode == 2
    assert bad.stderr.count("\n") == 1 and "nowhere.csv: no such RAO file" in bad.stderr


def test_a_sweep_over_the_wave_height_reports_statistics_that_grow_with_it(tmp_path):
    # linear in the sea: the tow point's motion scales with Hs, and with it the tension's
    # and the body's fluctuation (not exactly linear: drag is quadratic, so only the order)
    sweep = tmp_path / "hs.toml"
    sweep.write_text(
        f'scenario = "{Path("scenarios/examples/sea_state.toml").resolve()}"\n'
        'compute = "simulation"\n[parameters]\n"environment.waves.hs" = [1.0, 3.0]\n'
        '[simulation]\nduration = 90.0\noutputs = ["std:tension_tow_point", "std:body_depth"]\n'
    )
    done = run_cli("sweep", str(sweep), "-o", str(tmp_path / "hs.nc"), "--quiet")
    assert done.returncode == 0, done.stderr
    import xarray as xr

    with xr.open_dataset(tmp_path / "hs.nc") as ds:
        tension, heave = ds["std:tension_tow_point"].values, ds["std:body_depth"].values
    assert tension[1] > 2 * tension[0] > 0 and heave[1] > 2 * heave[0] > 0


def test_optimal_control_says_it_plans_in_the_calm_sea():
    from towopt.ocp import calm_sea_warnings

    sea = load_scenario("scenarios/examples/sea_state.toml")
    assert "calm mean sea" in calm_sea_warnings(sea)[0]
    assert calm_sea_warnings(parse_scenario(scenario_dict())) == []


def test_the_linear_frequency_response_matches_a_small_regular_wave_run(tmp_path):
    # A small regular head sea through a heave RAO of 1 moves the tow point by a = 0.1 m at
    # the encounter frequency w_e = w + w^2 U / g. The run's body heave and tow-point tension
    # at w_e (least squares over the last 200 s, after a 60 s build-up) equal the linear
    # frequency response times the tow point's amplitude, within the linearization's error:
    # the drag is linearized about the tow speed U, and the first neglected term is of
    # relative order eps = w_e a / U (0.03 here), the tolerance. The integrator's error,
    # (w_e dt)^2 / 12 = 2e-3, is inside it.
    from towopt.linear import frequency_response

    raos = rao_csv(tmp_path / "raos.csv", heave=(1.0, 0.0))
    T, a, knots = 6.0, 0.1, 10.0
    sc = sea_scenario(
        tmp_path,
        {"spectrum": "regular", "height": 2 * a, "period": T},
        {"raos": raos, "ramp_time": 60.0},
        {"type": "straight", "speed_knots": knots},
    )
    system = build_system(sc)
    w, U = 2 * np.pi / T, knots * 0.514444
    we = w + w**2 / 9.81 * U
    eps = we * a / U
    assert (we * 0.1) ** 2 / 12 < eps / 10
    run = simulate(system, duration=400.0, dt=0.1, output_every=1, backend="vm")
    keep = run.time > 200.0
    basis = np.column_stack(
        [np.ones(keep.sum()), np.cos(we * run.time[keep]), np.sin(we * run.time[keep])]
    )

    def phasor(y):
        c = np.linalg.lstsq(basis, y[keep], rcond=None)[0]
        return c[1] - 1j * c[2]

    top = phasor(run.tow_point[:, 2])
    assert abs(top) == pytest.approx(a, rel=1e-6)
    fr = frequency_response(system, [we])
    for measured, linear in (
        (phasor(run.body_depth), fr.body_heave[0, 2]),
        (phasor(run.tension_tow_point), fr.tension[0, 2]),
    ):
        assert abs(measured / top - linear) <= eps * abs(linear)


def test_a_slow_vertical_motion_carries_the_whole_tow_with_it():
    # without a seabed nothing in the model depends on absolute depth (uniform current,
    # gravity and buoyancy): a quasi-static vertical tow-point displacement translates the
    # whole system, so the body heave transfer tends to 1 and the tension's to 0 as w -> 0;
    # the drag makes it lag by w tau, tau ~ 60 s here (the tow's slowest relaxation)
    from towopt.linear import frequency_response

    fr = frequency_response(build_system(parse_scenario(scenario_dict())), [1e-6, 1e-5])
    np.testing.assert_allclose(fr.body_heave[:, 2], 1.0, atol=1e-3)
    lag = -fr.body_heave[:, 2].imag / fr.omega
    assert lag[0] == pytest.approx(lag[1], rel=1e-2) and 10 < lag[0] < 1000
    assert np.all(np.abs(fr.tension[:, 2]) < 1e-3 * 46987)


def test_generalized_alpha_takes_the_tow_point_where_it_takes_the_nodes():
    # the sea-state example at its own dt 0.1 s: generalized-alpha's tension std agrees with
    # a Newmark run at dt/4 to the schemes' shared second-order error, (w_T dt)^2 / 12 =
    # 2.3 % at the top of the tension band (w_T = 5.27 rad/s, tests/test_wave_energy.py).
    # With the tow point taken at t0 + (1 - alpha_f) dt instead of averaged like the nodes,
    # the top element's strain error alpha_f (1 - alpha_f) dt^2 / 2 x the tow point's
    # acceleration put +10 % on it.
    from towopt import GeneralizedAlpha, Newmark

    system = build_system(load_scenario("scenarios/examples/sea_state.toml"))
    runs = [
        simulate(system, duration=300.0, dt=dt, output_every=every, integrator=i, backend="vm")
        for dt, every, i in ((0.1, 2, GeneralizedAlpha(0.8)), (0.025, 8, Newmark()))
    ]
    std = [r.attrs["statistics"]["tension_std"] for r in runs]
    assert std[0] == pytest.approx(std[1], rel=(5.27 * 0.1) ** 2 / 12)


@pytest.mark.parametrize(
    "row, expected",
    [
        # heave 1 m up and sway 0.5 m to port: 1 m up (Z down) and 0.5 m to port (Y starboard)
        ((0, 0.5, 1.0, 0, 0, 0), (0.0, -0.5, -1.0)),
        # pitch +1 deg about the port axis is bow down: the stern tow point rises 40 sin 1 deg
        (
            (0, 0, 0, 0, 1.0, 0),
            (40 - 40 * math.cos(math.radians(1)), 0, -40 * math.sin(math.radians(1))),
        ),
        # yaw +2 deg about the up axis is bow to port: the stern swings to starboard
        (
            (0, 0, 0, 0, 0, 2.0),
            (40 - 40 * math.cos(math.radians(2)), 40 * math.sin(math.radians(2)), 0),
        ),
    ],
    ids=["heave and sway", "pitch", "yaw"],
)
def test_a_measured_ship_record_in_z_up_axes_moves_the_tow_point_by_hand_kinematics(
    tmp_path, row, expected
):
    # OrcaFlex's vessel axes (x forward, y port, z up; rotations right-handed about them),
    # the tow point 40 m astern of the record's origin; towopt's axes are x forward,
    # y starboard, z down
    t = np.arange(0.0, 100.0, 0.5)
    cells = ",".join(str(v) for v in row)
    lines = ["time,surge,sway,heave,roll,pitch,yaw"] + [f"{a},{cells}" for a in t]
    (tmp_path / "ship.csv").write_text("\n".join(lines))
    ship = {"motion": "ship.csv", "axes": "z-up", "tow_point": [-40.0, 0.0, 0.0]}
    x = scenario_tow_path(sea_scenario(tmp_path, None, {**ship, "ramp_time": 10.0})).sample([50.0])
    np.testing.assert_allclose(x[0], expected, atol=1e-9)


def test_sway_and_roll_follow_the_ship_axes_at_any_heading(tmp_path):
    # OrcaFlex axes: sway is positive to port and roll positive starboard down. A ship
    # heading 30 deg (a straight tow at rest) in a regular beam sea: a sway RAO of 1 moves
    # the tow point (at the RAO origin) by eta to port, i.e. R(30 deg) (0, -eta, 0) in the
    # global frame (Y starboard); a roll RAO of 1 deg/m with the tow point 5 m to starboard
    # lowers it by 5 theta (Z down), theta = (pi/180) eta at the origin 5 m to port of it.
    w = 2 * np.pi / 10.0
    k = w**2 / 9.81
    t = np.linspace(25.0, 80.0, 40)
    beam = regular(direction=90.0)  # travelling towards port
    tow = {"type": "straight", "speed_knots": 0.0, "heading_deg": 30.0}
    c, s = np.cos(np.radians(30.0)), np.sin(np.radians(30.0))
    eta = np.cos(w * t)  # at the tow point: no lever arm
    path = heave_path(tmp_path, beam, tow, sway=(1.0, 0.0))
    np.testing.assert_allclose(
        path.sample(t)[:, :2], np.column_stack([s * eta, -c * eta]), atol=1e-12
    )
    raos = rao_csv(tmp_path / "roll.csv", roll=(1.0, 0.0))
    ship = {"raos": raos, "ramp_time": 20.0, "tow_point": [0.0, -5.0, 0.0]}  # 5 m starboard
    x = scenario_tow_path(sea_scenario(tmp_path, beam, ship, tow)).sample(t)
    # the origin sits 5 m to port of the tow point: the wave (towards port) reaches it 5 m
    # later, a phase of -5 k
    theta = np.pi / 180 * np.cos(w * t - 5 * k)
    np.testing.assert_allclose(x[:, 2], 5 * theta, atol=1e-12)


def test_finite_depth_dispersion_and_a_table_spectrum():
    # omega^2 = g k tanh(k h): the Newton solution satisfies it, tends to deep water (k =
    # omega^2 / g) when k h is large and to the shallow-water celerity sqrt(g h) when small
    from towopt.waves import wavenumber

    w = np.array([0.005, 0.3, 1.0, 3.0])
    k = wavenumber(w, 50.0, 9.81)
    np.testing.assert_allclose(9.81 * k * np.tanh(k * 50.0), w**2, rtol=1e-12)
    # shallow: c = sqrt(g h) (1 - (k h)^2 / 6 + ...), k h = 0.011 here
    assert w[0] / k[0] == pytest.approx(np.sqrt(9.81 * 50.0), rel=(0.0113**2) / 6 * 1.1)
    assert k[-1] == pytest.approx(w[-1] ** 2 / 9.81, rel=1e-12)  # deep
    np.testing.assert_allclose(wavenumber(w, None, 9.81), w**2 / 9.81)


def test_a_table_spectrum_is_linear_between_rows_and_zero_outside(tmp_path):
    # a triangle S(omega) peaking at 2 m^2 s/rad at 0.8 rad/s over 0.4-1.2 rad/s has the
    # variance of its area, 0.8 m^2: the components hold it, up to the band's 0.1 % tails
    from towopt.waves import TableSpectrum

    (tmp_path / "s.csv").write_text("omega,S\n0.4,0\n0.8,2\n1.2,0\n")
    table = TableSpectrum(tmp_path / "s.csv")
    np.testing.assert_allclose(table([0.2, 0.6, 0.8, 1.0, 1.5]), [0, 1, 2, 1, 0])
    waves = {"spectrum": "table", "file": "s.csv", "components": 100}
    comps = heave_path(tmp_path, waves).ship_motion.components
    assert comps.variance == pytest.approx(0.999 * 0.8, rel=1e-4)
    assert 0.4 <= comps.omega.min() and comps.omega.max() <= 1.2


def test_raos_are_interpolated_between_directions_and_frequencies(tmp_path):
    # heave RAO amplitude 1 at direction 0, 0 at 90 (and back to 1 at 180, 0 at 270), phase
    # 0: at 45 deg the complex value is halfway, 0.5; between periods likewise
    from towopt.waves import RaoTable

    header = ["direction_deg", "period_s"] + [
        f"{d}_{p}" for d in DOFS for p in ("amp", "phase_deg")
    ]
    rows = [",".join(header)]
    for h in (0, 90, 180, 270):
        for T, amp in ((5.0, 1.0), (10.0, 0.0)):
            heave = amp * (h % 180 == 0)
            rows.append(
                ",".join([str(h), str(T)] + ["0", "0"] * 2 + [str(heave), "0"] + ["0", "0"] * 3)
            )
    (tmp_path / "r.csv").write_text("\n".join(rows))
    table = RaoTable(tmp_path / "r.csv", "z-up", "lag", "deg")
    w5, w10 = 2 * np.pi / 5, 2 * np.pi / 10
    heave = table([w5, w5, (w5 + w10) / 2, w5], [0.0, 45.0, 0.0, 315.0])[2]
    np.testing.assert_allclose(heave, -np.array([1.0, 0.5, 0.5, 0.5]), atol=1e-12)  # z-up -> down
