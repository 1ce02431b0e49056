"""towopt command line: every subcommand, one exit-code table (see EXIT_CODES).

Heavy modules are imported inside the commands, so that `towopt --help` and input errors
answer at once.
"""

import argparse
import json
import math
import os
import sys

from .errors import (
    CompilerError,
    InputError,
    OptimizationError,
    SimulationError,
    SolveError,
    StrictError,
    TowoptError,
)
from .frames import KNOT

EXIT_CODES: tuple[tuple[type[TowoptError], int], ...] = (
    (InputError, 2),  # bad input: a file, a field, an argument
    (StrictError, 4),  # a result with warnings, under --strict
    (CompilerError, 2),  # no C compiler, or a failed build
    (SimulationError, 3),  # a run that stopped early (its partial result is written)
    (OptimizationError, 2),  # IPOPT did not solve
    (SolveError, 2),  # steady, turn, design, calibration: no answer
)
"""Exit status of each error class (first match); 0 is success, 1 an unexpected error."""


def exit_code(error: type[TowoptError]) -> int:
    """The exit status of an error class (EXIT_CODES, first match)."""
    return next(code for cls, code in EXIT_CODES if issubclass(error, cls))


def _steady_table(res, scenario) -> str:
    dec, azi = res.tow_point_angles
    turn = ""
    if res.turn_rate:
        side = "starboard" if res.turn_rate > 0 else "port"
        radius = res.speed / abs(res.turn_rate)
        turn = (
            f"  steady {side} turn, radius {radius:.1f} m; body on radius "
            f"{res.body_turning_radius:.1f} m"
        )
    lines = [
        f"{scenario.name}",
        *([turn] if turn else []),
        f"  tow speed            {res.speed:10.3f} m/s  ({res.speed / KNOT:.2f} kn)",
        f"  body depth           {res.depth:10.2f} m",
        f"  layback              {res.layback:10.2f} m",
        f"  body speed in water  {res.body_speed_through_water:10.3f} m/s",
        "  body position        " + "  ".join(f"{x:.2f}" for x in res.body_position) + " m",
        "  roll, pitch, yaw     "
        + "  ".join(f"{math.degrees(a):7.2f}" for a in res.body_euler)
        + " deg",
        f"  tension at tow point {res.tension_tow_point:10.1f} N   (end force)",
        f"  cable at tow point   {dec:10.2f} deg below horizontal, azimuth {azi:.1f} deg "
        "(180 astern)",
        f"  tension at body      {res.tension_body:10.1f} N   (end force)",
        *(_section_line(load) for load in res.loads),
        *(
            [
                f"  tension winch        cable length {res.q[-1]:.2f} m for its target "
                f"{scenario.winch.target_tension:.0f} N"
            ]
            if scenario.winch is not None and scenario.winch.mode == "tension"
            else []
        ),
        *(
            f"  attachment {a['name']!r:10s} at {a['position']:g} m: depth {a['depth']:.2f} m, "
            f"element tension above {a['tension_above']:.1f} N, below {a['tension_below']:.1f} N"
            for a in _attachments(res, scenario)
        ),
        f"  Newton iterations    {res.iterations:10d}   |residual| {res.residual:.2e} N",
        "",
        "  element  element tension [N]   top node x, y, z [m]",
    ]
    for e, t in enumerate(res.element_tension):
        x = res.nodes[e]
        lines.append(f"  {e:7d}  {t:19.1f}   {x[0]:9.2f} {x[1]:9.2f} {x[2]:9.2f}")
    return "\n".join(lines)


def _attachments(res, scenario) -> list[dict]:
    """Each attachment's node depth [m] and the element tensions either side [N]."""
    cable = scenario.cable
    return [
        {
            "name": att.name,
            "position": att.position,
            "node": j,
            "depth": float(res.nodes[j, 2]),
            "tension_above": float(res.element_tension[j - 1]),
            "tension_below": float(res.element_tension[j]),
        }
        for att, j in zip(cable.attachments, cable.attachment_nodes(), strict=True)
    ]


def _section_line(load) -> str:
    """One line on a section's peak tension and, with an MBL, its utilization."""
    line = f"  section {load.name!r:12s} max tension {load.max_tension:10.1f} N"
    if load.breaking_load is not None:
        line += f", {load.utilization:.1%} of MBL {load.breaking_load:.0f} N"
        line += f" (safety factor {load.safety_factor:.2f})"
    return line


