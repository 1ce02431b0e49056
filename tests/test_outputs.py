"""Outputs (docs/model.md §8.6): every output path is checked before anything is computed,
an input is never overwritten, and a result whose file cannot be written after the run is
saved elsewhere, with the message saying where."""

import pytest

from towopt import OutputError, build_system, load_result, simulate

from .conftest import make, run_cli

SCENARIO = "scenarios/paper/cable460_straight.toml"


@pytest.mark.parametrize(
    "args, message",
    [
        (["run", SCENARIO, "-o", "/proc/no/x.nc"], "cannot write in /proc/no"),
        (["run", SCENARIO, "-o", "."], "is a folder"),
        (["run", SCENARIO, "-o", SCENARIO], "needs one of the suffixes .nc"),
        (["run", SCENARIO, "-o", "x.nc", "--plot", SCENARIO], "is a file; give a folder"),
        (["steady", SCENARIO, "--plot", "profile.txt"], "needs one of the suffixes .png"),
        (["steady", SCENARIO, "--plot", "/proc/no/p.png"], "cannot write in /proc/no"),
        (["codegen", SCENARIO, "--out", SCENARIO], "is a file; give a folder"),
    ],
)
def test_a_bad_output_path_is_refused_before_any_computation(args, message, nothing_is_built):
    out = run_cli(*args)
    assert out.returncode == 2 and message in out.stderr, out.stderr
    assert out.stderr.count("\n") == 1 and "Traceback" not in out.stderr  # one line


def test_an_input_file_is_never_overwritten(tmp_path, nothing_is_built):
    copy = tmp_path / "results.nc"
    copy.write_bytes(b"not a result")
    sweep = tmp_path / "sweep.nc"
    sweep.write_bytes(b"x")
    out = run_cli("sweep", str(sweep), "-o", str(sweep))
    assert out.returncode == 2 and "is an input file" in out.stderr
    assert sweep.read_bytes() == b"x"


def test_a_result_that_cannot_be_written_after_the_run_is_rescued(tmp_path, monkeypatch):
    from towopt.results import SimulationResult

    target = tmp_path / "run.nc"
    write = SimulationResult.write

    def full_disk(self, path):  # the target fails as a full disk would; the rescue works
        if str(path) == str(target):
            raise OSError(28, "No space left on device")
        return write(self, path)

    monkeypatch.setattr(SimulationResult, "write", full_disk)
    with pytest.raises(OutputError, match="No space left on device") as caught:
        simulate(build_system(make()), duration=1.0, dt=0.5, output=target, backend="vm")
    rescued = str(caught.value).split("saved to ")[1]
    ds = load_result(rescued)
    assert ds["time"].values[-1] == 1.0 and caught.value.result.complete


def test_a_run_file_written_without_xarray_reads_back_as_xarray_writes_it(tmp_path):
    # towopt writes run files with h5netcdf directly (xarray's Dataset costs ~1 s of a short
    # run); xarray is the reference for the layout: variables, coordinates, units and
    # every attribute must read back identical to the Dataset xarray itself writes
    import xarray as xr

    system = build_system(make(tow={"type": "uturn", "speed_knots": 10.0, "turn_start": 5.0}))
    run = simulate(system, duration=20.0, dt=0.5, output_every=4, backend="vm")
    direct = run.write(tmp_path / "direct.nc")
    reference = tmp_path / "xarray.nc"
    run.to_dataset().to_netcdf(reference, engine="h5netcdf")
    xr.testing.assert_identical(load_result(direct), load_result(reference))
    assert load_result(direct)["body_depth"].attrs["units"] == "m"


def test_observations_of_a_long_run_are_each_samples_own(monkeypatch):
    # runs observe their samples a block at a time (results.OBSERVE_BLOCK, bounded memory):
    # with blocks of 7, every sample's end forces, tensions and nodes must be exactly those
    # of observing that sample alone, across the blocks' seams and a last, shorter block
    import numpy as np

    from towopt import results
    from towopt.towpath import scenario_tow_path

    system = build_system(make(tow={"type": "uturn", "speed_knots": 10.0, "turn_start": 5.0}))
    monkeypatch.setattr(results, "OBSERVE_BLOCK", 7)
    run = simulate(system, duration=20.0, dt=0.5, output_every=1, backend="vm")
    assert len(run.time) == 41  # five whole blocks and one of six
    tow = scenario_tow_path(system.scenario).function
    for i in (0, 6, 7, 13, 35, 40):
        alone = results.observe_samples(
            system,
            run.time[i : i + 1],
            run.q[i : i + 1],
            run.v[i : i + 1],
            run.a[i : i + 1],
            tow,
            None,
        )
        assert np.array_equal(alone["tow_point_force"][0], run.tow_point_force[i])
        assert np.array_equal(alone["element_tension"][0], run.element_tension[i])
        assert np.array_equal(alone["nodes"][0], run.nodes[i])
