"""Self-contained C for a scenario's simulation: `towopt codegen` (docs/model.md §11).

The generated model (steps with their Newton iterations, outputs, the tow path), its data
(steady initial state, parameters, tolerances) and hand-written templates (an embedding API,
a driver, a Makefile) are written into one folder that builds with `make` and a plain C
compiler. Compiling Functions for the simulator itself is `towopt.compile`.
"""

import os
import shutil
import subprocess
from pathlib import Path

import casadi as ca

from .body import PITCH_LIMIT
from .compile import expand_for, find_compiler
from .errors import CompilerError
from .integrators import NEGLIGIBLE_STEP, NEWTON_ITERATIONS, STEP_TOLERANCE, integrator_from
from .simulation import steady_start
from .stepper import THETA, stepper_model
from .system import System
from .towpath import scenario_tow_path
from .winch import parameter_path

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


def generate_program(system: System, out_dir: str | Path, tow_path=None, integrator=None) -> Path:
    """Write self-contained C for the system's scenario into out_dir: the generated model
    (steps with their Newton iterations, outputs, tow path), its data (steady initial state,
    parameters), the embedding API, a driver `main.c` and a Makefile. Returns out_dir."""

    sc = system.scenario
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    tow_path = tow_path or scenario_tow_path(sc)
    integrator = integrator or integrator_from(sc.simulation)
    tolerance = STEP_TOLERANCE * system.force_scale()
    q0, v_init, a_init = steady_start(system, tow_path)

    sx = expand_for(system)
    winch = parameter_path(system)  # a length winch's schedule, (t, p) -> p
    functions, constants = stepper_model(system, integrator, sx)
    t_p, p_sym = ca.SX.sym("t"), ca.SX.sym("p", system.parameters.size)
    params = ca.Function(
        "towopt_model_params", [t_p, p_sym], [p_sym if winch is None else winch(t_p, p_sym)]
    )
    q, v, a = (ca.MX.sym(s, system.nq) for s in "qva")
    tow, p = ca.MX.sym("tow", 9), ca.MX.sym("p", system.parameters.size)
    t_now = ca.MX.sym("t")
    p_now = p if winch is None else winch(t_now, p)
    obs = system.observe(q=q, v=v, a=a, tow=tow, p=p_now)
    f_tow, f_body = obs["tow_point_force"], obs["body_force"]
    declination = ca.atan2(f_tow[2], ca.hypot(f_tow[0], f_tow[1]))
    bearing = ca.atan2(f_tow[1], f_tow[0]) - ca.atan2(tow[4], tow[3])  # from the course
    observe = ca.Function(  # the order of TOWOPT_N_OUTPUTS in towopt_api.h
        "towopt_model_observe",
        [q, v, a, tow, p, t_now],
        [
            ca.vertcat(
                obs["body_position"],
                obs["body_euler"],
                ca.norm_2(f_tow),
                ca.norm_2(f_body),
                f_tow,
                f_body,
                declination,
                ca.fmod(bearing + 4 * ca.pi, 2 * ca.pi),
            )
        ],
    )
    t = ca.SX.sym("t")
    # dense: C writes only structural nonzeros, and a structurally zero component (a tow
    # point that never sways) would shift the others in the caller's tow[9]
    path = ca.Function("towopt_model_tow", [t], [ca.densify(e) for e in tow_path.function(t)])

    cg = ca.CodeGenerator("towopt_model.c", {"with_header": True})
    for f in (*functions, params, observe, path):
        cg.add(f)
    cg.generate(str(out) + "/")

    lay = system.layout
    pitch_index = -1 if lay.pitch_index is None else lay.pitch_index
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
        f"#define TOWOPT_TOLERANCE {tolerance!r} /* [N] */\n",
        f"#define TOWOPT_ACCEPT_RESIDUAL {settings.accept_factor * tolerance!r} /* [N] */\n",
        f"#define TOWOPT_NEGLIGIBLE_STEP {NEGLIGIBLE_STEP!r}\n",
        f"#define TOWOPT_NEWTON_ITERATIONS {NEWTON_ITERATIONS}\n",
        f"#define TOWOPT_REFRESH {THETA!r}\n",
        f"#define TOWOPT_PITCH_INDEX {pitch_index}\n",
        f"#define TOWOPT_PITCH_LIMIT_RAD {PITCH_LIMIT!r}\n",
        f"#define TOWOPT_ALPHA_F {integrator.coefficients[1]!r}\n",
        f"#define TOWOPT_ALPHA_M {integrator.coefficients[0]!r}\n",
        f"#define TOWOPT_TOW_IW {tow_iw}\n#define TOWOPT_TOW_W {tow_w}\n",
        _array("TOWOPT_Q0", q0),
        _array("TOWOPT_V0", v_init),
        _array("TOWOPT_A0", a_init),
        _array("TOWOPT_P", system.parameters),
        "#endif\n",
    ]
    (out / "towopt_data.h").write_text("".join(data))
    (out / "towopt_stepper_data.h").write_text(
        f"/* towopt generated: the stepper's model */\n{constants}"
    )
    templates = ("towopt_api.h", "towopt_api.c", "towopt_work.h", "towopt_stepper.h", "stepper.c")
    for name in (*templates, "main.c", "Makefile"):
        shutil.copyfile(TEMPLATES / name, out / name)
    return out


def build_program(out_dir: str | Path, flags: str = "-O1") -> Path:
    """Run make in a generated folder; returns the path of the towopt_sim program."""
    cc = find_compiler()
    if cc is None:
        raise CompilerError("no C compiler found (set CC, or install gcc)")
    if shutil.which("make") is None:
        raise CompilerError("make not found: build the generated files by hand (see Makefile)")
    env = {**os.environ, "CC": cc, "CFLAGS": flags}
    run = subprocess.run(["make", "-C", str(out_dir)], capture_output=True, text=True, env=env)
    if run.returncode != 0:
        raise CompilerError(f"building {out_dir} failed:\n{run.stdout[-2000:]}{run.stderr[-2000:]}")
    return Path(out_dir) / "towopt_sim"