def _cmd_steady(args) -> int:
    from .results import FIGURE_SUFFIXES, check_output_file
    from .scenario import load_scenario
    from .steady import solve_steady, solve_steady_turn
    from .system import build_system

    if args.plot:
        check_output_file(args.plot, "--plot", [args.scenario], FIGURE_SUFFIXES)
    scenario = load_scenario(args.scenario)
    system = build_system(scenario)
    velocity = None
    if args.speed_knots is not None:
        if not math.isfinite(args.speed_knots) or args.speed_knots < 0:
            raise InputError(f"--speed-knots = {args.speed_knots}: must be a number >= 0")
        from .towpath import start_velocity

        start = start_velocity(scenario)  # along the scenario's own start direction
        norm = math.hypot(*start)
        direction = start / norm if norm > 0 else (1.0, 0.0, 0.0)
        if norm == 0 and scenario.tow.type == "straight":
            heading = math.radians(scenario.tow.heading_deg)
            direction = (math.cos(heading), math.sin(heading), 0.0)
        velocity = tuple(args.speed_knots * KNOT * c for c in direction)
    if args.turn_radius is not None:
        if not math.isfinite(args.turn_radius) or args.turn_radius <= 0:
            raise InputError(f"--turn-radius = {args.turn_radius}: must be a number > 0 [m]")
        res = solve_steady_turn(system, args.turn_radius, args.turn, velocity, throw=False)
    else:
        res = solve_steady(system, velocity, throw=False)
    sea = None
    if res.ok and args.turn_radius is None and scenario.environment.waves is not None:
        from .linear import sea_state_response
        from .towpath import scenario_tow_path

        motion = scenario_tow_path(scenario).ship_motion
        sea = sea_state_response(system, motion, steady=res)
        sea.pop("response")
    if args.json:
        from .simulation import model_settings

        data = res.to_dict() | {"model_settings": model_settings(scenario)}
        if res.ok and scenario.cable.attachments:
            data["attachments"] = _attachments(res, scenario)
        if sea is not None:
            data["sea_state_linear"] = sea
        print(json.dumps(data, allow_nan=False))
    elif res.ok:
        print(_steady_table(res, scenario))
        if sea is not None:
            print(
                "  in the sea state (linear, frequency domain; `towopt run` for the full "
                f"response): std of tow-point heave {sea['tow_point_heave_std']:.3f} m, body "
                f"heave {sea['body_heave_std']:.3f} m, tow-point tension "
                f"{sea['tension_std']:.0f} N"
            )
    res.raise_if_failed()
    _warn(res.warnings, args.strict)
    if args.plot:
        from .plotting import plot_profiles

        current = None
        table = scenario.environment.current_profile
        if table is not None:  # sampled to below the deepest node and the last row
            rows = table.depth
            deepest = max(float(res.nodes[:, 2].max()), rows[-1])
            z = [1.1 * deepest * k / 199 for k in range(200)]
            current = [[d, *system.current(None, d)[:2]] for d in z]
        bed = None
        if scenario.environment.seabed is not None:  # along the tow, under the cable
            heading = math.atan2(res.velocity[1], res.velocity[0]) if res.speed else 0.0
            aft = [-40.0 + k * (1.2 * res.layback + 80.0) / 99 for k in range(100)]
            x = [res.tow_point[0] - a * math.cos(heading) for a in aft]
            under = system.seabed_depth(x)
            assert under is not None  # the scenario has a seabed
            bed = list(zip(aft, under, strict=True))
        label = f"{res.speed / KNOT:.1f} kn"
        path = plot_profiles([res], [label], args.plot, scenario.name, current, bed)
        if not args.json:
            print(f"\n  profile plot: {path}")
    return 0


def _warn(warnings, strict: bool) -> None:
    """Warnings on stderr, one line each; with --strict they fail the command (exit 4)."""
    for line in warnings:
        print(f"towopt: warning: {line}", file=sys.stderr)
    if warnings and strict:
        raise StrictError(f"{len(warnings)} warning(s) with --strict")


def _positive(name):
    def parse(text):
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} = {text!r}: not a number") from None
        if not math.isfinite(value) or value <= 0:
            raise argparse.ArgumentTypeError(f"{name} = {text}: must be a number > 0")
        return value

    return parse


def _built(path):
    """(scenario, system) of a scenario file."""
    from .scenario import load_scenario
    from .system import build_system

    scenario = load_scenario(path)
    return scenario, build_system(scenario)


def _range_line(label: str, series, unit: str, fmt: str) -> str:
    """One summary line: a series' start, least and largest value."""
    values = (series[0], series.min(), series.max())
    return (
        f"  {label:20s} start {values[0]:9{fmt}}  min {values[1]:9{fmt}}  "
        f"max {values[2]:9{fmt}}  {unit}"
    )


