"""Simulation results: the in-memory result object and its NetCDF file (docs/model.md §8)."""

import contextlib
import json
import os
import tempfile
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from .errors import InputError, OutputError, SimulationError, Solved, Status
from .evaluation import evaluate_samples
from .frames import lead_angles
from .loads import tension_statistics
from .towpath import states_at

if TYPE_CHECKING:
    import xarray as xr

UNITS = {
    "body_position": "m",
    "body_depth": "m",
    "body_euler": "deg",
    "body_velocity": "m/s",
    "tension_tow_point": "N",
    "tension_body": "N",
    "tow_point_force": "N",
    "body_force": "N",
    "tow_point_declination": "deg",
    "tow_point_azimuth": "deg",
    "element_tension": "N",
    "node_position": "m",
    "tow_point_position": "m",
    "tow_point_velocity": "m/s",
    "cable_length": "m",
    "state_q": "m, rad",
    "state_v": "m/s, rad/s",
    "state_a": "m/s^2, rad/s^2",
}


@dataclass
class SimulationResult(Solved):
    """Output samples of a run; positions global [m], Z down, angles in rad.

    `status` is not SUCCESS (and `complete` False) when the run stopped early (`message`
    says why); every sample up to the stop is kept.
    """

    error: ClassVar[type[SimulationError]] = SimulationError

    time: np.ndarray  # [n] s
    q: np.ndarray  # [n, nq] generalized coordinates
    v: np.ndarray  # [n, nq]
    a: np.ndarray  # [n, nq] (for generalized-alpha: the algorithm's acceleration variable)
    nodes: np.ndarray  # [n, N+1, 3] m
    element_tension: np.ndarray  # [n, N] element tensions EA eps, N
    tow_point_force: np.ndarray  # [n, 3] N, the cable's pull on the tow point, global
    body_force: np.ndarray  # [n, 3] N, the cable's pull on the body (anchor), global
    body_position: np.ndarray  # [n, 3] m
    body_euler: np.ndarray  # [n, 3] rad (roll, pitch, yaw)
    body_velocity: np.ndarray  # [n, 3] m/s
    tow_point: np.ndarray  # [n, 3] m
    tow_point_velocity: np.ndarray  # [n, 3] m/s
    cable_length: np.ndarray  # [n] m, unstretched, tow point to body (a winch changes it)
    status: Status = Status.SUCCESS
    message: str = ""
    attrs: dict = field(default_factory=dict)

    @property
    def complete(self) -> bool:
        """The run reached its duration."""
        return self.ok

    @property
    def body_depth(self) -> np.ndarray:
        return self.body_position[:, 2]

    @property
    def tension_tow_point(self) -> np.ndarray:
        """|tow_point_force| [n, N] (docs/model.md §8.3)."""
        return np.linalg.norm(self.tow_point_force, axis=-1)

    @property
    def tension_body(self) -> np.ndarray:
        """|body_force| [n, N]."""
        return np.linalg.norm(self.body_force, axis=-1)

    @property
    def tow_point_angles(self) -> tuple[np.ndarray, np.ndarray]:
        """(declination below the horizontal, azimuth as a relative bearing from the ship's
        course over ground: 180 dead astern) [n, deg] of the cable's pull at the tow point."""
        return lead_angles(self.tow_point_force, self.tow_point_velocity)

    def statistics(self, start: float | None = None, snap_threshold=None) -> dict:
        """Tension and heave statistics after `start` [s] (default: the end of the wave
        build-up, `statistics_start`), see `loads.tension_statistics`."""
        start = self.attrs.get("statistics_start", self.time[0]) if start is None else start
        return tension_statistics(
            self.time,
            self.tension_tow_point,
            self.element_tension,
            self.body_depth,
            self.tow_point[:, 2],
            start=start,
            snap_threshold=snap_threshold,
        )

    def _contents(self) -> tuple[dict, dict, dict]:
        """(variables, coordinates, attributes) of the saved layout: name -> (dims, values,
        attrs) for the first two (coordinates time [s], node, element, xyz, angle)."""
        n_nodes = self.nodes.shape[1]
        values = {
            "body_position": (("time", "xyz"), self.body_position),
            "body_depth": (("time",), self.body_depth),
            "body_euler": (("time", "angle"), np.degrees(self.body_euler)),
            "body_velocity": (("time", "xyz"), self.body_velocity),
            "tension_tow_point": (("time",), self.tension_tow_point),
            "tension_body": (("time",), self.tension_body),
            "tow_point_force": (("time", "xyz"), self.tow_point_force),
            "body_force": (("time", "xyz"), self.body_force),
            "tow_point_declination": (("time",), self.tow_point_angles[0]),
            "tow_point_azimuth": (("time",), self.tow_point_angles[1]),
            "element_tension": (("time", "element"), self.element_tension),
            "node_position": (("time", "node", "xyz"), self.nodes),
            "tow_point_position": (("time", "xyz"), self.tow_point),
            "tow_point_velocity": (("time", "xyz"), self.tow_point_velocity),
            "cable_length": (("time",), self.cable_length),
            "state_q": (("time", "q"), self.q),
            "state_v": (("time", "q"), self.v),
            "state_a": (("time", "q"), self.a),
        }
        variables = {
            k: (d, np.asarray(v, float), {"units": UNITS[k]}) for k, (d, v) in values.items()
        }
        coords = {
            "time": (("time",), np.asarray(self.time, float), {"units": "s"}),
            "node": (("node",), np.arange(n_nodes, dtype=COORDINATES["node"]), {}),
            "element": (("element",), np.arange(n_nodes - 1, dtype=COORDINATES["element"]), {}),
            "xyz": (("xyz",), np.array(["x", "y", "z"], dtype=COORDINATES["xyz"]), {}),
            "angle": (("angle",), np.array(["roll", "pitch", "yaw"], COORDINATES["angle"]), {}),
        }
        attrs = {
            "complete": int(self.complete),
            "status": self.status.value,
            "message": self.message,
            "frame": "global: X forward, Y starboard, Z down; start: tow_point_position[0]",
            **{k: _attribute(v) for k, v in self.attrs.items()},
        }
        return variables, coords, attrs

    def to_dataset(self) -> "xr.Dataset":
        """xarray Dataset with coordinates time [s], node, element, xyz, angle."""
        import xarray as xr

        variables, coords, attrs = self._contents()
        return xr.Dataset(variables, coords=coords, attrs=attrs)

    @classmethod
    def from_dataset(cls, ds: "xr.Dataset") -> "SimulationResult":
        """The result a saved file holds (see `to_dataset`)."""
        meta = ("complete", "status", "message", "frame")
        attrs = {k: v for k, v in ds.attrs.items() if k not in meta}
        for key in ("warnings", "sections", "statistics"):  # written as JSON
            if isinstance(attrs.get(key), str):
                attrs[key] = json.loads(attrs[key])
        missing = [k for k in ("tow_point_force", "body_force", "cable_length") if k not in ds]
        if missing:
            raise InputError(
                f"results file lacks {', '.join(missing)} (written by an earlier towopt): "
                "run it again"
            )
        complete = bool(ds.attrs.get("complete", 1))
        status = Status(ds.attrs.get("status", "success" if complete else "interrupted"))
        return cls(
            time=ds["time"].values,
            q=ds["state_q"].values,
            v=ds["state_v"].values,
            a=ds["state_a"].values,
            nodes=ds["node_position"].values,
            element_tension=ds["element_tension"].values,
            tow_point_force=ds["tow_point_force"].values,
            body_force=ds["body_force"].values,
            body_position=ds["body_position"].values,
            body_euler=np.radians(ds["body_euler"].values),
            body_velocity=ds["body_velocity"].values,
            tow_point=ds["tow_point_position"].values,
            tow_point_velocity=ds["tow_point_velocity"].values,
            cable_length=ds["cable_length"].values,
            status=status,
            message=str(ds.attrs.get("message", "")),
            attrs=attrs,
        )

    def followed_by(self, later: "SimulationResult") -> "SimulationResult":
        """This run continued by `later`, which starts at this run's last sample."""
        join = {}
        for name in (
            "time",
            "q",
            "v",
            "a",
            "nodes",
            "element_tension",
            "tow_point_force",
            "body_force",
            "body_position",
            "body_euler",
            "body_velocity",
            "tow_point",
            "tow_point_velocity",
            "cable_length",
        ):
            join[name] = np.concatenate([getattr(self, name), getattr(later, name)[1:]])
        attrs = {**self.attrs, **later.attrs, "resumed_at": float(self.time[-1])}
        for key in ("steps", "halvings", "replayed_chunks", "steps_above_tolerance", "wall_time"):
            if key in self.attrs and key in later.attrs:  # counts of the whole run
                attrs[key] = self.attrs[key] + later.attrs[key]
        if "warnings" in self.attrs and "warnings" in later.attrs:  # both parts' findings
            both = self.attrs["warnings"] + later.attrs["warnings"]
            attrs["warnings"] = list(dict.fromkeys(both))
        if "sections" in self.attrs and "sections" in later.attrs:  # the whole run's peaks
            attrs["sections"] = [
                a if a["max_tension"] >= b["max_tension"] else b
                for a, b in zip(self.attrs["sections"], later.attrs["sections"], strict=True)
            ]
        if "max_step_residual" in self.attrs and "max_step_residual" in later.attrs:
            attrs["max_step_residual"] = max(
                self.attrs["max_step_residual"], later.attrs["max_step_residual"]
            )
        whole = SimulationResult(**join, status=later.status, message=later.message, attrs=attrs)
        if "statistics" in attrs:  # of the whole run, with the first part's start and threshold
            stats = self.attrs.get("statistics", attrs["statistics"])
            attrs["statistics"] = whole.statistics(stats["start"], stats["snap_threshold"])
        return whole

    def write(self, path: str | Path) -> Path:
        """Write NetCDF atomically: a temporary file in the same folder, then renamed. Written
        with h5py (`netcdf.NetCDFWriter`; xarray reads it as `to_dataset`: building the
        Dataset would cost most of a short run's time, its array-type detection imports dask)."""
        variables, coords, attrs = self._contents()

        def dump(tmp: Path) -> None:
            from .netcdf import NetCDFWriter

            sizes = {"q": self.q.shape[1]} | {k: len(v) for k, (_, v, _) in coords.items()}
            with NetCDFWriter(tmp, _dimensions(sizes)) as f:
                for name, (dims, data, meta) in {**coords, **variables}.items():
                    f.variable(name, dims, meta, data=data)
                f.attributes(attrs)

        return _atomic(path, dump)

    def save(self, path: str | Path) -> Path:
        """`write`, never losing the result: if `path` cannot be written, the result goes to
        a rescue file (`rescue_path`) and OutputError says where and carries it."""
        try:
            return self.write(path)
        except OSError as exc:
            rescued = self.write(rescue_path(path))
            raise OutputError(
                f"{path}: cannot write the results ({exc.strerror or exc}); they were saved "
                f"to {rescued}",
                self,
            ) from None


