"""Compile CasADi Functions to C and load them back, with an on-disk cache (docs/model.md §11).

`compiled(functions)` generates C with CasADi's code generator, compiles it with the system C
compiler into a shared library in a cache folder keyed by a hash of the source, the flags and
the CasADi version, and loads the Functions back with `casadi.external`. The second time the
same model is compiled the library is reused. The cache is `$TOWOPT_CACHE` or
`~/.cache/towopt`. Used by the simulator's compiled backend and by `towopt codegen`.
"""

import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import casadi as ca

from .errors import CompilerError

FLAGS = ("-O1", "-fPIC", "-shared")
"""-O1: for large straight-line SX code gcc -O2 compiles ~7x slower for little gain."""
SX_CODEGEN_ELEMENTS = 60
"""Models with more elements are generated from the MX map graph (one element Function and
its derivatives, compiled in seconds at any size) instead of the flat SX expansion, whose
C grows with the model (10 s of gcc at 50 elements, out of memory near 1000). Not the same
threshold as `system.SX_SOLVER_ELEMENTS`, which is about evaluation in CasADi's VM."""


def cache_dir() -> Path:
    return Path(os.environ.get("TOWOPT_CACHE", Path.home() / ".cache" / "towopt"))


def find_compiler() -> str | None:
    """The C compiler to use: $CC, else cc, gcc or clang on the PATH."""
    for name in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def expand_for(system) -> bool:
    """Whether generated code should come from the SX expansion (small models)."""
    return system.layout.n_elements <= SX_CODEGEN_ELEMENTS


def generate_source(functions: list[ca.Function], module: str) -> str:
    """C source defining the Functions (CasADi's calling convention)."""
    cg = ca.CodeGenerator(f"{module}.c", {"with_header": False})
    for f in functions:
        cg.add(f)
    return cg.dump()


def compiled(functions: list[ca.Function], module: str = "towopt_model") -> dict:
    """The Functions compiled to C and loaded back, by name (cached on disk)."""
    cc = find_compiler()
    if cc is None:
        raise CompilerError(
            "no C compiler found (set CC, or install gcc): needed for the "
            "compiled backend; use backend='vm' instead"
        )
    source = generate_source(functions, module)
    version = ca.__version__  # type: ignore[attr-defined]  # set at import; casadi.pyi omits it
    key = hashlib.sha256("\0".join([source, *FLAGS, version]).encode()).hexdigest()[:20]
    folder = cache_dir() / key
    library = folder / f"{module}.so"
    if not library.exists():
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=folder) as tmp:
            c_file = Path(tmp) / f"{module}.c"
            c_file.write_text(source)
            out = Path(tmp) / f"{module}.so"
            run = subprocess.run(
                [cc, *FLAGS, str(c_file), "-o", str(out), "-lm"], capture_output=True, text=True
            )
            if run.returncode != 0:
                raise CompilerError(f"compiling {module} failed: {run.stderr[-2000:]}")
            os.replace(out, library)  # atomic: concurrent compiles of one model are safe
    return {f.name(): ca.external(f.name(), str(library)) for f in functions}
