"""Numeric evaluation of a CasADi Function over many samples, straight into numpy arrays.

Calling a Function from Python converts every numpy input to a DM and every DM output back:
for the simulator's samples (the tow point's states of a block of steps, a run's outputs)
those copies cost about ten times the evaluation itself. `evaluate_samples` maps the Function
over the samples and evaluates it on numpy memory through CasADi's buffer interface instead.
"""

import functools
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # the Functions come from the caller: casadi is not imported here
    import casadi as ca


BLOCK = 256
"""Samples per evaluation of the mapped Function: CasADi's map holds work memory for each
of its samples (about 30 KB a sample for a 240-element model's outputs), so blocks bound it
whatever the number of samples."""


def evaluate_samples(f: "ca.Function", n: int, inputs: Sequence[np.ndarray]) -> list[np.ndarray]:
    """f at n samples: inputs[i] is [n, f.numel_in(i)] (one row per sample, each row the
    input in CasADi's column-major order) or a 1-D array of f.numel_in(i) values shared by
    every sample (inputs must be dense). Returns, per output, [n, f.numel_out(k)] (dense,
    each row column-major), as `f.map(n)` would give them; evaluated BLOCK samples at a
    time, each block's rows in place."""
    if len(inputs) != f.n_in():
        raise ValueError(f"{f.name()} takes {f.n_in()} inputs, not {len(inputs)}")
    shared = tuple(i for i, x in enumerate(inputs) if np.ndim(x) == 1)
    held = []  # C-contiguous float64: the memory the buffers point into
    for i, x in enumerate(inputs):
        if not f.sparsity_in(i).is_dense():
            raise ValueError(f"{f.name()}: input {f.name_in(i)} is sparse")
        shape = (f.numel_in(i),) if i in shared else (n, f.numel_in(i))
        if np.shape(x) != shape:  # a transposed one would fit a reshape and scramble
            raise ValueError(f"{f.name()}: input {f.name_in(i)} is {np.shape(x)}, not {shape}")
        held.append(np.ascontiguousarray(x, float))
    outputs = [np.empty((n, f.nnz_out(k))) for k in range(f.n_out())]
    buffers: dict[int, tuple] = {}  # by block size: at most two (whole blocks, the last)
    for start in range(0, n, BLOCK):
        rows = slice(start, min(start + BLOCK, n))
        m = rows.stop - rows.start
        if m not in buffers:
            buffers[m] = _mapped(f, m, shared).buffer()
        buffer, evaluate = buffers[m]
        for i, w in enumerate(held):
            part = w if i in shared else w[rows]
            buffer.set_arg(i, part.reshape(-1).data)  # its size: the view's
        for k, w in enumerate(outputs):
            buffer.set_res(k, w[rows].reshape(-1).data)
        evaluate()
        if buffer.ret():  # as CasADi's own call reports a failed evaluation
            raise RuntimeError(f"{f.name()} failed in samples {start} to {rows.stop - 1}")
    dense = []
    for k, w in enumerate(outputs):
        sparsity = f.sparsity_out(k)
        if not sparsity.is_dense():  # the structural nonzeros in their places
            full = np.zeros((n, sparsity.numel()))
            full[:, sparsity.find()] = w
            w = full
        dense.append(w)
    return dense


@functools.lru_cache(maxsize=32)
def _mapped(f: "ca.Function", n: int, shared: tuple[int, ...]) -> "ca.Function":
    """f mapped over n samples, the `shared` inputs not repeated (kept: mapping a compiled
    Function takes milliseconds, and a run maps the same ones block after block)."""
    return f.map(f"{f.name()}_samples", "serial", n, list(shared), [])
