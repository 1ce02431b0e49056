"""Design-envelope sweeps: a grid of scenario variations, computed in parallel.

A sweep file (TOML) names a base scenario, the fields to vary (any scenario field by its
dotted path, lists or ranges; the grid is their full product) and what to compute per case:
the steady straight tow, the steady turn, or a simulation with summary outputs. Cases run on
local processes (default) or on a Dask cluster; each worker builds a model once per model
structure and reuses it (changing parameters, not rebuilding); results gather into one
xarray Dataset over the sweep dimensions, written atomically, with failed cases kept and
marked, and cases not yet computed marked "missing" so that `--resume` does only those.
"""

import copy
import itertools
import json
import math
import time
from collections import OrderedDict
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
import xarray as xr
from pydantic import BaseModel, ConfigDict, Field, model_validator

from .errors import InputError, ScenarioError, SolveError, TowoptError
from .results import write_dataset
from .scenario import Scenario, load_scenario, parse_scenario, read_toml, validated
from .simulation import model_settings

STEADY_OUTPUTS = (
    "body_depth",
    "layback",
    "tension_tow_point",
    "tension_body",
    "tow_point_declination_deg",
    "tow_point_azimuth_deg",
    "max_utilization",
    "roll_deg",
    "pitch_deg",
    "yaw_deg",
    "body_speed_through_water",
)
UNITS = {
    "body_depth": "m",
    "layback": "m",
    "tension_tow_point": "N",
    "tension_body": "N",
    "tow_point_declination_deg": "deg",
    "tow_point_azimuth_deg": "deg",
    "max_utilization": "1",
    "roll_deg": "deg",
    "pitch_deg": "deg",
    "yaw_deg": "deg",
    "body_speed_through_water": "m/s",
    "body_turning_radius": "m",
}
SIM_VARIABLES = {"body_depth": "m", "tension_tow_point": "N", "tension_body": "N"}


class Range(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)
    start: float
    """First value."""
    stop: float
    """Last value."""
    num: Annotated[int, Field(ge=1, le=10_000)]
    """Number of values, evenly spaced [-]."""

    def values(self) -> list[float]:
        return np.linspace(self.start, self.stop, self.num).tolist()


class TurnSettings(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)
    radius: Annotated[float, Field(gt=0)] = 1000.0
    """Turn radius of steady-turn cases [m]."""
    direction: Literal["starboard", "port"] = "starboard"
    """Turn to starboard or port."""


class SimulationOutputs(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)
    duration: Annotated[float, Field(gt=0)] | None = None
    """Simulated time of each case [s]; default the scenario's."""
    dt: Annotated[float, Field(gt=0)] | None = None
    """Time step of each case [s]; default the scenario's."""
    outputs: Annotated[list[str], Field(min_length=1)] = ["max:body_depth", "max:tension_tow_point"]
    """Quantities kept per case: `max:`, `min:`, `final:`, `mean:` or `std:` (the last two
    after the sea's build-up) followed by a run variable, or `at:T:` for its value at T [s]:
    "max:body_depth", "at:300:body_depth"."""

    @model_validator(mode="after")
    def _check(self):
        for spec in self.outputs:
            parts = spec.split(":")
            ok = (len(parts) == 2 and parts[0] in ("max", "min", "final", "mean", "std")) or (
                len(parts) == 3 and parts[0] == "at" and _is_float(parts[1])
            )
            if not ok or parts[-1] not in SIM_VARIABLES:
                raise ValueError(
                    f"output {spec!r}: use max:|min:|final:|mean:|std:|at:T: followed by one "
                    f"of {', '.join(SIM_VARIABLES)}"
                )
        return self


class Limits(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)
    max_tension: Annotated[float, Field(gt=0)] | None = None
    """Tension limit shaded in the plots [N]."""
    max_depth: Annotated[float, Field(gt=0)] | None = None
    """Depth limit shaded in the plots [m]."""


Value = float | list[float]