NETCDF_SUFFIXES = (".nc", ".nc4", ".h5")
FIGURE_SUFFIXES = (".png", ".pdf", ".svg", ".jpg", ".jpeg", ".eps", ".tif", ".tiff", ".webp")


def check_output_file(path: str | Path, what: str, inputs=(), suffixes=()) -> Path:
    """The file an output will go to, checked before anything is computed: not a folder,
    not one of the `inputs`, with an allowed suffix, in a folder that exists (or can be
    made) and can be written; OutputError naming the file and the rule otherwise. An
    existing output file is replaced (as `-o` does everywhere)."""
    p = Path(path)
    if p.is_dir():
        raise OutputError(f"{what} {p}: is a folder; give a file name")
    if suffixes and p.suffix.lower() not in suffixes:
        raise OutputError(f"{what} {p}: needs one of the suffixes {', '.join(suffixes)}")
    for source in inputs:
        if p.exists() and Path(source).exists() and p.samefile(source):
            raise OutputError(f"{what} {p}: is an input file; refusing to overwrite it")
    _check_folder(p.parent, f"{what} {p}")
    return p


def check_output_folder(path: str | Path, what: str) -> Path:
    """A folder outputs will go to, checked (and made) before anything is computed."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise OutputError(f"{what} {p}: is a file; give a folder")
    _check_folder(p, f"{what} {p}")
    return p


def _check_folder(folder: Path, what: str) -> None:
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        raise OutputError(f"{what}: cannot write in {folder} ({exc.strerror or exc})") from None


def rescue_path(path: str | Path) -> Path:
    """Where a result goes when its own file cannot be written: the temporary folder."""
    name = f"towopt-rescued-{Path(path).stem}-{os.getpid()}-{uuid.uuid4().hex[:6]}.nc"
    return Path(tempfile.gettempdir()) / name


def write_dataset(ds: "xr.Dataset", path: str | Path) -> Path:
    """An xarray Dataset written to NetCDF (h5netcdf) atomically."""
    return _atomic(path, lambda tmp: ds.to_netcdf(tmp, engine="h5netcdf"))


def write_text(path: str | Path, text: str) -> Path:
    """A text file written atomically (never left half written)."""
    return _atomic(path, lambda tmp: Path(tmp).write_text(text))


def _attribute(value):
    """A result attribute as NetCDF holds it: text and numbers as they are, a boolean as 0 or
    1 (NetCDF has no boolean), anything else as JSON."""
    if isinstance(value, bool | np.bool_):
        return int(value)
    return value if isinstance(value, str | int | float | np.generic) else json.dumps(value)


COORDINATES = {
    "time": np.float64,
    "node": np.int64,
    "element": np.int64,
    "xyz": object,
    "angle": object,
}
"""The coordinate variables of a run's file (`SimulationResult._contents`) and their types.
Its other dimension, `q`, has none."""


def _dimensions(sizes: dict[str, int]) -> dict[str, tuple[int, Any]]:
    """A run file's dimensions for `NetCDFWriter`: sizes by name, with the coordinates' types."""
    return {name: (size, COORDINATES.get(name)) for name, size in sizes.items()}


STREAMED = {
    "state_q": ("q", ("time", "q")),
    "state_v": ("v", ("time", "q")),
    "state_a": ("a", ("time", "q")),
    "node_position": ("nodes", ("time", "node", "xyz")),
    "element_tension": ("element_tension", ("time", "element")),
}
"""The variables a streamed run writes as it goes (`RunFile`): file name -> (the result's
field, dimensions). The rest of the layout is written at the run's end."""
COPY_ROWS = 256
"""Samples per copy when a stopped run's file is trimmed (`RunFile`): bounded memory."""


