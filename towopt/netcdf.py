"""NetCDF-4 files written with h5py directly (docs/model.md §8.2): the HDF5 layout netCDF-C
defines and h5netcdf, xarray and netCDF4 read. Each dimension is an HDF5 dimension scale:
its coordinate variable, or a placeholder dataset named as netCDF-C names one; every
variable is attached to the scales of its dimensions and carries `_Netcdf4Coordinates`,
every scale `_Netcdf4Dimid`. Results are read back with xarray (`results.load_result`).

Why not h5netcdf's writer: its bookkeeping (it looks every dimension up again for each
variable) took ~0.1 s for the 23 variables of a run's file, most of a short run's whole write
(issue "speed", studies/benchmarks/RESULTS.md); the layout written here is the one it writes."""

from pathlib import Path
from typing import Any

import numpy as np

PLACEHOLDER = "This is a netCDF dimension but not a netCDF variable.{:10d}"
"""The NAME of the scale of a dimension without a coordinate variable (netCDF-C's)."""


class NetCDFWriter:
    """A new NetCDF-4 file at `path` with `dimensions`: name -> (size, the dtype of its
    coordinate variable, or None for a dimension without one). Coordinate variables are
    created with their dimensions (their values written by `variable` later); the other
    variables by `variable`. Use as a context manager, or `close`."""

    def __init__(self, path: str | Path, dimensions: dict[str, tuple[int, Any]]):
        import h5py

        self.sizes = {name: size for name, (size, _) in dimensions.items()}
        self.ids = {name: np.int32(k) for k, name in enumerate(dimensions)}
        self.coordinates = {name for name, (_, dtype) in dimensions.items() if dtype is not None}
        self.file = h5py.File(path, "w", track_order=True)
        try:
            versions = f"hdf5={h5py.version.hdf5_version},h5py={h5py.__version__}"
            self.file.attrs["_NCProperties"] = np.bytes_(f"version=2,towopt=1,{versions}")
            for name, (size, dtype) in dimensions.items():
                if dtype is None:  # netCDF-C's placeholder: no values are ever written
                    scale = self.file.create_dataset(name, (size,), ">f4", track_order=True)
                    scale.make_scale(PLACEHOLDER.format(size))
                else:
                    scale = self._dataset(name, (size,), np.dtype(dtype))
                    scale.make_scale(name)
                scale.attrs["_Netcdf4Dimid"] = self.ids[name]
        except BaseException:
            self.file.close()
            raise

    def _dataset(self, name: str, shape, kind: np.dtype, data=None):
        """A contiguous dataset (memory-mappable: `results.mapped`): floats filled with NaN
        (and `_FillValue` NaN, as xarray writes them), text as variable-length strings;
        TypeError for booleans (NetCDF has no such type: write 0 and 1)."""
        import h5py

        if kind.kind == "b":
            raise TypeError(f"NetCDF variable {name}: booleans have no NetCDF type")
        if kind.kind in "OUS":
            return self.file.create_dataset(
                name, shape, h5py.string_dtype(), data=_stored(data), track_order=True
            )
        fill = np.nan if kind.kind == "f" else None
        ds = self.file.create_dataset(
            name, shape, kind, data=data, fillvalue=fill, track_order=True
        )
        if fill is not None:
            ds.attrs["_FillValue"] = np.array([fill], kind)
        return ds

    def variable(self, name: str, dims, attrs: dict, data=None, dtype=None):
        """The variable `name` over `dims`, its values `data` (or none yet, of `dtype`:
        written later by slicing `file[name]`) and its attributes."""
        if name in self.coordinates:  # made with its dimension: its values now
            ds = self.file[name]
            if data is not None:
                ds[...] = _stored(data)
        else:
            kind = np.asarray(data).dtype if data is not None else np.dtype(dtype)
            ds = self._dataset(name, tuple(self.sizes[d] for d in dims), kind, data)
            for axis, dim in enumerate(dims):
                ds.dims[axis].attach_scale(self.file[dim])
        ds.attrs["_Netcdf4Coordinates"] = np.array([self.ids[d] for d in dims], np.int32)
        set_attributes(ds, attrs)
        return ds

    def attributes(self, attrs: dict):
        """The file's global attributes (`set_attributes`)."""
        set_attributes(self.file, attrs)

    def close(self):
        self.file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _stored(data):
    """Values as h5py stores them: numpy text (fixed-width) as Python strings (h5py writes
    those, variable-length); anything else as it is."""
    if data is not None and np.asarray(data).dtype.kind in "US":
        return np.asarray(data, dtype=object)
    return data


def set_attributes(obj, attrs: dict):
    """Attributes as netCDF-C writes them: text as strings, a number as a one-element array;
    TypeError for a boolean (NetCDF has none: write 0 and 1)."""
    for key, value in attrs.items():
        if isinstance(value, bool | np.bool_):
            raise TypeError(f"NetCDF attribute {key}: booleans have no NetCDF type")
        obj.attrs[key] = value if isinstance(value, str) else np.atleast_1d(value)
