"""Outputs (docs/model.md §8.6): every output path is checked before anything is computed,
an input is never overwritten, and a result whose file cannot be written after the run is
saved elsewhere, with the message saying where."""

import numpy as np
import pytest

from towopt import OutputError, SimulationError, build_system, load_result, simulate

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
    # towopt writes run files with h5py directly (towopt.netcdf: xarray's Dataset costs ~1 s
    # of a short run, h5netcdf's writer ~0.1 s); xarray is the reference for the layout:
    # variables, coordinates, units and every attribute must read back identical to the
    # Dataset xarray itself writes (with h5netcdf)
    import xarray as xr

    system = build_system(make(tow={"type": "uturn", "speed_knots": 10.0, "turn_start": 5.0}))
    run = simulate(system, duration=20.0, dt=0.5, output_every=4, backend="vm")
    direct = run.write(tmp_path / "direct.nc")
    reference = tmp_path / "xarray.nc"
    run.to_dataset().to_netcdf(reference, engine="h5netcdf")
    xr.testing.assert_identical(load_result(direct), load_result(reference))
    assert load_result(direct)["body_depth"].attrs["units"] == "m"


@pytest.mark.parametrize("written", ["in memory", "streamed", "streamed, stopped short"])
def test_a_run_file_reads_in_netcdf_c_as_in_xarray(written, tmp_path, monkeypatch):
    # netCDF-C (the netCDF4 package) is the format's own reader, independent of h5py and
    # h5netcdf: it must see the NetCDF-4 file with xarray's dimensions, values and
    # attributes, whichever way the file was written (whole at the end; streamed block by
    # block; streamed, then trimmed to the samples of a run that stopped short)
    netCDF4 = pytest.importorskip("netCDF4")
    from towopt import simulation

    path = tmp_path / "run.nc"
    if written.startswith("streamed"):
        monkeypatch.setattr(simulation, "STREAM_BYTES", 0)
        monkeypatch.setattr(simulation, "STREAM_BLOCK", 7)
    if written.endswith("stopped short"):  # as in test_simulation: it cannot converge
        sc = make(tow={"type": "turn", "speed_knots": 15.0, "radius": 10.0, "angle_deg": 720.0})
        with pytest.raises(SimulationError):
            simulate(build_system(sc), duration=600.0, dt=100.0, backend="vm", output=path)
    else:
        system = build_system(make(tow={"type": "uturn", "speed_knots": 10.0, "turn_start": 5.0}))
        simulate(system, duration=10.0, dt=0.5, backend="vm", output=path)
    ds = load_result(path)
    with netCDF4.Dataset(path) as nc:
        assert nc.data_model == "NETCDF4"
        assert {k: len(d) for k, d in nc.dimensions.items()} == dict(ds.sizes)
        assert set(nc.variables) == set(ds.variables)
        for name, var in nc.variables.items():
            assert var.dimensions == ds[name].dims, name
            fill = ["_FillValue"] if var.dtype == float else []
            assert var.ncattrs() == [*fill, *ds[name].attrs], name
            values = var[...]
            assert np.array_equal(np.ma.getdata(values), ds[name].values), name
        assert {k: nc.getncattr(k) for k in nc.ncattrs()} == ds.attrs


def test_the_netcdf_writer_refuses_what_netcdf_cannot_hold(tmp_path):
    # NetCDF has no boolean type: h5py would write an HDF5 enum that netCDF-C skips
    # without a word, so the writer refuses one (the results store 0 and 1)
    from towopt.netcdf import NetCDFWriter

    with NetCDFWriter(tmp_path / "x.nc", {"n": (2, None)}) as f:
        with pytest.raises(TypeError, match="booleans"):
            f.attributes({"flag": True})
        with pytest.raises(TypeError, match="booleans"):
            f.variable("flags", ("n",), {}, data=np.array([True, False]))
        f.variable("labels", ("n",), {}, data=np.array(["a", "b"]))  # text: strings
    assert list(load_result(tmp_path / "x.nc")["labels"].values) == ["a", "b"]