class RunFile:
    """A run's NetCDF file written as the run goes (docs/model.md §8.2): the per-sample fields
    (STREAMED) block by block, into a temporary file in the output's folder sized for the
    run's `capacity` samples; `finish` adds the rest of `SimulationResult.write`'s layout
    and renames the file to `path`, trimmed to the samples a run that stopped short took."""

    def __init__(self, path: str | Path, capacity: int, n_elements: int, nq: int):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.tmp = _temporary(self.path)
        self.count = 0
        self.sizes = {"q": nq, "time": capacity, "node": n_elements + 1, "element": n_elements}
        self.file = self._opened()

    def append(self, fields: dict[str, np.ndarray]):
        """The next samples: the result's fields of STREAMED [m, ...] by field name."""
        m = len(fields["q"])
        for name, (key, _) in STREAMED.items():
            self.file.file[name][self.count : self.count + m] = fields[key]
        self.count += m

    def finish(self, result: "SimulationResult") -> Path:
        """Write the rest of `result`'s layout (its STREAMED fields are what was appended:
        they are not read) and rename the file to `path`; OSError if it cannot be."""
        n = len(result.time)
        if n < self.sizes["time"]:  # stopped short: the samples taken, copied block by block
            self._trimmed(n)
        variables, coords, attrs = result._contents()
        for name, (dims, data, meta) in {**coords, **variables}.items():
            if name not in STREAMED:
                self.file.variable(name, dims, meta, data=data)
        self.file.attributes(attrs)
        self.file.close()
        os.replace(self.tmp, self.path)
        return self.path

    def rescue(self) -> Path:
        """The finished file moved to a rescue file (`rescue_path`), when `path` refused it."""
        import shutil

        return Path(shutil.move(self.tmp, rescue_path(self.path)))

    def discard(self):
        """Close and delete the temporary file (a run that ended in an unexpected error)."""
        with contextlib.suppress(Exception):
            self.file.close()
        if os.path.exists(self.tmp):
            os.unlink(self.tmp)

    def _opened(self):
        """A new file at `tmp` with the dimensions of `sizes` and the STREAMED variables."""
        from .netcdf import NetCDFWriter

        f = NetCDFWriter(self.tmp, _dimensions(self.sizes | {"xyz": 3, "angle": 3}))
        for name, (_, dims) in STREAMED.items():
            f.variable(name, dims, {"units": UNITS[name]}, dtype=np.float64)
        return f

    def _trimmed(self, n: int):
        """The file remade with its first n samples (copied COPY_ROWS at a time)."""
        old, old_tmp = self.file, self.tmp
        self.tmp = _temporary(self.path)
        self.sizes["time"] = n
        self.file = self._opened()
        for name in STREAMED:
            for start in range(0, n, COPY_ROWS):
                rows = slice(start, min(start + COPY_ROWS, n))
                self.file.file[name][rows] = old.file[name][rows]
        old.close()
        os.unlink(old_tmp)


