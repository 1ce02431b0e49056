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
import numpy as np

FLAGS = ("-O1", "-fPIC", "-shared")
EXPAND_LIMIT = 60
"""Models with more elements are generated from the MX map graph (one element Function and
its derivatives, compiled in seconds at any size) instead of the flat SX expansion, whose
C grows with the model (10 s of gcc at 50 elements, out of memory near 1000)."""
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


def expand_for(system) -> bool:
    """Whether generated code should come from the SX expansion (small models)."""
    return system.layout.n_elements <= EXPAND_LIMIT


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
    key = hashlib.sha256("\0".join([source, *FLAGS, ca.__version__]).encode()).hexdigest()[:20]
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


TEMPLATES = Path(__file__).parent / "templates"


def c_string(text: str, limit: int = 80) -> str:
    """Text safe inside a C string literal, a comment and a Makefile: letters, digits and
    a few punctuation marks; everything else becomes '_' (quotes, backslashes, newlines,
    '$', ';', '*/' cannot pass)."""
    safe = "".join(c if c.isalnum() or c in " ._,()+-=" else "_" for c in text)
    return safe[:limit]


def _array(name: str, values) -> str:
    body = ", ".join(f"{float(v):.17g}" for v in values)
    return f"static const double {name}[] = {{{body}}};\n"


def generate_program(system, out_dir: str | Path, tow_path=None, integrator=None) -> Path:
    """Write self-contained C for the system's scenario into out_dir: the generated model
    (steps with their Newton iterations, outputs, tow path), its data (steady initial state,
    parameters), the embedding API, a driver `main.c` and a Makefile. Returns out_dir."""
    from .integrators import integrator_from, step_function
    from .simulate import ACCEPT, PITCH_LIMIT, TOLERANCE
    from .steady import solve_steady
    from .towpath import build_tow_path

    sc = system.scenario
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    tow_path = tow_path or build_tow_path(sc.tow, Path(sc.source or "."))
    integrator = integrator or integrator_from(sc.simulation)
    tolerance = TOLERANCE * system.force_scale()
    x0, v0, _ = tow_path.state(0.0)
    steady = solve_steady(system, v0, tow_point=x0, raise_on_failure=True)
    q0, v_init = steady.q, system.translation_velocity(v0)

    kw = {"tolerance": tolerance, "method": "fast_newton", "sx": expand_for(system)}
    step = step_function(system, tow_path.function, integrator, name="towopt_model_step", **kw)
    step_tow = step_function(system, None, integrator, name="towopt_model_step_tow", **kw)
    q, v, a = (ca.MX.sym(s, system.nq) for s in "qva")
    tow, p = ca.MX.sym("tow", 9), ca.MX.sym("p", system.parameters.size)
    _, _, tension, _, position, euler = system.observe(q, v, a, tow, p)
    observe = ca.Function(
        "towopt_model_observe",
        [q, v, a, tow, p],
        [ca.vertcat(position, euler, tension[0], tension[-1])],
    )
    t = ca.SX.sym("t")
    path = ca.Function("towopt_model_tow", [t], tow_path.function(t))

    cg = ca.CodeGenerator("towopt_model.c", {"with_header": True})
    for f in (step, step_tow, observe, path):
        cg.add(f)
    cg.generate(str(out) + "/")

    lay = system.layout
    pitch_index = lay.nq - 2 if lay.is_rigid else -1
    tow_iw, tow_w = path.sz_iw(), path.sz_w()
    settings = sc.simulation
    data = [
        f"/* towopt generated data: {c_string(sc.name)} */\n",
        "#ifndef TOWOPT_DATA_H\n#define TOWOPT_DATA_H\n",
        f'#define TOWOPT_SCENARIO_NAME "{c_string(sc.name)}"\n',
        f"#define TOWOPT_NQ {lay.nq}\n#define TOWOPT_NP {system.parameters.size}\n",
        f"#define TOWOPT_DT {settings.dt!r}\n#define TOWOPT_DURATION {settings.duration!r}\n",
        f"#define TOWOPT_OUTPUT_EVERY {settings.output_every}\n",
        f"#define TOWOPT_MAX_HALVINGS {settings.max_halvings}\n",
        f"#define TOWOPT_ACCEPT_RESIDUAL {ACCEPT * tolerance!r} /* [N] */\n",
        f"#define TOWOPT_PITCH_INDEX {pitch_index}\n",
        f"#define TOWOPT_PITCH_LIMIT_RAD {PITCH_LIMIT!r}\n",
        f"#define TOWOPT_ALPHA_F {integrator.coefficients[1]!r}\n",
        f"#define TOWOPT_TOW_IW {tow_iw}\n#define TOWOPT_TOW_W {tow_w}\n",
        _array("TOWOPT_Q0", q0),
        _array("TOWOPT_V0", v_init),
        _array("TOWOPT_A0", np.zeros(lay.nq)),
        _array("TOWOPT_P", system.parameters),
        "#endif\n",
    ]
    (out / "towopt_data.h").write_text("".join(data))
    for name in ("towopt_api.h", "towopt_api.c", "main.c", "Makefile"):
        shutil.copyfile(TEMPLATES / name, out / name)
    return out


def build_program(out_dir: str | Path, flags: str = "-O1") -> Path:
    """Run make in a generated folder; returns the path of the towopt_sim program."""
    if find_compiler() is None:
        raise CompilerError("no C compiler found (set CC, or install gcc)")
    if shutil.which("make") is None:
        raise CompilerError("make not found: build the generated files by hand (see Makefile)")
    env = {**os.environ, "CC": find_compiler(), "CFLAGS": flags}
    run = subprocess.run(["make", "-C", str(out_dir)], capture_output=True, text=True, env=env)
    if run.returncode != 0:
        raise CompilerError(f"building {out_dir} failed:\n{run.stdout[-2000:]}{run.stderr[-2000:]}")
    return Path(out_dir) / "towopt_sim"