class SweepFile(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)
    name: str = "sweep"
    """A name for the sweep, shown in outputs."""
    scenario: str
    """The base scenario file, relative to the sweep file."""
    compute: Literal["steady", "steady-turn", "simulation"] = "steady"
    """What each case computes: `steady`, `steady-turn` or `simulation`."""
    parameters: Annotated[
        dict[str, Annotated[list[Value], Field(min_length=1)] | Range], Field(min_length=1)
    ]
    """The grid: dotted scenario paths (`tow.speed_knots`, `cable.sections.0.length`, and
    `turn.radius` for steady turns), each a list of values or a range table."""
    turn: TurnSettings = TurnSettings()
    """Settings of steady-turn cases."""
    simulation: SimulationOutputs = SimulationOutputs()
    """Settings and outputs of simulation cases."""
    limits: Limits = Limits()
    """Limits drawn in the envelope plots."""


def _is_float(text):
    try:
        float(text)
        return True
    except ValueError:
        return False


class Sweep:
    """A validated sweep: the base scenario data and the grid of cases."""

    def __init__(self, spec: SweepFile, scenario: Scenario, source: str, base_dir: Path):
        self.spec, self.scenario, self.source, self.base_dir = spec, scenario, source, base_dir
        self.base = scenario.model_dump(mode="json")
        self.paths = list(spec.parameters)
        self.axes = [
            v.values() if isinstance(v, Range) else list(v) for v in spec.parameters.values()
        ]
        self.shape = tuple(len(a) for a in self.axes)
        if math.prod(self.shape) > 1_000_000:
            raise ScenarioError(f"{source}: {math.prod(self.shape)} cases; at most 1,000,000")
        for path, axis in zip(self.paths, self.axes, strict=True):  # every value must validate
            if path == "body.preset":
                raise ScenarioError(
                    f"{source}: parameters.body.preset: a preset cannot be "
                    "swept (it only fills in fields); sweep those fields"
                )
            if path in ("simulation.dt", "simulation.duration") and (
                getattr(spec.simulation, path.split(".")[1]) is not None
            ):
                raise ScenarioError(
                    f"{source}: parameters.{path} is swept and also set in the "
                    "sweep's [simulation]: set it in one place"
                )
            if path == "turn.radius":
                if spec.compute != "steady-turn" or not all(
                    isinstance(v, float) and v > 0 for v in axis
                ):
                    raise ScenarioError(
                        f"{source}: parameters.turn.radius: positive numbers [m], "
                        "with compute = 'steady-turn'"
                    )
                continue
            for value in axis:
                parse_scenario(
                    scenario_data(self.base, path, value, source), f"{source}: {path} = {value}"
                )
        if spec.compute == "simulation":
            self.outputs = list(spec.simulation.outputs)
        else:
            turning = ["body_turning_radius"] if spec.compute == "steady-turn" else []
            self.outputs = list(STEADY_OUTPUTS) + turning

    def cases(self) -> list[tuple[int, dict]]:
        """(flat index, {path: value}) for every grid point, C order."""
        return [
            (i, dict(zip(self.paths, combo, strict=True)))
            for i, combo in enumerate(itertools.product(*self.axes))
        ]


def load_sweep(path: str | Path) -> Sweep:
    """Read and validate a sweep file (and its base scenario)."""
    path = Path(path)
    spec = validated(SweepFile, read_toml(path, "scenario and [parameters]"), str(path))
    base_path = path.parent / spec.scenario
    base_scenario = load_scenario(base_path)  # validates, clear errors
    return Sweep(spec, base_scenario, str(path), base_path.parent)


def scenario_data(base: dict, path: str, value, source: str = "<sweep>") -> dict:
    """The scenario mapping with the field at dotted `path` set to `value`."""
    data = copy.deepcopy(base)
    node, keys = data, path.split(".")
    for key in keys[:-1]:
        try:
            node = node[int(key)] if isinstance(node, list) else node[key]
        except (KeyError, IndexError, ValueError):
            raise ScenarioError(
                f"{source}: parameters.{path}: no field {key!r} in the scenario"
            ) from None
    last = keys[-1]
    if isinstance(node, list) or last not in node:
        raise ScenarioError(f"{source}: parameters.{path}: no field {last!r} in the scenario")
    node[last] = value
    return data