def mapped(path: str | Path) -> dict[str, np.ndarray]:
    """The STREAMED fields of a run file, mapped from the file (read-only, read on use: a
    long run's result without its samples in memory), by the result's field name."""
    import h5py

    with h5py.File(path, "r") as f:
        where = {name: (f[name].id.get_offset(), f[name].shape) for name in STREAMED}
    return {
        STREAMED[name][0]: np.memmap(path, mode="r", dtype="<f8", offset=offset, shape=shape)
        for name, (offset, shape) in where.items()
    }


def _temporary(path: Path) -> Path:
    return path.parent / f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp"


def _atomic(path: str | Path, dump) -> Path:
    """dump(tmp) writes a temporary file in path's folder, then renamed to path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _temporary(path)
    try:
        dump(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def load_result(path: str | Path) -> "xr.Dataset":
    """Open a saved run (fully loaded, file closed)."""
    import xarray as xr

    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return ds.load()


def observe_samples(system, time, q, v, a, tow_function, p, observe=None) -> dict:
    """Derived outputs at the samples: nodes, tensions, end forces, body position, attitude,
    velocity; tow_function: t -> (x, v, a) of the tow point (a TowPath's function, or its
    compiled twin); p [n_p] (None: the system's), or one column per sample [n_p, n] (a
    schedule); observe: `System.observe` or its compiled twin (default: the system's, SX
    where it prefers SX). Evaluated into arrays that become the result's
    (`evaluate_samples`, a block of samples at a time)."""
    n = len(time)
    tow = states_at(tow_function, time)
    p = system.parameters if p is None else np.asarray(p, float)
    sections = range(len(system.scenario.cable.sections))
    rows = [system.parameter_index(f"cable.sections.{s}.length") for s in sections]
    length = np.broadcast_to(np.sum(p[rows], axis=0), (n,))
    if system.layout.winch:  # a tension winch: the length is a coordinate
        length = np.asarray(q)[:, system.layout.winch_index]
    if observe is None:
        observe = system.observe_sx if system.prefers_sx else system.observe
    inputs = {"q": q, "v": v, "a": a, "tow": tow, "p": p.T}  # p.T: [n, n_p] or [n_p]
    values = evaluate_samples(observe, n, [inputs[name] for name in observe.name_in()])
    obs = dict(zip(observe.name_out(), values, strict=True))
    lay = system.layout
    return {
        "nodes": obs["nodes"].reshape(n, lay.n_elements + 1, 3),
        "element_tension": obs["tension"],
        "tow_point_force": obs["tow_point_force"],
        "body_force": obs["body_force"],
        "body_position": obs["body_position"],
        "body_euler": obs["body_euler"],
        "body_velocity": lay.body_velocity(v),
        "tow_point": tow[:, :3],
        "tow_point_velocity": tow[:, 3:6],
        "cable_length": np.array(length, float),
    }
