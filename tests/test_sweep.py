"""Design-envelope sweeps: the same numbers with 1 or 2 workers or on Dask; failures kept;
resume computes only what is missing."""

import json
from pathlib import Path

import numpy as np
import pytest

from towopt import ScenarioError, load_result, load_sweep, run_sweep

BASE = Path("scenarios/paper/cable125_straight.toml").resolve()


def sweep_file(tmp_path, body="", name="s.toml"):
    text = f'''name = "test sweep"
scenario = "{BASE}"
compute = "steady-turn"
[parameters]
"tow.speed_knots" = [5.0, 10.0, 15.0]
"turn.radius" = [0.5, 1000.0]
{body}'''
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("sweep")
    return run_sweep(load_sweep(sweep_file(tmp)), tmp / "one.nc", workers=1)


def test_failed_cases_are_recorded_and_the_others_complete(reference):
    status = reference["status"]
    assert list(status.sel({"turn.radius": 0.5}).values) == ["failed"] * 3  # a 0.5 m circle
    assert "stalled" in str(reference["error"].sel({"turn.radius": 0.5}).values[0])
    # classed: a continuation that stalls is numerical, or infeasible where the body has
    # come to the turn's centre (docs/model.md §6.2); a case that worked has no class
    classes = set(reference["failure"].sel({"turn.radius": 0.5}).values)
    assert classes and classes <= {"numerical", "infeasible"}, classes
    assert list(reference["failure"].sel({"turn.radius": 1000.0}).values) == [""] * 3
    assert list(status.sel({"turn.radius": 1000.0}).values) == ["ok"] * 3
    depth = reference["body_depth"].sel({"turn.radius": 1000.0}).values
    assert np.all(np.diff(depth) < 0) and np.all(
        np.isnan(reference["body_depth"].sel({"turn.radius": 0.5}))
    )
    assert (
        reference.attrs["ok"] == 3
        and reference.attrs["failed"] == 3
        and reference.attrs["missing"] == 0
    )


@pytest.mark.parametrize("mode", ["two workers", "dask"])
def test_parallel_runs_give_the_same_numbers(tmp_path, reference, mode):
    sweep = load_sweep(sweep_file(tmp_path))
    kw = {"workers": 2} if mode == "two workers" else {"scheduler": "local"}
    ds = run_sweep(sweep, tmp_path / "out.nc", **kw)
    for name in ("body_depth", "tension_body", "layback"):
        np.testing.assert_array_equal(ds[name].values, reference[name].values)
    np.testing.assert_array_equal(ds["status"].values, reference["status"].values)


def test_resume_computes_only_the_missing_cases(tmp_path, reference, monkeypatch):
    path = sweep_file(tmp_path)
    out = tmp_path / "partial.nc"
    ds = reference.copy(deep=True)  # as if interrupted after the first two speeds
    status = ds["status"].values.astype(object)
    status[2, :] = "missing"
    ds["status"] = (ds["status"].dims, status.astype(str))
    ds["body_depth"].values[2, :] = np.nan
    from towopt.results import write_dataset

    write_dataset(ds, out)
    import towopt.sweep as sweep_module

    computed = []
    task = sweep_module._task
    monkeypatch.setattr(sweep_module, "_task", lambda args: computed.append(args[4]) or task(args))
    resumed = run_sweep(load_sweep(path), out, resume=True)
    assert computed == [
        {"tow.speed_knots": 15.0, "turn.radius": 0.5},
        {"tow.speed_knots": 15.0, "turn.radius": 1000.0},
    ]
    assert resumed.attrs["missing"] == 0
    np.testing.assert_array_equal(resumed["body_depth"].values, reference["body_depth"].values)
    assert len(json.loads(resumed.attrs["sweep"])["parameters"]) == 2
    assert load_result(out).attrs["cases"] == 6


@pytest.mark.parametrize(
    "body, message",
    [
        (
            '"cable.sections.0.lenght" = [1.0]',
            "parameters.cable.sections.0.lenght: no field 'lenght'",
        ),
        ('"cable.sections.0.length" = [-5.0]', "cable.sections.0.length = -5.0"),
        ('"tow.speed_knots" = "fast"', "parameters.tow.speed_knots"),
        ('colour = "red"', "colour: unknown key"),
    ],
)
def test_bad_sweep_files_are_rejected_clearly(tmp_path, body, message):
    path = tmp_path / "bad.toml"
    path.write_text(
        f'scenario = "{BASE}"\n[parameters]\n{body}\n'
        if "colour" not in body
        else f'scenario = "{BASE}"\n{body}\n[parameters]\n"tow.speed_knots" = [5.0]\n'
    )
    with pytest.raises(ScenarioError, match="bad.toml") as err:
        load_sweep(path)
    assert message in str(err.value) and "\n" not in str(err.value)


def test_steady_sweeps_report_the_lead_angles_and_the_utilization(tmp_path):
    # a sweep over the top section's breaking load: its utilization is the tow point's
    # end force over the MBL (the top section's peak), so halving the MBL doubles it
    text = f"""name = "mbl sweep"
scenario = "{BASE}"
compute = "steady"
[parameters]
"cable.sections.0.breaking_load" = [1.0e5, 2.0e5]
"""
    path = tmp_path / "mbl.toml"
    path.write_text(text)
    ds = run_sweep(load_sweep(path), tmp_path / "mbl.nc", workers=1)
    u = ds["max_utilization"].values
    T = ds["tension_tow_point"].values
    np.testing.assert_allclose(u, T / np.array([1.0e5, 2.0e5]), rtol=1e-12)
    assert ds["max_utilization"].attrs["units"] == "1"
    np.testing.assert_allclose(ds["tow_point_azimuth_deg"].values, 180.0, atol=1e-9)  # astern
    assert np.all(
        (ds["tow_point_declination_deg"].values > 0) & (ds["tow_point_declination_deg"].values < 90)
    )
