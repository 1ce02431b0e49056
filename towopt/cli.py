"""Command line: `towopt steady SCENARIO.toml [--speed-knots U] [--json] [--plot FILE]`."""

import argparse
import json
import math
import sys

import numpy as np

from .frames import KNOT
from .scenario import ScenarioError, load_scenario
from .steady import SteadyError, solve_steady
from .system import build_system


def _steady_table(res, scenario) -> str:
    lines = [
        f"{scenario.name}",
        f"  tow speed            {res.speed:10.3f} m/s  ({res.speed / KNOT:.2f} kn)",
        f"  body depth           {res.depth:10.2f} m",
        f"  layback              {res.layback:10.2f} m",
        f"  body position        {np.array2string(res.body_position, precision=2)} m",
        "  roll, pitch, yaw     "
        + "  ".join(f"{a:7.2f}" for a in np.degrees(res.body_euler))
        + " deg",
        f"  tension at tow point {res.tension_tow_point:10.1f} N",
        f"  tension at body      {res.tension_body:10.1f} N",
        f"  Newton iterations    {res.iterations:10d}   |residual| {res.residual:.2e} N",
        "",
        "  element  tension [N]   top node x, y, z [m]",
    ]
    for e, t in enumerate(res.tension):
        x = res.nodes[e]
        lines.append(f"  {e:7d}  {t:11.1f}   {x[0]:9.2f} {x[1]:9.2f} {x[2]:9.2f}")
    return "\n".join(lines)


def _cmd_steady(args) -> int:
    scenario = load_scenario(args.scenario)
    system = build_system(scenario)
    velocity = None
    if args.speed_knots is not None:
        if not math.isfinite(args.speed_knots) or args.speed_knots < 0:
            raise ScenarioError(f"--speed-knots = {args.speed_knots}: must be a number >= 0")
        heading = math.radians(getattr(scenario.tow, "heading_deg", 0.0))
        u = args.speed_knots * KNOT
        velocity = (u * math.cos(heading), u * math.sin(heading), 0.0)
    res = solve_steady(system, velocity)
    if args.json:
        print(json.dumps(res.to_dict(), allow_nan=False))
    elif res.converged:
        print(_steady_table(res, scenario))
    if not res.converged:
        raise SteadyError(res.message)
    if args.plot:
        from .plotting import plot_profiles

        path = plot_profiles([res], [f"{res.speed / KNOT:.1f} kn"], args.plot, scenario.name)
        if not args.json:
            print(f"\n  profile plot: {path}")
    return 0


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="towopt", description=__doc__)
    sub = ap.add_subparsers(dest="command", required=True)
    st = sub.add_parser("steady", help="steady straight tow (or static) equilibrium")
    st.add_argument("scenario", help="scenario TOML file")
    st.add_argument("--speed-knots", type=float, help="override the tow speed [kn]")
    st.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    st.add_argument("--plot", metavar="FILE.png", help="write the cable profile figure")
    st.set_defaults(run=_cmd_steady)
    return ap


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    try:
        return args.run(args)
    except (ScenarioError, SteadyError) as exc:
        print(f"towopt: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
