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
from collections.abc import Callable
from pathlib import Path

import casadi as ca

from .errors import CompilerError

FLAGS = ("-Og", "-fPIC", "-shared")
"""-Og: gcc's time grows fast with the size of straight-line SX code (-O2 ~7x -O1). Measured
on the compiled stepper (studies/benchmarks, by hand): -Og compiles in 2.3 s against -O1's
3.3 s at 12 elements (2.7 against 3.8 s at 120), and its steps run 5-10 % slower; -O0
compiles in 1.6 s but runs 1.7-3x slower."""
SX_CODEGEN_ELEMENTS = 20
"""Models with more elements are generated from the MX map graph (one element Function and
its derivatives, compiled in seconds at any size) instead of the flat SX expansion, whose
C grows with the model and gcc's time faster (4 s at 12 elements, 10 s at 24, 32 s at 60;
out of memory near 1000). Not the same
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
    source = generate_source(functions, module)
    library = library_for([source], module, lambda: source)
    return {f.name(): ca.external(f.name(), str(library)) for f in functions}


def cached_library(key: list[str], module: str) -> Path:
    """Where the shared library of `key` (strings that fix the source) is cached: a folder
    named by a hash of the key, the compiler flags and CasADi's version (it may not exist)."""
    version = ca.__version__  # type: ignore[attr-defined]  # set at import; casadi.pyi omits it
    digest = hashlib.sha256("\0".join([*key, *FLAGS, version]).encode()).hexdigest()[:20]
    return cache_dir() / digest / f"{module}.so"


def library_for(key: list[str], module: str, source: Callable[[], str]) -> Path:
    """The shared library cached under `key` (strings that fix the source; the flags and
    CasADi's version are added), compiled from source() only when it is not there yet."""
    cc = find_compiler()
    if cc is None:
        raise CompilerError(
            "no C compiler found (set CC, or install gcc): needed for the "
            "compiled backend; use backend='vm' instead"
        )
    library = cached_library(key, module)
    folder = library.parent
    if not library.exists():
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=folder) as tmp:
            c_file = Path(tmp) / f"{module}.c"
            c_file.write_text(source())
            out = Path(tmp) / f"{module}.so"
            run = subprocess.run(
                [cc, *FLAGS, str(c_file), "-o", str(out), "-lm"], capture_output=True, text=True
            )
            if run.returncode != 0:
                raise CompilerError(f"compiling {module} failed: {run.stderr[-2000:]}")
            os.replace(out, library)  # atomic: concurrent compiles of one model are safe
    return library


def package_digest() -> str:
    """A hash of towopt's own source (its modules and C templates): part of every cache key
    that is not the generated source itself, so a changed model law is never served an old
    library."""
    root = Path(__file__).parent
    files = sorted([*root.glob("*.py"), *(root / "templates").glob("*")])
    return hashlib.sha256(b"".join(f.read_bytes() for f in files)).hexdigest()
