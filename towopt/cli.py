"""towopt command line: every subcommand, one exit-code table (see EXIT_CODES).

Heavy modules are imported inside the commands, so that `towopt --help` and input errors
answer at once. Tables print tensions in kN; `--json` and result files stay SI (N).
"""

import argparse
import atexit
import json
import math
import os
import sys
import tomllib
from pathlib import Path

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

EXIT_MEANINGS = {
    0: "success",
    1: "an unexpected error (a bug: please report it)",
    2: "bad input (a file, a field, an option), no C compiler, or no solution",
    3: "a run that stopped early (its partial result is written)",
    4: "a result with warnings, under --strict",
}
"""What each exit status means, for `towopt --help`."""

INPUT_FILES = {
    "scenario": ("steady|run|design|codegen", "scenarios/paper/"),
    "problem": ("optimize", "scenarios/optimization/"),
    "sweep": ("sweep", "scenarios/sweeps/"),
}
"""Each kind of input file: the commands that take it, and a folder of examples."""


def exit_code(error: type[TowoptError]) -> int:
    """The exit status of an error class (EXIT_CODES, first match)."""
    return next(code for cls, code in EXIT_CODES if issubclass(error, cls))


def _kn(force: float, width: int = 0) -> str:
    """A force [N] as the tables print it: kN, three decimals, labelled."""
    return f"{force / 1e3:{width}.3f} kN"


def _cable_length(res, scenario) -> float:
    """The whole cable's unstretched length [m] a steady state has (a tension winch's own)."""
    winch = scenario.winch
    return (
        float(res.q[-1]) if winch is not None and winch.mode == "tension" else scenario.cable.length
    )


def _steady_title(res, source, cable_length: float, anchored: bool) -> str:
    """What was solved, from the solution itself: the tow, its speed, the cable's length."""
    if res.turn_rate:
        side = "starboard" if res.turn_rate > 0 else "port"
        radius = res.speed / abs(res.turn_rate)
        what = f"steady {side} turn of radius {radius:.1f} m at {res.speed / KNOT:.2f} kn"
    elif res.speed > 0:
        what = f"steady straight tow at {res.speed / KNOT:.2f} kn"
    else:
        what = "static equilibrium (tow point at rest)"
    end = ", lower end anchored" if anchored else ""
    return f"{what}, {cable_length:.1f} m of cable{end} ({source})"


def _steady_table(res, scenario, source, cable_length: float | None = None) -> str:
    """The steady state as a table; cable_length [m]: the one solved (default the scenario's)."""
    dec, azi = res.tow_point_angles
    length = _cable_length(res, scenario) if cable_length is None else cable_length
    anchored = scenario.body.type == "fixed"
    turn = []
    if res.turn_rate:
        turn = [f"  body turning radius  {res.body_turning_radius:10.2f} m"]
    x, y, z = res.body_position
    lines = [
        _steady_title(res, source, length, anchored),
        *turn,
        f"  tow speed            {res.speed:10.3f} m/s  ({res.speed / KNOT:.2f} kn)",
        f"  body depth           {res.depth:10.2f} m",
        f"  layback              {res.layback:10.2f} m",
        f"  body speed in water  {res.body_speed_through_water:10.3f} m/s",
        f"  body position        x {x:.2f}, y {y:.2f}, z {z:.2f} m (global, tow point at 0)",
        "  roll, pitch, yaw     "
        + "  ".join(f"{math.degrees(a):7.2f}" for a in res.body_euler)
        + " deg",
        f"  tension at tow point {_kn(res.tension_tow_point, 10)}  (end force)",
        f"  cable at tow point   {dec:10.2f} deg below horizontal, azimuth {azi:.1f} deg "
        "(180 astern)",
        f"  tension at body      {_kn(res.tension_body, 10)}  (end force)",
        *(_section_line(load) for load in res.loads),
        *(
            [
                f"  tension winch        cable length {res.q[-1]:.2f} m for its target "
                f"{_kn(scenario.winch.target_tension)}"
            ]
            if scenario.winch is not None and scenario.winch.mode == "tension"
            else []
        ),
        *(
            f"  attachment {a['name']!r:10s} at {a['position']:.1f} m: depth {a['depth']:.2f} m, "
            f"element tension above {_kn(a['tension_above'])}, below {_kn(a['tension_below'])}"
            for a in _attachments(res, scenario)
        ),
        f"  Newton iterations    {res.iterations:10d}   |residual| {res.residual:.2e} N",
        "",
        "  element  element tension [kN]  top node x, y, z [m]",
    ]
    for e, (t, node) in enumerate(zip(res.element_tension, res.nodes, strict=False)):
        lines.append(f"  {e:7d}  {t / 1e3:20.3f}  {node[0]:9.2f} {node[1]:9.2f} {node[2]:9.2f}")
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
    line = f"  section {load.name!r:12s} max tension {_kn(load.max_tension, 10)}"
    if load.breaking_load is not None:
        line += f", {load.utilization:.1%} of MBL {_kn(load.breaking_load)}"
        line += f" (safety factor {load.safety_factor:.2f})"
    return line


