"""C code generation and a compile cache for CasADi Functions (MODEL.md 11).

`compiled(functions)` generates C for the Functions with CasADi's code generator, compiles it
with the system C compiler into a shared library in a cache folder keyed by a hash of the
source and flags, and loads the Functions back with `casadi.external`. The second time the
same model is compiled, the library is reused. The cache is `$TOWOPT_CACHE` or
`~/.cache/towopt`.
"""

import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import casadi as ca

FLAGS = ("-O1", "-fPIC", "-shared")
"""-O1: for large straight-line SX code gcc -O2 compiles ~7x slower for little gain."""


class CompilerError(RuntimeError):
    """No C compiler, or the compile failed."""


def cache_dir() -> Path:
    return Path(os.environ.get("TOWOPT_CACHE", Path.home() / ".cache" / "towopt"))


def find_compiler() -> str | None:
    """The C compiler to use: $CC, else cc, gcc or clang on the PATH."""
    for name in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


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
        raise CompilerError("no C compiler found (set CC, or install gcc): needed for the "
                            "compiled backend; use backend='vm' instead")  # fmt: skip
    source = generate_source(functions, module)
    key = hashlib.sha256("\0".join([source, *FLAGS, ca.__version__]).encode()).hexdigest()[:20]
    folder = cache_dir() / key
    library = folder / f"{module}.so"
    if not library.exists():
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=folder) as tmp:
            c_file = Path(tmp) / f"{module}.c"
            c_file.write_text(source)
            out = Path(tmp) / f"{module}.so"
            run = subprocess.run([cc, *FLAGS, str(c_file), "-o", str(out), "-lm"],
                                 capture_output=True, text=True)  # fmt: skip
            if run.returncode != 0:
                raise CompilerError(f"compiling {module} failed: {run.stderr[-2000:]}")
            os.replace(out, library)  # atomic: concurrent compiles of one model are safe
    return {f.name(): ca.external(f.name(), str(library)) for f in functions}