# --- per worker: models built once per structure, reused across cases ------------------------

MODELS_KEPT = 8
"""Models a worker keeps (the most recently used): a grid varies few structures, and a
campaign of random scenarios must not keep every model it built (a 1000-case one grew to
gigabytes per worker)."""
_MODELS: OrderedDict = OrderedDict()


def _case_scenario(base, changes, base_dir):
    data = base
    for path, value in changes.items():
        data = scenario_data(data, path, value)
    return parse_scenario({k: v for k, v in data.items() if k != "source"}, "case", str(base_dir))


def _model(sc):
    from .steady import SteadySolver
    from .system import build_system, scenario_parameters, structure_key

    key = structure_key(sc)
    if key not in _MODELS:
        system = build_system(sc)
        _MODELS[key] = (system, SteadySolver(system))
        while len(_MODELS) > MODELS_KEPT:
            _MODELS.popitem(last=False)  # the least recently used
    _MODELS.move_to_end(key)
    system, solver = _MODELS[key]
    return system, solver, np.array(scenario_parameters(sc)[1])


def run_case(base: dict, base_dir: str, compute: str, changes: dict, turn: dict, sim: dict):
    """One case: (outputs dict, error or '', warnings, failure class or ''); never raises
    for a failed computation. The class (`FAILURES`) is the failed solve's `Status.kind`
    ("numerical", "physical", "infeasible", "interrupted"), "input" for a case whose
    scenario is not valid, "error" for an error raised inside CasADi.
    changes: {dotted scenario path: value}, and "turn.radius" for steady turns. A simulation
    case runs exactly as `towopt run` would run the case's scenario (its integrator, step,
    output interval, retries; the automatic backend choice)."""
    changes = dict(changes)
    from .integrators import integrator_from
    from .simulation import simulate
    from .steady import solve_steady, solve_steady_turn
    from .towpath import scenario_tow_path, start_position, start_velocity

    try:
        turn = {**turn, "radius": changes.pop("turn.radius", turn["radius"])}
        sc = _case_scenario(base, changes, base_dir)
        system, solver, p = _model(sc)
        # the case's own tow velocity and tow point: the cached model may come from another case
        res = solve_steady(
            system,
            start_velocity(sc),
            p=p,
            solver=solver,
            tow_point=start_position(sc),
            throw=False,
        )
        if res.ok and compute == "steady-turn":
            res = solve_steady_turn(
                system,
                turn["radius"],
                turn["direction"],
                p=p,
                solver=solver,
                straight=res,
                throw=False,
            )
        if not res.ok:
            return {}, res.message or "steady solve failed", [], res.status.kind
        if compute != "simulation":
            out: dict[str, float | None] = {
                "body_depth": res.depth,
                "layback": res.layback,
                "tension_tow_point": res.tension_tow_point,
                "tension_body": res.tension_body,
                "tow_point_declination_deg": res.tow_point_angles[0],
                "tow_point_azimuth_deg": res.tow_point_angles[1],
                # peak tension / MBL over the sections that give one; NaN when none does
                "max_utilization": max(
                    (u for u in (load.utilization for load in res.loads) if u is not None),
                    default=None,
                ),
                "body_speed_through_water": res.body_speed_through_water,
            }
            out |= dict(
                zip(("roll_deg", "pitch_deg", "yaw_deg"), np.degrees(res.body_euler), strict=True)
            )
            if compute == "steady-turn":
                out["body_turning_radius"] = res.body_turning_radius
            return out, "", res.warnings, ""
        # the case's own settings, not those of the scenario the cached model was built for;
        # (q, v) of the steady tow: the run solves for the consistent acceleration
        settings = sc.simulation
        initial = (res.q, system.translation_velocity(res.velocity))
        run = simulate(
            system,
            scenario_tow_path(sc),
            duration=sim["duration"] or settings.duration,
            dt=sim["dt"] or settings.dt,
            integrator=integrator_from(settings),
            output_every=settings.output_every,
            max_halvings=settings.max_halvings,
            accept_factor=settings.accept_factor,
            p=p,
            initial=initial,
            throw=False,
        )
        if not run.ok:
            return {}, run.message, [], run.status.kind
        summary = {spec: _summary(run, spec) for spec in sim["outputs"]}
        return summary, "", run.attrs["warnings"], ""
    except (TowoptError, RuntimeError) as exc:  # RuntimeError: raised inside CasADi's solvers
        return {}, f"{type(exc).__name__}: {exc}", [], _failure(exc)