def _cmd_steady(args) -> int:
    from .results import FIGURE_SUFFIXES, check_output_file

    if args.turn is not None and args.turn_radius is None:
        raise InputError(
            f"--turn {args.turn}: a turn direction needs --turn-radius R [m] (without it the "
            "tow is straight)"
        )
    if args.turn_radius is not None and not (
        math.isfinite(args.turn_radius) and args.turn_radius > 0
    ):
        raise InputError(f"--turn-radius = {args.turn_radius}: must be a number > 0 [m]")
    if args.speed_knots is not None and not (
        math.isfinite(args.speed_knots) and args.speed_knots >= 0
    ):
        raise InputError(f"--speed-knots = {args.speed_knots}: must be a number >= 0")
    if args.plot:
        check_output_file(args.plot, "--plot", [args.scenario], FIGURE_SUFFIXES)
    from .steady import solve_steady, solve_steady_turn

    scenario, system = _built(args.scenario, "steady")
    velocity = None
    if args.speed_knots is not None:
        from .towpath import start_velocity

        start = start_velocity(scenario)  # along the scenario's own start direction
        norm = math.hypot(*start)
        direction = start / norm if norm > 0 else (1.0, 0.0, 0.0)
        if norm == 0 and scenario.tow.type == "straight":
            heading = math.radians(scenario.tow.heading_deg)
            direction = (math.cos(heading), math.sin(heading), 0.0)
        velocity = tuple(args.speed_knots * KNOT * c for c in direction)
    if args.turn_radius is not None:
        side = args.turn or "starboard"
        res = solve_steady_turn(system, args.turn_radius, side, velocity, throw=False)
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
        print(_steady_table(res, scenario, args.scenario))
        if sea is not None:
            print(
                "  in the sea state (linear, frequency domain; `towopt run` for the full "
                f"response): std of tow-point heave {sea['tow_point_heave_std']:.3f} m, body "
                f"heave {sea['body_heave_std']:.3f} m, tow-point tension "
                f"{_kn(sea['tension_std'])}"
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
        # the figure's title is made from the states; the scenario file names its source
        path = plot_profiles([res], [label], args.plot, args.scenario, current, bed)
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


def _file_kind(data: dict) -> str | None:
    """Which input file a TOML mapping is: a scenario has [cable], [body] or [tow]; a sweep
    its [parameters]; a problem file names its `scenario`. None: none of these."""
    if any(isinstance(data.get(table), dict) for table in ("cable", "body", "tow")):
        return "scenario"
    if "parameters" in data:
        return "sweep"
    return "problem" if isinstance(data.get("scenario"), str) else None


def _check_kind(path, command: str, expected: str) -> None:
    """InputError when `path` is another kind of input file than `command` takes (one the
    loader would answer with a list of unknown keys); unreadable files are left to it."""
    try:
        kind = _file_kind(tomllib.loads(Path(path).read_text(encoding="utf-8")))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return
    if kind is not None and kind != expected:
        raise InputError(
            f"{path}: this is a {kind} file; {command} takes a {expected} file (see "
            f"{INPUT_FILES[expected][1]} and the docs); this one is for "
            f"`towopt {INPUT_FILES[kind][0]}`"
        )


def _scenario(path, command: str):
    """The scenario of a file `command` was given (a scenario file, or an InputError)."""
    from .scenario import load_scenario

    _check_kind(path, command, "scenario")
    return load_scenario(path)


def _built(path, command: str):
    """(scenario, system) of a scenario file."""
    from .system import build_system

    scenario = _scenario(path, command)
    return scenario, build_system(scenario)


def _range_line(label: str, series, unit: str, fmt: str) -> str:
    """One summary line: a series' start, least and largest value."""
    values = (series[0], series.min(), series.max())
    return (
        f"  {label:20s} start {values[0]:9{fmt}}  min {values[1]:9{fmt}}  "
        f"max {values[2]:9{fmt}}  {unit}"
    )


STEPS_PER_TIME_SCALE = (2, 10)
"""Steps per the tow's shortest time scale (`_time_scale`): fewer than 2 cannot represent
it at all (Nyquist), and are warned; about 10, the step suggested, resolve it (the average
acceleration's period error (2 pi dt / T)^2 / 12 is then 3 %)."""


def _current_speed(environment) -> float:
    """The largest current speed of a scenario's water [m/s]."""
    table = environment.current_profile
    if table is None:
        return math.hypot(*environment.current)
    if table.speed is not None:
        return abs(table.scale) * max(table.speed)
    assert table.x is not None and table.y is not None  # the schema requires x, y otherwise
    return abs(table.scale) * max(map(math.hypot, table.x, table.y))


def _time_scale(scenario, tow_path, duration: float) -> tuple[float, str] | None:
    """The tow's shortest forced time scale [s] and what it is: the time the water takes to
    pass the shortest element (at the largest tow speed of the run plus the current's), or
    the wave period (peak or regular). None for a cable at rest in still water."""
    import numpy as np

    from .towpath import states_at

    sections = scenario.cable.sections
    element = min(s.length / s.elements for s in sections)
    end = duration if tow_path.end_time is None else min(duration, tow_path.end_time)
    velocity = states_at(tow_path.function, np.linspace(0.0, end, 201))[:, 3:6]
    flow = float(np.linalg.norm(velocity, axis=1).max()) + _current_speed(scenario.environment)
    scales = []
    if flow > 0:
        tau = element / flow
        scales.append(
            (
                tau,
                f"the {tau:.3g} s the water takes to pass the shortest element ({element:.1f} m "
                f"at {flow / KNOT:.1f} kn, tow speed plus current)",
            )
        )
    waves = scenario.environment.waves
    period = None if waves is None else (waves.tp or waves.period)
    if period is not None:
        scales.append((period, f"the {period:g} s wave period"))
    return min(scales, default=None)


def _nice_step(upper: float) -> float:
    """The largest 1, 2 or 5 x 10^k [s] at most `upper`."""
    decade = 10.0 ** math.floor(math.log10(upper))
    return next(m * decade for m in (5, 2, 1) if m * decade <= upper * (1 + 1e-12))


def _check_step(args, scenario, tow_path) -> list[str]:
    """The run's step against its duration (InputError: at least one step) and against the
    tow's time scale (a warning with a suggested step, STEPS_PER_TIME_SCALE)."""
    settings = scenario.simulation
    dt, dt_name = (args.dt, "--dt") if args.dt else (settings.dt, "simulation.dt")
    duration, duration_name = (
        (args.duration, "--duration")
        if args.duration
        else (settings.duration, "simulation.duration")
    )
    if dt > duration:
        raise InputError(
            f"{dt_name} = {dt:g} s is longer than the run ({duration_name} = {duration:g} s): a "
            "step must fit in the duration"
        )
    found = _time_scale(scenario, tow_path, duration)
    least, enough = STEPS_PER_TIME_SCALE
    if found is None or dt <= found[0] / least:
        return []
    tau, what = found
    return [
        f"{dt_name} = {dt:g} s is more than 1/{least} of the tow's shortest time scale, {what}: "
        f"the run cannot resolve it and its steps may fail; use --dt "
        f"{_nice_step(tau / enough):g} (about 1/{enough} of it) or less"
    ]


def _run_header(result, name: str, duration: float) -> str:
    """The run summary's first line: what was simulated, or where and why it stopped."""
    info, time = result.attrs, result.time
    cost = f"in {info['wall_time']:.2f} s ({info['backend']}, {info['steps']} steps)"
    if result.ok:
        return f"{name}: {time[-1]:.1f} s simulated {cost}"
    if len(time) == 1:
        return f"{name}: the first step failed, nothing simulated ({result.message})"
    return f"{name}: stopped at t = {time[-1]:.1f} of {duration:g} s {cost}: {result.message}"


def _cmd_run(args) -> int:
    from .results import NETCDF_SUFFIXES, check_output_file, check_output_folder
    from .simulation import resume, simulate

    output = args.output or Path(args.scenario).with_suffix(".nc").name
    if not args.resume:  # checked before the model is built: a run is never lost to them
        check_output_file(output, "-o", inputs=[args.scenario], suffixes=NETCDF_SUFFIXES)
    if args.plot:
        check_output_folder(args.plot, "--plot")
    from .system import build_system
    from .towpath import scenario_tow_path

    scenario = _scenario(args.scenario, "run")
    tow_path = scenario_tow_path(scenario)  # its files (track, RAOs, motion) read first
    if args.resume:
        if not Path(output).exists():
            raise InputError(f"--resume: no results file {output} to continue")
    else:  # a resumed run keeps its saved step (resume checks it)
        _warn(_check_step(args, scenario, tow_path), args.strict)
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
        result = resume(system, output, **common)
    else:
        result = simulate(system, output=output, **common)
    if not result.ok:
        print(f"towopt: error: {result.message}", file=sys.stderr)
        print(f"towopt: partial result (marked incomplete) written to {output}", file=sys.stderr)
    d, tt, tb = result.body_depth, result.tension_tow_point, result.tension_body
    info = result.attrs
    print(_run_header(result, scenario.name, args.duration or scenario.simulation.duration))
    if result.time.size > 1:
        print(_range_line("body depth", d, "m", ".2f"))
        print(_range_line("tension at tow point", tt / 1e3, "kN", ".3f"))
        print(_range_line("tension at body", tb / 1e3, "kN", ".3f"))
    else:
        print(
            f"  at the start: body depth {d[0]:.2f} m, tension at tow point {_kn(tt[0])}, at "
            f"body {_kn(tb[0])}"
        )
    if result.cable_length.max() > result.cable_length.min():  # a winch
        print(_range_line("cable length", result.cable_length, "m", ".2f"))
    for load in info.get("sections", []):
        if load["breaking_load"] is not None:
            print(
                f"  section {load['name']!r}: max tension {_kn(load['max_tension'])}, "
                f"{load['utilization']:.1%} of MBL"
            )
    stats = info.get("statistics")
    if stats is not None and (scenario.ship is not None or args.resume):
        ratio = stats["heave_ratio"]
        print(
            f"  after t = {stats['start']:g} s: tow-point tension mean "
            f"{_kn(stats['tension_mean'])}, std {_kn(stats['tension_std'])}, max "
            f"{_kn(stats['tension_max'])}, min {_kn(stats['tension_min'])}; "
            f"{stats['slack_events']} slack event(s), {stats['snap_events']} snap load(s) above "
            f"{_kn(stats['snap_threshold'])}"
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


def _sweep_done(path) -> int:
    """The cases (ok or failed) a sweep's results file already holds; 0 without one."""
    from .results import load_result

    if not Path(path).exists():
        return 0
    try:
        status = load_result(path)["status"].values
    except (OSError, ValueError, KeyError):  # run_sweep says what is wrong with the file
        return 0
    return int(((status == "ok") | (status == "failed")).sum())


def _cmd_sweep(args) -> int:
    from .sweep import load_sweep, run_sweep

    if args.workers < 1:
        raise InputError(f"--workers = {args.workers}: must be >= 1")
    from .results import NETCDF_SUFFIXES, check_output_file

    check_output_file(args.output, "-o", inputs=[args.sweep], suffixes=NETCDF_SUFFIXES)
    _check_kind(args.sweep, "sweep", "sweep")
    sweep = load_sweep(args.sweep)
    before = _sweep_done(args.output) if args.resume else 0
    ds = run_sweep(
        sweep,
        args.output,
        workers=args.workers,
        scheduler=args.scheduler,
        resume=args.resume,
        progress=not args.quiet,
    )
    a = ds.attrs
    now = a["ok"] + a["failed"] - before
    resumed = f" ({before} from before the resume, {now} computed now)" if args.resume else ""
    print(
        f"{a['name']}: {a['cases']} cases, {a['ok']} ok, {a['failed']} failed, "
        f"{a['missing']} missing{resumed} -> {args.output}"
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

    given = {
        "depth": args.target_depth,
        "layback": args.target_layback,
        "tension": args.target_tension,
    }
    targets = [(k, v) for k, v in given.items() if v is not None]
    if len(targets) != 1:
        raise InputError("give one of --target-depth, --target-layback, --target-tension")
    scenario, system = _built(args.scenario, "design")
    speed = None if args.speed_knots is None else args.speed_knots * KNOT
    target, value = targets[0]
    result = design(
        system,
        value,
        target,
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
        length = _cable_length(res, scenario)
        if result.variable == "length":
            top = scenario.cable.sections[0]
            length += result.value - top.length
            what = (
                f"section {top.name!r} length = {result.value:.3f} m (its {top.elements} "
                f"elements kept; the whole cable {length:.3f} m)"
            )
        else:
            what = f"tow speed = {result.value:.3f} m/s ({result.value / KNOT:.2f} kn)"
        if target == "tension":
            wanted, got = _kn(value), _kn(res.tension_tow_point)
        else:
            wanted, got = f"{value:.2f} m", f"{getattr(res, target):.2f} m"
        print(f"{what} meets {target} {wanted}: {got} ({result.evaluations} steady solves)")
        print(_steady_table(res, scenario, args.scenario, length))
    _warn(res.warnings, args.strict)
    return 0


def _problem_title(spec) -> str:
    """What an optimal control problem file asks for, in words."""
    turn = f"fastest {spec.heading_change_deg:g} deg turn"
    band = f"the body depth within {spec.depth_band:g} m of its start"
    match spec.kind:
        case "uturn":
            return f"{turn} with {band}"
        case "corridor":
            return f"{turn} with the body at X <= {spec.corridor_x:g} m and {band}"
        case "depth":
            return f"fastest {spec.depth_change:+g} m change of the body depth by speed alone"
        case _:
            return (
                f"winch payout for {spec.duration:g} s keeping the body {spec.altitude:g} m "
                "above the seabed"
            )


def _cmd_optimize(args) -> int:
    import contextlib

    import numpy as np

    from .ocp import fly, load_problem, optimize, resimulate
    from .results import NETCDF_SUFFIXES, check_output_file, check_output_folder

    _check_kind(args.problem, "optimize", "problem")
    if args.output:
        check_output_file(args.output, "-o", inputs=[args.problem], suffixes=NETCDF_SUFFIXES)
    if args.plot:
        check_output_folder(args.plot, "--plot")
    spec, problem = load_problem(args.problem)
    scenario, system = _built(Path(args.problem).parent / spec.scenario, "a problem's `scenario`")
    # IPOPT's iterations (--verbose) go to stderr: stdout carries the result (--json)
    with contextlib.redirect_stdout(sys.stderr):
        res = optimize(system, problem, print_level=5 if args.verbose else 0, backend=args.backend)
    plan = resimulate(system, res)  # the plan itself, as a run on its own grid
    flown = fly(system, res)  # and flown from its controls at a tenth of its step
    dz = float(np.abs(plan.body_depth - res.body_depth).max())
    depth = np.interp(res.time, flown.time, flown.body_depth)
    tension = np.interp(res.time, flown.time, flown.tension_tow_point)
    flown_dz = float(np.abs(depth - res.body_depth).max())
    flown_dt = float(np.abs(tension - res.tension_tow_point).max())
    peak, flown_peak = float(res.tension_tow_point.max()), float(flown.tension_tow_point.max())
    summary = {
        "kind": spec.kind,
        "final_time": res.final_time,
        "iterations": res.iterations,
        "wall_time": res.wall_time,
        "backend": res.backend,
        "variables": res.n_variables,
        "constraints": res.n_constraints,
        "status": res.status.value,
        "ipopt_status": res.ipopt_status,
        "resimulation_max_depth_difference": dz,
        "flown_max_depth_difference": flown_dz,
        "flown_max_tension_difference": flown_dt,
        "peak_tension_tow_point": peak,
        "flown_peak_tension_tow_point": flown_peak,
        "time": res.time.tolist(),
        "speed": res.speed.tolist(),
        "turn_rate": res.turn_rate.tolist(),
        "body_depth": res.body_depth.tolist(),
        "tension_tow_point": res.tension_tow_point.tolist(),
        "cable_length": res.cable_length.tolist(),
        "payout_rate": res.payout_rate.tolist(),
        "warnings": res.warnings,
    }
    if args.output:
        plan.attrs["plan"] = json.dumps({k: v for k, v in summary.items() if k != "warnings"})
        plan.save(args.output)
    if args.json:
        print(json.dumps(summary, allow_nan=False))
    else:
        top = scenario.cable.sections[0]  # the problem's cable_length is the top section's
        length = scenario.cable.length - top.length + res.cable_length[0]
        print(
            f"{_problem_title(spec)}, from {res.speed[0] / KNOT:.2f} kn with "
            f"{length:.1f} m of cable ({args.problem}): optimum T = "
            f"{res.final_time:.1f} s ({res.iterations} IPOPT iterations, {res.wall_time:.1f} s "
            f"with {'VM' if res.backend == 'vm' else 'compiled'} node derivatives, "
            f"{res.n_variables} variables); "
            f"re-simulated body depth within {dz:.2e} m; peak "
            f"tension at the tow point {_kn(peak)}"
        )
        print(
            f"  flown from its controls at a tenth of its step: body depth within "
            f"{flown_dz:.3f} m of the plan, tow-point tension within {_kn(flown_dt)}; peak "
            f"tension at the tow point {_kn(flown_peak)} (the more accurate: docs/model.md "
            "§10.6)"
        )
        if args.output:
            print(f"  plan: {args.output}")
    if args.plot:
        from .plotting import plan_figures

        for path in plan_figures(res, plan, flown, args.plot):
            if not args.json:
                print(f"  figure: {path}")
    _warn(res.warnings, False)
    return 0


def _cmd_codegen(args) -> int:
    from .codegen import build_program, generate_program
    from .results import check_output_folder

    check_output_folder(args.out, "--out")
    scenario, system = _built(args.scenario, "codegen")
    out = generate_program(system, args.out)
    print(f"generated C for {scenario.name} in {out}")
    if args.build:
        exe = build_program(out)
        print(f"built {exe}: run `{exe} --help`")
    else:
        print(f"build with: make -C {out}")
    return 0


def _cmd_export_moordyn(args) -> int:
    from .moordyn import export_moordyn
    from .results import check_output_folder
    from .scenario import load_scenario

    scenario = load_scenario(args.scenario)
    check_output_folder(args.output, "-o")
    written = export_moordyn(scenario, args.output, args.clearance, source=args.scenario)
    print(f"wrote {scenario.name} for MoorDyn v2 (its frame: (x, y, z) = (X, Y, -Z - "
          f"{args.clearance:g} m), z up and mirrored):")  # fmt: skip
    for path in written:
        print(f"  {path}")
    print(f"run it: pip install moordyn; python {written[-1]} -> "
          f"{Path(args.output) / 'moordyn_results.csv'}")  # fmt: skip
    return 0


def _cmd_import_moordyn(args) -> int:
    import tomli_w

    from .moordyn import import_moordyn
    from .results import check_output_file, write_text
    from .scenario import parse_scenario

    check_output_file(args.output, "-o", inputs=(args.input,), suffixes=(".toml",))
    data = import_moordyn(args.input, clearance=args.clearance)
    parse_scenario(data, source=args.input)  # what was read makes a valid scenario
    header = (
        f"# towopt scenario imported from the MoorDyn input {args.input}\n"
        "# [tow] holds the tow point where MoorDyn's coupled point starts: a MoorDyn input\n"
        "# file does not say how it moves. Give the ship's track there\n"
        "# (docs/reference/scenario.md).\n"
    )
    write_text(args.output, header + tomli_w.dumps(data))
    cable = data["cable"]
    print(f"wrote {args.output}: {len(cable['sections'])} section(s), "
          f"{len(cable['attachments'])} attachment(s), body {data['body']['type']}, tow point "
          "held fixed (edit [tow] for the ship's track)")  # fmt: skip
    return 0


STRICT_HELP = "fail (exit status 4) when the result carries warnings"
SUMMARY = """Dynamics, design and optimal control of underwater cable-towed-body systems.
`towopt COMMAND --help` gives a command's options. Tables print tensions in kN; --json
output and result files are SI (N)."""


def _version() -> str:
    """The installed towopt's version."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("towopt")
    except PackageNotFoundError:
        return "unknown (not installed)"


class _Version(argparse.Action):
    """--version, looked up only when asked for (the package metadata costs ~50 ms)."""

    def __init__(self, option_strings, dest, **kwargs):
        super().__init__(option_strings, dest, nargs=0, help="show the version and exit")

    def __call__(self, parser, namespace, values, option_string=None):
        print(f"towopt {_version()}")
        parser.exit()


def _exit_statuses() -> str:
    return "exit status:\n" + "\n".join(f"  {c}  {m}" for c, m in EXIT_MEANINGS.items())


class _Formatter(argparse.RawDescriptionHelpFormatter):
    """argparse's layout, with room for the longest command and its help on one line
    (argparse measures the commands one indent short of where it prints them)."""

    def add_argument(self, action):
        super().add_argument(action)
        if action.help is not argparse.SUPPRESS and action.choices and action.nargs == "A...":
            self._action_max_length += self._indent_increment


def parser() -> argparse.ArgumentParser:
    """The command line's parser: one subparser per command, each described by its help."""
    ap = argparse.ArgumentParser(
        prog="towopt",
        description=SUMMARY,
        epilog=_exit_statuses(),
        formatter_class=_Formatter,
    )
    ap.add_argument("--version", action=_Version)
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND", title="commands")

    def command(name, run, help):
        cmd = sub.add_parser(name, help=help, description=help[0].upper() + help[1:] + ".")
        cmd.set_defaults(run=run)
        return cmd

    st = command("steady", _cmd_steady, "steady straight tow, steady turn or static equilibrium")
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
        help="turn direction, with --turn-radius (default starboard)",
    )
    st.add_argument("--strict", action="store_true", help=STRICT_HELP)
    rn = command("run", _cmd_run, "time-domain simulation of the scenario's manoeuvre")
    rn.add_argument("scenario", help="scenario TOML file")
    rn.add_argument("-o", "--output", help="results NetCDF file (default: SCENARIO.nc here)")
    rn.add_argument("--plot", metavar="DIR", help="write figures into DIR")
    rn.add_argument(
        "--duration", type=_positive("--duration"), help="override the scenario's duration [s]"
    )
    rn.add_argument(
        "--dt",
        type=_positive("--dt"),
        help="override the time step [s]; one longer than half the tow's shortest time scale "
        "(the water passing an element, the wave period) is warned",
    )
    rn.add_argument(
        "--backend",
        choices=["auto", "vm", "compiled", "c"],
        default="auto",
        help="step evaluation: CasADi VM, or compiled C ('c' is short for 'compiled'; "
        "default: auto, compiled for long runs or when the model's stepper is cached)",
    )
    rn.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    rn.add_argument(
        "--resume", action="store_true", help="continue the interrupted run saved in the -o file"
    )
    rn.add_argument("--strict", action="store_true", help=STRICT_HELP)
    de = command("design", _cmd_design, "length or speed for a target depth, layback or tension")
    de.add_argument("scenario", help="scenario TOML file")
    de.add_argument("--target-depth", type=_positive("--target-depth"), help="body depth [m]")
    de.add_argument("--target-layback", type=_positive("--target-layback"), help="body layback [m]")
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
    op = command("optimize", _cmd_optimize, "optimal ship manoeuvre or winch payout (IPOPT)")
    op.add_argument("problem", help="problem TOML file (scenarios/optimization/)")
    op.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    op.add_argument("-o", "--output", help="the plan as a results NetCDF file (as `run` writes)")
    op.add_argument("--plot", metavar="DIR", help="write the plan's figures into DIR")
    op.add_argument("-v", "--verbose", action="store_true", help="IPOPT's iterations, on stderr")
    op.add_argument(
        "--backend",
        choices=["auto", "vm", "compiled"],
        default="auto",
        help="the node derivatives IPOPT evaluates: CasADi VM or compiled C (compiled once per "
        "model structure, 17-23 s at 12 elements; default: auto, compiled when cached)",
    )
    cg = command("codegen", _cmd_codegen, "self-contained C for the scenario's simulation")
    cg.add_argument("scenario", help="scenario TOML file")
    cg.add_argument("--out", required=True, help="folder for the generated sources")
    cg.add_argument("--build", action="store_true", help="also run make (needs a C compiler)")
    sw = command("sweep", _cmd_sweep, "design envelope: a grid of cases, in parallel")
    sw.add_argument("sweep", help="sweep TOML file (scenarios/sweeps/)")
    sw.add_argument("-o", "--output", required=True, help="results NetCDF file")
    sw.add_argument("--workers", type=int, default=1, help="local processes (default 1)")
    sw.add_argument("--scheduler", help="Dask scheduler address (or 'local' for an in-process one)")
    sw.add_argument("--resume", action="store_true", help="compute only cases missing in -o")
    sw.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    ex = command("export-moordyn", _cmd_export_moordyn, "the scenario as a MoorDyn v2 input")
    ex.add_argument("scenario", help="scenario TOML file (point body, crossflow drag, calm sea)")
    ex.add_argument("-o", "--output", required=True, help="folder for the MoorDyn files")
    clearance = "the system this far below MoorDyn's water surface [m] (default 1)"
    ex.add_argument("--clearance", type=float, default=1.0, help=clearance)
    im = command("import-moordyn", _cmd_import_moordyn, "a scenario from a MoorDyn v2 input")
    im.add_argument("input", help="MoorDyn v2 input file: one chain of lines and points")
    im.add_argument("-o", "--output", required=True, help="the scenario TOML file to write")
    im.add_argument(
        "--clearance",
        type=float,
        help="the MoorDyn system this far below its water surface [m] (default: what a towopt "
        "export's title says, else 0)",
    )
    pl = command("plot", _cmd_plot, "figures of a saved run or sweep")
    pl.add_argument("results", help="results NetCDF file from `towopt run` or `towopt sweep`")
    pl.add_argument("--out", help="folder for the figures (default: next to the file)")
    return ap


def main(argv=None) -> int:
    # pydantic scans every installed distribution for its plugins on the first model it
    # builds (~15 ms of each command's start-up); the command line uses none
    os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")
    try:
        args = parser().parse_args(argv)  # --help and --version print here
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


def entry() -> None:
    """The `towopt` command: `main`, then a quick exit. Python's own shutdown (freeing every
    CasADi expression and Function, clearing ~350 modules) takes 0.08-0.13 s after a steady
    solve against 0.03-0.05 s after `import casadi, numpy` (by hand), a fifth to a quarter
    of the command's time; the process ends anyway, so once the streams are flushed and the
    exit handlers have run (h5py's, tempfile's, the compiled stepper's), it ends without it
    (os._exit; docs/model.md §8.6). Every file a command writes is closed before `main`
    returns (results are written whole to a temporary file, then renamed)."""
    code = main()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe: the reader has gone
            pass
    atexit._run_exitfuncs()
    os._exit(code)


if __name__ == "__main__":
    entry()