def _cmd_run(args) -> int:
    from pathlib import Path

    from .results import NETCDF_SUFFIXES, check_output_file, check_output_folder
    from .simulation import resume, simulate

    output = args.output or Path(args.scenario).with_suffix(".nc").name
    if not args.resume:  # checked before the model is built: a run is never lost to them
        check_output_file(output, "-o", inputs=[args.scenario], suffixes=NETCDF_SUFFIXES)
    if args.plot:
        check_output_folder(args.plot, "--plot")
    from .scenario import load_scenario
    from .system import build_system
    from .towpath import scenario_tow_path

    scenario = load_scenario(args.scenario)
    tow_path = scenario_tow_path(scenario)  # its files (track, RAOs, motion) read first
    system = build_system(scenario)
    common = {
        "tow_path": tow_path,
        "duration": args.duration,
        "dt": args.dt,
        "backend": args.backend,
        "progress": not args.quiet,
        "throw": False,
    }
    if args.resume:
        if not Path(output).exists():
            raise InputError(f"--resume: no results file {output} to continue")
        result = resume(system, output, **common)
    else:
        result = simulate(system, output=output, **common)
    if not result.ok:
        print(f"towopt: error: {result.message}", file=sys.stderr)
        print(f"towopt: partial result (marked incomplete) written to {output}", file=sys.stderr)
    d, tt, tb = result.body_depth, result.tension_tow_point, result.tension_body
    info = result.attrs
    print(
        f"{scenario.name}: {result.time[-1]:.1f} s simulated in {info['wall_time']:.2f} s "
        f"({info['backend']}, {info['steps']} steps)"
    )
    print(_range_line("body depth", d, "m", ".2f"))
    print(_range_line("tension at tow point", tt, "N", ".0f"))
    print(_range_line("tension at body", tb, "N", ".0f"))
    if result.cable_length.max() > result.cable_length.min():  # a winch
        print(_range_line("cable length", result.cable_length, "m", ".2f"))
    for load in info.get("sections", []):
        if load["breaking_load"] is not None:
            print(
                f"  section {load['name']!r}: max tension {load['max_tension']:.0f} N, "
                f"{load['utilization']:.1%} of MBL"
            )
    stats = info.get("statistics")
    if stats is not None and (scenario.ship is not None or args.resume):
        ratio = stats["heave_ratio"]
        print(
            f"  after t = {stats['start']:g} s: tow-point tension mean {stats['tension_mean']:.0f}"
            f"  std {stats['tension_std']:.0f}  max {stats['tension_max']:.0f}  min "
            f"{stats['tension_min']:.0f} N; {stats['slack_events']} slack event(s), "
            f"{stats['snap_events']} snap load(s) above {stats['snap_threshold']:.0f} N"
        )
        print(
            f"  heave std: tow point {stats['tow_point_heave_std']:.3f} m, body "
            f"{stats['body_heave_std']:.3f} m" + ("" if ratio is None else f" (ratio {ratio:.3f})")
        )
    print(f"  results: {output}")
    if args.plot:
        from .plotting import plot_run

        for path in plot_run(result, args.plot):
            print(f"  figure: {path}")
    if not result.ok:
        return exit_code(result.error)
    _warn(result.attrs.get("warnings", []), args.strict)
    return 0


def _cmd_plot(args) -> int:
    from pathlib import Path

    from .plotting import plot_run
    from .results import load_result

    path = Path(args.results)
    if not path.exists():
        raise InputError(f"{path}: no such results file")
    if args.out:
        from .results import check_output_folder

        check_output_folder(args.out, "--out")
    try:
        ds = load_result(path)
    except (OSError, ValueError) as exc:
        raise InputError(f"{path}: not a towopt results file ({exc})") from None
    if ds.attrs.get("kind") == "towopt sweep":
        from .plotting import plot_envelope

        figures = plot_envelope(ds, args.out or path.with_suffix(""))
    elif "body_depth" in ds:
        figures = plot_run(ds, args.out or path.with_suffix(""))
    else:
        raise InputError(f"{path}: neither a run nor a sweep result")
    for fig in figures:
        print(f"figure: {fig}")
    return 0