FAILURES = ("input", "numerical", "physical", "infeasible", "interrupted", "error")
"""The classes of a failed case (`run_case`)."""


def _failure(exc: Exception) -> str:
    """The class of a failure raised as an exception."""
    if isinstance(exc, InputError):
        return "input"
    if isinstance(exc, SolveError) and exc.status is not None:
        return exc.status.kind
    return "error"


def _summary(run, spec):
    parts = spec.split(":")
    series = getattr(run, parts[-1])
    if parts[0] == "max":
        return float(np.max(series))
    if parts[0] == "min":
        return float(np.min(series))
    if parts[0] == "final":
        return float(series[-1])
    if parts[0] in ("mean", "std"):  # over the run after the wave build-up
        after = run.time >= run.attrs.get("statistics_start", run.time[0])
        return float(getattr(np, parts[0])(np.asarray(series)[after]))
    at = float(parts[1])
    if not run.time[0] <= at <= run.time[-1]:
        raise InputError(
            f"output {spec}: t = {at:g} s is outside the run (0 to {run.time[-1]:g} s)"
        )
    return float(np.interp(at, run.time, series))


def _task(args):
    index, base, base_dir, compute, changes, turn, sim = args
    t0 = time.perf_counter()
    out, error, warnings, failure = run_case(base, base_dir, compute, changes, turn, sim)
    return index, out, error, warnings, failure, time.perf_counter() - t0


def compute_cases(tasks, workers: int = 1, scheduler: str | None = None):
    """Run `run_case` on each task, yielding (index, outputs, error, warnings, failure,
    seconds) as the cases finish: in this process (workers <= 1), on `workers` local
    processes, or on a Dask cluster (`scheduler`: an address, or "local" for an in-process
    one). A task is (index, scenario mapping, base_dir, compute, changes, turn, sim), the
    arguments of `run_case`; each worker keeps the models it has built."""
    if scheduler:
        yield from _run_dask(tasks, scheduler)
    elif workers <= 1:
        yield from map(_task, tasks)
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            for future in as_completed([pool.submit(_task, t) for t in tasks]):
                yield future.result()


# --- driver -------------------------------------------------------------------------------


def run_sweep(
    sweep: Sweep,
    output: str | Path,
    workers: int = 1,
    scheduler: str | None = None,
    resume: bool = False,
    progress: bool = False,
    save_every: float = 30.0,
) -> xr.Dataset:
    """Compute the sweep's cases (those still missing with `resume`) and write `output`."""
    output = Path(output)
    status, values, errors, warned, failures = _start(sweep, output, resume)
    todo = [(i, c) for i, c in sweep.cases() if status[i] == "missing"]
    turn = sweep.spec.turn.model_dump()
    sim = sweep.spec.simulation.model_dump()
    tasks = [
        (i, sweep.base, str(sweep.base_dir), sweep.spec.compute, c, turn, sim) for i, c in todo
    ]
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(tasks), unit="case", desc="sweep", mininterval=1.0)
    last_save = time.perf_counter()
    case_times = []

    def record(result):
        nonlocal last_save
        index, out, error, warnings, failure, seconds = result
        case_times.append(seconds)
        status[index] = "failed" if error else "ok"
        errors[index] = error
        failures[index] = failure
        warned[index] = "; ".join(warnings)
        for k, v in out.items():
            values[k][index] = v
        if bar is not None:
            bar.update(1)
        if time.perf_counter() - last_save > save_every:
            _write(sweep, output, status, values, errors, warned, failures, case_times)
            last_save = time.perf_counter()

    try:
        for result in compute_cases(tasks, workers, scheduler):
            record(result)
    finally:
        if bar is not None:
            bar.close()
        ds = _write(sweep, output, status, values, errors, warned, failures, case_times)
    return ds