def test_samples_evaluated_on_numpy_memory_are_casadis_own_call(monkeypatch):
    # evaluate_samples (CasADi's buffers) against the ordinary call, sample by sample: a
    # matrix output in column-major order, a structurally sparse one densified, an input
    # per sample and one shared by all, in blocks of 2 (a whole block and a shorter last)
    import casadi as ca
    import numpy as np

    from towopt import evaluation
    from towopt.evaluation import evaluate_samples

    monkeypatch.setattr(evaluation, "BLOCK", 2)

    x, c = ca.SX.sym("x", 2), ca.SX.sym("c", 3)
    square = ca.horzcat(ca.vertcat(x[0], x[1] * c[0]), ca.vertcat(c[2], x[0] * x[1]))
    sparse = ca.vertcat(ca.sin(x[0]), ca.SX(1, 1), c[1] * x[1])  # the middle: structural 0
    f = ca.Function("f", [x, c], [square, sparse])
    assert not f.sparsity_out(1).is_dense()
    xs, shared = np.array([[0.3, -1.2], [2.0, 0.5], [-0.7, 4.0]]), np.array([1.5, -2.0, 0.25])
    square_rows, sparse_rows = evaluate_samples(f, 3, [xs, shared])
    for i, xi in enumerate(xs):
        want_square, want_sparse = (np.array(ca.densify(w)) for w in f(xi, shared))
        assert np.array_equal(square_rows[i].reshape(2, 2, order="F"), want_square)
        assert np.array_equal(sparse_rows[i], want_sparse.ravel())
    with pytest.raises(ValueError, match="not"):  # transposed samples would fit a reshape
        evaluate_samples(f, 3, [xs.T, shared])


def test_observations_of_a_run_are_each_samples_own():
    # a run's outputs are evaluated into its arrays, a block of samples at a time
    # (evaluation.evaluate_samples: CasADi's buffers, one row per sample): every sample's
    # end forces, tensions and nodes must be exactly those of calling the system's own
    # observation on that sample alone (CasADi's ordinary call, DM in and out)
    import numpy as np

    from towopt.towpath import scenario_tow_path

    system = build_system(make(tow={"type": "uturn", "speed_knots": 10.0, "turn_start": 5.0}))
    run = simulate(system, duration=20.0, dt=0.5, output_every=1, backend="vm")
    tow = scenario_tow_path(system.scenario).function
    observe = system.observe_sx if system.prefers_sx else system.observe
    for i in (0, 6, 7, 13, 35, 40):
        state = np.concatenate([np.array(w).ravel() for w in tow(run.time[i])])
        alone = observe(q=run.q[i], v=run.v[i], a=run.a[i], tow=state, p=system.parameters)
        assert np.array_equal(np.array(alone["tow_point_force"]).ravel(), run.tow_point_force[i])
        assert np.array_equal(np.array(alone["tension"]).ravel(), run.element_tension[i])
        assert np.array_equal(np.array(alone["nodes"]).T, run.nodes[i])
        assert np.array_equal(state[:3], run.tow_point[i])


@pytest.fixture
def streamed(monkeypatch):
    """Every run with an output file streams it (as a long run's does), 7 samples a block."""
    from towopt import simulation

    monkeypatch.setattr(simulation, "STREAM_BYTES", 0)
    monkeypatch.setattr(simulation, "STREAM_BLOCK", 7)


def _haul_in():
    """The payout example hauled in fast, 460 m to 200 m from t = 10 s, its bare section's
    breaking load below the pull the haul-in makes: a warning first seen after the first 7
    samples, and a cable whose reach at the end (200 m) is less than the body's distance
    from the tow point at the start (223 m)."""
    from towopt.scenario import parse_scenario, read_toml

    data = read_toml("scenarios/examples/payout.toml", "")
    data["cable"]["sections"][0] |= {"length": 335.0, "breaking_load": 60e3}
    data["winch"] |= {"commands": [[10.0, 200.0]], "max_rate": 5.0, "max_acceleration": 1.0}
    return parse_scenario(data)