def _cmd_sweep(args) -> int:
    from .sweep import load_sweep, run_sweep

    if args.workers < 1:
        raise InputError(f"--workers = {args.workers}: must be >= 1")
    from .results import NETCDF_SUFFIXES, check_output_file

    check_output_file(args.output, "-o", inputs=[args.sweep], suffixes=NETCDF_SUFFIXES)
    sweep = load_sweep(args.sweep)
    ds = run_sweep(
        sweep,
        args.output,
        workers=args.workers,
        scheduler=args.scheduler,
        resume=args.resume,
        progress=not args.quiet,
    )
    a = ds.attrs
    print(
        f"{a['name']}: {a['cases']} cases, {a['ok']} ok, {a['failed']} failed, "
        f"{a['missing']} missing -> {args.output}"
    )
    if a["warned"]:
        print(
            f"towopt: warning: {a['warned']} case(s) carry warnings (the 'warnings' variable "
            f"of {args.output})",
            file=sys.stderr,
        )
    return 0 if a["missing"] == 0 else 3


def _cmd_design(args) -> int:
    from .sizing import design

    scenario, system = _built(args.scenario)
    speed = None if args.speed_knots is None else args.speed_knots * KNOT
    given = {
        "depth": args.target_depth,
        "layback": args.target_layback,
        "tension": args.target_tension,
    }
    targets = [(k, v) for k, v in given.items() if v is not None]
    if len(targets) != 1:
        raise InputError("give one of --target-depth, --target-layback, --target-tension")
    result = design(
        system,
        targets[0][1],
        targets[0][0],
        solve_for=args.solve_for,
        speed=speed,
        max_tension=args.max_tension,
        safety_factor=args.safety_factor,
    )
    res = result.steady
    assert res is not None  # a successful design has its steady state
    if args.json:
        data = res.to_dict()
        data[result.variable] = result.value
        print(json.dumps(data, allow_nan=False))
    else:
        target, value = targets[0]
        got = {"depth": res.depth, "layback": res.layback, "tension": res.tension_tow_point}
        if result.variable == "length":
            top = scenario.cable.sections[0]
            total = scenario.cable.length - top.length + result.value
            what = (
                f"section {top.name!r} length = {result.value:.3f} m (its {top.elements} "
                f"elements kept; the whole cable {total:.3f} m)"
            )
        else:
            what = f"tow speed = {result.value:.3f} m/s ({result.value / KNOT:.2f} kn)"
        unit = "N" if target == "tension" else "m"
        print(
            f"{what} meets {target} {value:g} {unit}: {got[target]:.2f} {unit} "
            f"({result.evaluations} steady solves)"
        )
        print(_steady_table(res, scenario))
    _warn(res.warnings, args.strict)
    return 0


def _cmd_optimize(args) -> int:
    from pathlib import Path

    import numpy as np

    from .ocp import load_problem, optimize, resimulate

    spec, problem = load_problem(args.problem)
    scenario, system = _built(Path(args.problem).parent / spec.scenario)
    res = optimize(system, problem)
    sim = resimulate(system, res)
    dz = float(np.abs(sim.body_depth - res.body_depth).max())
    summary = {
        "kind": spec.kind,
        "final_time": res.final_time,
        "iterations": res.iterations,
        "wall_time": res.wall_time,
        "variables": res.n_variables,
        "constraints": res.n_constraints,
        "status": res.status.value,
        "ipopt_status": res.ipopt_status,
        "resimulation_max_depth_difference": dz,
        "time": res.time.tolist(),
        "speed": res.speed.tolist(),
        "turn_rate": res.turn_rate.tolist(),
        "body_depth": res.body_depth.tolist(),
        "tension_tow_point": res.tension_tow_point.tolist(),
        "cable_length": res.cable_length.tolist(),
        "warnings": res.warnings,
    }
    if args.json:
        print(json.dumps(summary, allow_nan=False))
    else:
        print(
            f"{scenario.name}: {spec.kind} optimum T = {res.final_time:.1f} s "
            f"({res.iterations} IPOPT iterations, {res.wall_time:.1f} s, {res.n_variables} "
            f"variables); re-simulated body depth within {dz:.2e} m"
        )
    _warn(res.warnings, False)
    return 0


def _cmd_codegen(args) -> int:
    from .codegen import build_program, generate_program
    from .results import check_output_folder

    check_output_folder(args.out, "--out")
    scenario, system = _built(args.scenario)
    out = generate_program(system, args.out)
    print(f"generated C for {scenario.name} in {out}")
    if args.build:
        exe = build_program(out)
        print(f"built {exe}: run `{exe} --help`")
    else:
        print(f"build with: make -C {out}")
    return 0