def _run_dask(tasks, scheduler):
    try:
        from dask.distributed import Client, LocalCluster
        from dask.distributed import as_completed as dask_completed
    except ImportError:
        raise ScenarioError(
            "--scheduler needs dask.distributed: pip install 'towopt[dask]'"
        ) from None
    if scheduler == "local":  # an in-process cluster (tests, one machine)
        with (
            LocalCluster(n_workers=1, threads_per_worker=1, processes=False) as cluster,
            Client(cluster) as client,
        ):
            for future in dask_completed(client.map(_task, tasks, pure=False)):
                yield future.result()
        return
    with Client(scheduler) as client:
        for future in dask_completed(client.map(_task, tasks, pure=False)):
            yield future.result()


def _start(sweep, output, resume):
    n = math.prod(sweep.shape)
    status = np.full(n, "missing", dtype=object)
    errors = np.full(n, "", dtype=object)
    warned = np.full(n, "", dtype=object)
    failures = np.full(n, "", dtype=object)
    values = {k: np.full(n, np.nan) for k in sweep.outputs}
    if resume and output.exists():
        from .results import load_result

        ds = load_result(output)
        if ds.attrs.get("sweep") != json.dumps(sweep.spec.model_dump(mode="json")):
            raise ScenarioError(f"{output}: was made by a different sweep; cannot resume")
        if ds.attrs.get("base_scenario") != json.dumps(sweep.base):
            raise ScenarioError(f"{output}: its base scenario has changed since; cannot resume")
        status[:] = ds["status"].values.ravel()
        errors[:] = ds["error"].values.ravel()
        if "warnings" in ds:
            warned[:] = ds["warnings"].values.ravel()
        if "failure" in ds:
            failures[:] = ds["failure"].values.ravel()
        for k in values:
            values[k][:] = ds[k].values.ravel()
    return status, values, errors, warned, failures


def _write(sweep, output, status, values, errors, warned, failures, case_times):
    dims = tuple(sweep.paths)
    coords = {}
    for path, axis in zip(sweep.paths, sweep.axes, strict=True):
        if all(isinstance(v, (int, float)) for v in axis):
            coords[path] = np.array(axis, float)
        else:  # vector values: an index coordinate, the values as an attribute
            coords[path] = xr.Variable((path,), np.arange(len(axis)), {"values": json.dumps(axis)})
    data = {
        k: (dims, v.reshape(sweep.shape), {"units": UNITS.get(k.split(":")[-1], "")})
        for k, v in values.items()
    }
    data["status"] = (dims, status.astype(str).reshape(sweep.shape))
    data["error"] = (dims, errors.astype(str).reshape(sweep.shape))
    data["warnings"] = (dims, warned.astype(str).reshape(sweep.shape))  # "; "-joined
    data["failure"] = (dims, failures.astype(str).reshape(sweep.shape))  # FAILURES, or ""
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update(
        {
            "kind": "towopt sweep",
            "name": sweep.spec.name,
            "compute": sweep.spec.compute,
            "sweep": json.dumps(sweep.spec.model_dump(mode="json")),
            "base_scenario": json.dumps(sweep.base),
            "model_settings": json.dumps(model_settings(sweep.scenario)),
            "cases": int(status.size),
            "ok": int(np.sum(status == "ok")),
            "failed": int(np.sum(status == "failed")),
            "missing": int(np.sum(status == "missing")),
            "warned": int(np.sum(warned != "")),
            "median_case_seconds": float(np.median(case_times)) if case_times else 0.0,
            "max_tension_limit": sweep.spec.limits.max_tension or 0.0,
            "max_depth_limit": sweep.spec.limits.max_depth or 0.0,
        }
    )
    write_dataset(ds, output)
    return ds