@pytest.mark.parametrize("scenario", ["uturn", "payout", "haul-in"])
def test_a_streamed_run_writes_the_file_a_run_in_memory_writes(scenario, tmp_path, monkeypatch):
    # a long run writes its samples as it goes (docs/model.md §8.2), holding only their
    # series; the file must be the one a run in memory writes: same variables, coordinates,
    # units and attributes (warnings, section loads and statistics of the whole run); also
    # under a winch's schedule (each sample its own parameters), the cable's reach judged
    # by its longest over the whole run and a warning's first time after the first block
    import numpy as np
    import xarray as xr

    from towopt import load_scenario, simulation

    if scenario == "uturn":
        sc = make(tow={"type": "uturn", "speed_knots": 10.0, "turn_start": 5.0})
    elif scenario == "payout":
        sc = load_scenario("scenarios/examples/payout.toml")
    else:
        sc = _haul_in()
    system = build_system(sc)
    duration = 70.0 if scenario == "haul-in" else 40.0
    kept = simulate(system, duration=duration, dt=0.5, output_every=2, output=tmp_path / "kept.nc")
    if scenario == "haul-in":  # the case is what it claims: a warning from t = 13 s on
        assert [w for w in kept.attrs["warnings"] if "first at t = 13.0 s" in w]
        assert (
            kept.cable_length[-1]
            == 200.0
            < np.linalg.norm(kept.body_position[0, :2] - kept.nodes[0, 0, :2])
        )
    monkeypatch.setattr(simulation, "STREAM_BYTES", 0)
    monkeypatch.setattr(simulation, "STREAM_BLOCK", 7)  # 21 or 71 samples: 3 or 11 blocks
    out = tmp_path / "new" / "folder" / "run.nc"  # (made as a run in memory makes it)
    run = simulate(system, duration=duration, dt=0.5, output_every=2, output=out)
    kept_ds, run_ds = load_result(tmp_path / "kept.nc"), load_result(out)
    for ds in (kept_ds, run_ds):  # what differs by nature: the run's wall time
        ds.attrs.pop("wall_time")
    xr.testing.assert_identical(run_ds, kept_ds)
    assert isinstance(run.nodes, np.memmap) and not isinstance(kept.nodes, np.memmap)
    for name in ("q", "v", "a", "nodes", "element_tension", "body_position", "tow_point_force"):
        assert np.array_equal(getattr(run, name), getattr(kept, name)), name
    assert list(out.parent.glob(".*.tmp")) == []  # no temporary file left


def test_a_streamed_run_counts_slack_from_every_elements_tension(tmp_path, streamed, monkeypatch):
    # a streamed run keeps each sample's least element tension, not the tensions: its slack
    # events must be those of all of them. The slack level is put where this U-turn's least
    # tension crosses it (its median over the run), so that there are events to count
    import numpy as np

    from towopt import loads

    system = build_system(make(tow={"type": "uturn", "speed_knots": 10.0, "turn_start": 5.0}))
    whole = simulate(system, duration=40.0, dt=0.5, output_every=1, backend="vm")
    least = whole.element_tension.min(axis=1)
    monkeypatch.setattr(loads, "SLACK_FRACTION", np.median(least) / whole.tension_tow_point.mean())
    run = simulate(
        system, duration=40.0, dt=0.5, output_every=1, backend="vm", output=tmp_path / "r.nc"
    )
    snap = system.scenario.simulation.snap_threshold
    expected = whole.statistics(float(whole.time[0]), snap)  # from all the tensions, in memory
    assert expected["slack_events"] >= 1
    assert run.attrs["statistics"] == expected


def test_a_streamed_run_interrupted_after_several_blocks_keeps_the_samples_it_took(
    tmp_path, streamed, monkeypatch
):
    # Ctrl-C after 12 steps, 7 samples a block: the file holds the 13 samples (start
    # included), copied into place 3 at a time, the same as a run that was not stopped
    import numpy as np

    from towopt import results, simulation

    system = build_system(make(tow={"type": "uturn", "speed_knots": 10.0, "turn_start": 2.0}))
    whole = simulate(system, duration=20.0, dt=0.5, output_every=1, backend="vm")
    monkeypatch.setattr(results, "COPY_ROWS", 3)
    samples, calls = simulation.Simulator._samples, []

    def interrupted(self, *args, **kwargs):
        calls.append(1)
        if len(calls) > 12:
            raise KeyboardInterrupt
        yield from samples(self, *args, **kwargs)

    monkeypatch.setattr(simulation.Simulator, "_samples", interrupted)
    out = tmp_path / "run.nc"
    with pytest.raises(SimulationError, match="interrupted") as err:
        simulate(system, duration=20.0, dt=0.5, output_every=1, backend="vm", output=out)
    partial, ds = err.value.result, load_result(out)
    assert ds.attrs["complete"] == 0 and ds.sizes["time"] == len(partial.time) == 13
    for name, field in (("state_q", "q"), ("state_a", "a"), ("node_position", "nodes")):
        assert np.array_equal(ds[name].values, getattr(whole, field)[:13]), name
        assert np.array_equal(getattr(partial, field), getattr(whole, field)[:13]), field
    assert list(tmp_path.iterdir()) == [out]