STRICT_HELP = "fail (exit status 4) when the result carries warnings"


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="towopt", description=__doc__)
    sub = ap.add_subparsers(dest="command", required=True)
    st = sub.add_parser("steady", help="steady straight tow (or static) equilibrium")
    st.add_argument("scenario", help="scenario TOML file")
    st.add_argument("--speed-knots", type=float, help="override the tow speed [kn]")
    st.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    st.add_argument("--plot", metavar="FILE.png", help="write the cable profile figure")
    st.add_argument(
        "--turn-radius",
        type=float,
        metavar="R",
        help="steady turn of the tow point on a circle of radius R [m]",
    )
    st.add_argument(
        "--turn",
        choices=["starboard", "port"],
        default="starboard",
        help="turn direction (with --turn-radius)",
    )
    st.add_argument("--strict", action="store_true", help=STRICT_HELP)
    st.set_defaults(run=_cmd_steady)
    rn = sub.add_parser("run", help="time-domain simulation of the scenario's manoeuvre")
    rn.add_argument("scenario", help="scenario TOML file")
    rn.add_argument("-o", "--output", help="results NetCDF file (default: SCENARIO.nc here)")
    rn.add_argument("--plot", metavar="DIR", help="write figures into DIR")
    rn.add_argument("--duration", type=_positive("--duration"), help="override [s]")
    rn.add_argument("--dt", type=_positive("--dt"), help="override the time step [s]")
    rn.add_argument(
        "--backend",
        choices=["auto", "vm", "compiled", "c"],
        default="auto",
        help="step evaluation: CasADi VM, or compiled C (default: auto)",
    )
    rn.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    rn.add_argument(
        "--resume", action="store_true", help="continue the interrupted run saved in the -o file"
    )
    rn.add_argument("--strict", action="store_true", help=STRICT_HELP)
    rn.set_defaults(run=_cmd_run)
    de = sub.add_parser(
        "design", help="cable length or speed for a target body depth, layback or tension"
    )
    de.add_argument("scenario", help="scenario TOML file")
    de.add_argument("--target-depth", type=_positive("--target-depth"), help="body depth [m]")
    de.add_argument("--target-layback", type=_positive("--target-layback"), help="[m]")
    de.add_argument(
        "--target-tension",
        type=_positive("--target-tension"),
        help="tension at the tow point [N]: the length a constant-tension winch pays out",
    )
    de.add_argument(
        "--solve-for",
        choices=["length", "speed"],
        default="length",
        help="the top section's length (default) or the tow speed",
    )
    de.add_argument("--speed-knots", type=_positive("--speed-knots"), help="tow speed [kn]")
    de.add_argument(
        "--max-tension",
        type=_positive("--max-tension"),
        help="limit on the largest tension in the cable, end forces included [N]",
    )
    de.add_argument(
        "--safety-factor",
        type=_positive("--safety-factor"),
        help="least breaking load / max tension over the sections that give breaking_load",
    )
    de.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    de.add_argument("--strict", action="store_true", help=STRICT_HELP)
    de.set_defaults(run=_cmd_design)
    op = sub.add_parser("optimize", help="ship-manoeuvre optimal control (IPOPT)")
    op.add_argument("problem", help="problem TOML file")
    op.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    op.set_defaults(run=_cmd_optimize)
    cg = sub.add_parser("codegen", help="write self-contained C for the scenario's simulation")
    cg.add_argument("scenario", help="scenario TOML file")
    cg.add_argument("--out", required=True, help="folder for the generated sources")
    cg.add_argument("--build", action="store_true", help="also run make (needs a C compiler)")
    cg.set_defaults(run=_cmd_codegen)
    sw = sub.add_parser("sweep", help="design envelope: a grid of cases, in parallel")
    sw.add_argument("sweep", help="sweep TOML file")
    sw.add_argument("-o", "--output", required=True, help="results NetCDF file")
    sw.add_argument("--workers", type=int, default=1, help="local processes (default 1)")
    sw.add_argument("--scheduler", help="Dask scheduler address (or 'local' for an in-process one)")
    sw.add_argument("--resume", action="store_true", help="compute only cases missing in -o")
    sw.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    sw.set_defaults(run=_cmd_sweep)
    pl = sub.add_parser("plot", help="figures of a saved run or sweep")
    pl.add_argument("results", help="results NetCDF file from `towopt run`")
    pl.add_argument("--out", help="folder for the figures (default: next to the file)")
    pl.set_defaults(run=_cmd_plot)
    return ap


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    try:
        return args.run(args)
    except TowoptError as exc:
        print(f"towopt: error: {exc}", file=sys.stderr)
        return exit_code(type(exc))
    except BrokenPipeError:  # `towopt ... | head`: the reader has gone, nothing to report
        try:
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        except (OSError, ValueError):  # stdout is not a file (captured in process)
            pass
        return 0


if __name__ == "__main__":
    sys.exit(main())