def test_a_block_of_chunks_is_accepted_up_to_its_first_failing_chunk():
    import types

    import numpy as np

    from towopt.simulation import PITCH_LIMIT, Simulator

    sim = types.SimpleNamespace(accept=1.0)  # residuals [N] up to 1 pass
    res, pitch, q = np.zeros((5, 3)), np.zeros((5, 1)), np.zeros((5, 4))
    assert Simulator._accepted(sim, res, pitch, q) == 5
    for spoil in (
        lambda: res.__setitem__((2, 1), 1.5),  # residual past `accept`
        lambda: res.__setitem__((2, 0), np.nan),
        lambda: q.__setitem__((2, 3), np.inf),
        lambda: pitch.__setitem__((2, 0), -PITCH_LIMIT),
    ):
        res[:], pitch[:], q[:] = 0.0, 0.0, 0.0
        spoil()
        assert Simulator._accepted(sim, res, pitch, q) == 2
        q[0, 0] = np.nan  # and a failing first chunk accepts none
        assert Simulator._accepted(sim, res, pitch, q) == 0


def test_a_streamed_run_that_stops_short_leaves_a_file_of_the_samples_it_took(tmp_path, streamed):
    import numpy as np

    sc = make(tow={"type": "turn", "speed_knots": 15.0, "radius": 10.0, "angle_deg": 720.0})
    out = tmp_path / "bad.nc"
    with pytest.raises(SimulationError) as err:  # as in test_simulation: it cannot converge
        simulate(build_system(sc), duration=600.0, dt=100.0, backend="vm", output=out)
    partial = err.value.result
    ds = load_result(out)
    assert ds.attrs["complete"] == 0 and "stopped at t" in ds.attrs["message"]
    assert ds.sizes["time"] == len(partial.time) < 7  # trimmed to the samples taken
    assert np.array_equal(ds["state_q"].values, partial.q)
    assert np.all(np.isfinite(ds["node_position"].values))
    assert list(tmp_path.glob(".*.tmp")) == []


def test_a_streamed_run_that_fails_unexpectedly_leaves_no_file(tmp_path, streamed, monkeypatch):
    from towopt import simulation

    def broken(*_, **__):
        raise RuntimeError("a defect")

    monkeypatch.setattr(simulation.Simulator, "_observed", broken)
    system = build_system(make())
    with pytest.raises(RuntimeError, match="a defect"):
        # 41 samples: the defect strikes at the first block's write, inside the run's loop
        simulate(
            system, duration=20.0, dt=0.5, output_every=1, output=tmp_path / "run.nc", backend="vm"
        )
    assert list(tmp_path.iterdir()) == []


def test_a_streamed_result_that_cannot_be_renamed_into_place_is_rescued(
    tmp_path, streamed, monkeypatch
):
    import os

    import numpy as np

    target = tmp_path / "run.nc"
    replace = os.replace

    def full_disk(src, dst):  # renaming into the target fails; anywhere else works
        if str(dst) == str(target):
            raise OSError(28, "No space left on device")
        return replace(src, dst)

    monkeypatch.setattr(os, "replace", full_disk)
    with pytest.raises(OutputError, match="No space left on device") as caught:
        system = build_system(make())
        simulate(system, duration=10.0, dt=0.5, output_every=1, output=target, backend="vm")
    rescued = str(caught.value).split("saved to ")[1]
    ds = load_result(rescued)
    assert ds["time"].values[-1] == 10.0 and caught.value.result.complete
    assert ds.sizes["time"] == len(caught.value.result.time) == 21
    for name, field in (("state_q", "q"), ("node_position", "nodes")):  # read from the file
        assert np.array_equal(getattr(caught.value.result, field), ds[name].values), field
    assert list(tmp_path.iterdir()) == []  # neither the target nor a temporary file
