"""The command line: JSON contract, plots, clean failures, and what a newcomer reads first
(version, help, the README's flags, titles and units)."""

import argparse
import json
import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from towopt import load_result
from towopt.cli import EXIT_CODES, EXIT_MEANINGS, parser
from towopt.results import write_dataset

from .conftest import run_cli as _run

ROOT = Path(__file__).parents[1]
SCENARIO = "scenarios/paper/cable460_straight.toml"
PROBLEM = "scenarios/optimization/fastest_uturn.toml"
SWEEP = "scenarios/sweeps/paper460_envelope.toml"


def _subcommands(ap: argparse.ArgumentParser) -> argparse._SubParsersAction:
    return next(a for a in ap._actions if isinstance(a, argparse._SubParsersAction))


def commands(ap: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    """The subcommands' parsers, by name."""
    return dict(_subcommands(ap).choices)


def options(ap: argparse.ArgumentParser) -> dict[str, argparse.Action]:
    """A parser's actions by each of their option strings (-o, --output, ...)."""
    return {flag: a for a in ap._actions for flag in a.option_strings}


def test_steady_json_has_the_documented_fields(tmp_path):
    plot = tmp_path / "profile.png"
    out = _run("steady", SCENARIO, "--json", "--speed-knots", "5", "--plot", str(plot))
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["converged"] is True
    assert abs(data["speed"] - 5 * 0.514444) < 1e-9
    assert len(data["body"]["position"]) == 3 and len(data["body"]["euler_deg"]) == 3
    assert data["body"]["depth"] == data["body"]["position"][2]
    assert data["layback"] > 0
    assert len(data["tension"]["elements"]) == 12 and len(data["nodes"]) == 13
    # "tension" at the ends is the end force's magnitude, which the JSON gives as a vector too
    assert data["tension"]["tow_point"] == pytest.approx(np.linalg.norm(data["tow_point_force"]))
    assert data["tension"]["body"] == pytest.approx(np.linalg.norm(data["body_force"]))
    assert 0 < data["tow_point_declination_deg"] < 90 and data["tow_point_azimuth_deg"] == 180
    assert plot.stat().st_size > 10_000


def test_steady_table_is_readable():
    out = _run("steady", SCENARIO)
    assert out.returncode == 0 and "body depth" in out.stdout and "tension at body" in out.stdout


def test_bad_scenario_exits_nonzero_with_one_line_and_no_traceback(tmp_path):
    """A real process, for once: the exit status and stderr as a shell sees them."""
    bad = tmp_path / "bad.toml"
    bad.write_text(open(SCENARIO).read().replace("elements = 9", "elements = -9"))
    cmd = [sys.executable, "-m", "towopt.cli", "steady", str(bad)]
    out = subprocess.run(cmd, capture_output=True, text=True)
    assert out.returncode == 2
    assert "Traceback" not in out.stderr
    assert (
        "cable.sections.0.elements = -9" in out.stderr and len(out.stderr.strip().splitlines()) == 1
    )


def test_the_command_ends_without_pythons_shutdown_and_loses_nothing(tmp_path):
    """The installed command leaves by os._exit once main has returned (`cli.entry`): the
    exit status, the output on stdout and a results file written just before must all be
    there, whole, as if the interpreter had shut down normally."""
    out_file = tmp_path / "run.nc"
    cmd = [sys.executable, "-m", "towopt.cli", "run", SCENARIO, "-o", str(out_file)]
    buffered = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}  # as a shell's
    run = subprocess.run(
        [*cmd, "--duration", "20", "--dt", "1", "--backend", "vm"],
        capture_output=True,
        text=True,
        env=buffered,
    )
    assert run.returncode == 0, run.stderr
    assert f"results: {out_file}" in run.stdout
    ds = load_result(out_file)
    assert ds.attrs["complete"] and ds.attrs["steps"] == 20 and float(ds.time[-1]) == 20.0
    assert np.isfinite(ds.body_depth).all()
    steady = subprocess.run(
        [sys.executable, "-m", "towopt.cli", "steady", SCENARIO, "--json"],
        capture_output=True,
        text=True,
        env=buffered,
    )
    assert steady.returncode == 0 and json.loads(steady.stdout)["converged"]


def test_negative_speed_override_is_rejected():
    out = _run("steady", SCENARIO, "--speed-knots", "-3")
    assert out.returncode == 2 and "--speed-knots" in out.stderr


def test_output_into_a_closed_pipe_ends_quietly(tmp_path):
    """`towopt steady ... | head -1`: the plot delays the last line until head has exited."""
    plot = tmp_path / "p.png"
    cmd = f"{sys.executable} -m towopt.cli steady {SCENARIO} --plot {plot} | head -1"
    out = subprocess.run(cmd, shell=True, capture_output=True, text=True)
    assert out.stdout.startswith("steady straight tow at 10.00 kn")
    assert "Traceback" not in out.stderr and "BrokenPipe" not in out.stderr


# --- version and help ----------------------------------------------------------------------


def test_version_is_the_version_the_package_declares():
    declared = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    out = _run("--version")
    assert out.returncode == 0 and out.stdout == f"towopt {declared}\n"


def test_top_level_help_lists_every_command_on_one_line_with_the_exit_statuses(monkeypatch):
    monkeypatch.setenv("COLUMNS", "80")  # a terminal's usual width: no command's line wraps
    out = _run("--help")
    assert out.returncode == 0
    lines = out.stdout.splitlines()
    listed = {a.dest: a.help for a in _subcommands(parser())._choices_actions}
    assert set(listed) == set(commands(parser()))
    width = max(map(len, listed)) + 2
    for name, help in listed.items():
        assert f"    {name:<{width}}{help}" in lines, (
            f"`{name}` is not listed on one line of its own"
        )
    for code, meaning in EXIT_MEANINGS.items():
        assert f"  {code}  {meaning}" in lines
    assert {code for _, code in EXIT_CODES} <= set(EXIT_MEANINGS)
    assert "EXIT_CODES" not in out.stdout and "Heavy modules" not in out.stdout  # no docstring


# --- the README's flags against the parser ---------------------------------------------------

USAGE_HEADING = "## Command line"


def readme_commands() -> list[tuple[str, str]]:
    """(command, the rest of the line) for every `towopt COMMAND ...` the README shows, in
    code blocks and inline code; `towopt --version` gives ("", "--version")."""
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```[^\n]*\n(.*?)```", text, flags=re.S)
    inline = re.findall(r"`([^`\n]+)`", re.sub(r"```.*?```", "", text, flags=re.S))
    found = []
    for snippet in [line for b in blocks for line in b.splitlines()] + inline:
        for shell_command in snippet.split("&&"):
            m = re.match(r"\s*(?:\$\s+)?towopt\s+(\w[\w-]*)?(.*)", shell_command)
            if m:
                found.append((m.group(1) or "", m.group(2)))
    return found


def flags_in(text: str) -> list[tuple[str, set[str] | None]]:
    """Each -x / --flag in a usage text, with the values it lists as `a|b|c` (or None)."""
    pattern = r"(?<![\w-])(--?[a-zA-Z][\w-]*)(?:[ =]([\w.]+(?:\|[\w.]+)+))?"
    return [(f, set(v.split("|")) if v else None) for f, v in re.findall(pattern, text)]


def test_every_flag_the_readme_shows_exists_with_the_values_it_lists():
    """`towopt --version` is checked on the top level, `towopt COMMAND --help` on every command."""
    ap = parser()
    subs = commands(ap)
    wrong = []
    for name, rest in readme_commands():
        if name and not name.isupper() and name not in subs:
            wrong.append(f"towopt {name}: no such command")
            continue
        targets = list(subs.values()) if name.isupper() else [subs[name] if name else ap]
        for flag, values in flags_in(rest):
            for known in map(options, targets):
                action = known.get(flag)
                if action is None:
                    wrong.append(f"towopt {name} {flag}: no such option")
                elif values and action.choices is not None and not values <= set(action.choices):
                    wrong.append(
                        f"towopt {name} {flag} {'|'.join(sorted(values))}: not its choices"
                    )
    assert not wrong, wrong


def test_the_readme_usage_block_lists_every_option_of_every_command():
    text = (ROOT / "README.md").read_text()
    block = re.search(r"```text\n(.*?)```", text[text.index(USAGE_HEADING) :], flags=re.S)
    assert block is not None
    usage = {}
    for line in block.group(1).splitlines():
        name, _, rest = line.removeprefix("towopt ").partition(" ")
        usage[name] = dict(flags_in(rest)) if not name.startswith("-") else {}
    ap = parser()
    assert "--version" in usage and set(usage) - {"--version"} == set(commands(ap))
    missing = []
    for name, sub in commands(ap).items():
        shown = usage[name]
        for action in sub._actions:
            if action.option_strings in ([], ["-h", "--help"]):  # positionals, help
                continue
            flag = next((f for f in action.option_strings if f in shown), None)
            if flag is None:
                missing.append(f"towopt {name} {action.option_strings[-1]}")
            elif action.choices is not None and shown[flag] != set(action.choices):
                missing.append(f"towopt {name} {flag}: choices {sorted(action.choices)}")
    assert not missing, missing


# --- input checks before any computation -------------------------------------------------------


@pytest.mark.parametrize("side", ["port", "starboard"])
def test_a_turn_direction_without_a_turn_radius_is_an_error(side, nothing_is_built):
    out = _run("steady", SCENARIO, "--turn", side)
    assert out.returncode == 2 and not out.stdout
    assert out.stderr.count("\n") == 1
    assert f"--turn {side}" in out.stderr and "needs --turn-radius" in out.stderr


def test_a_turn_direction_with_its_radius_turns_that_way():
    out = _run("steady", SCENARIO, "--turn-radius", "800", "--turn", "port")
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("steady port turn of radius 800.0 m at 10.00 kn")


def test_a_step_longer_than_the_run_is_refused(tmp_path, nothing_is_built):
    out = _run("run", SCENARIO, "--dt", "50", "--duration", "40", "-o", str(tmp_path / "r.nc"))
    assert out.returncode == 2 and out.stderr.count("\n") == 1
    assert "--dt = 50 s is longer than the run (--duration = 40 s)" in out.stderr
    assert not (tmp_path / "r.nc").exists()


# The paper cable's shortest element is its bare section's 335 m / 9 = 37.2 m, which the water
# passes in 7.24 s at 10 kn: the tow's shortest time scale (still water, no waves). A step
# beyond half of it is warned (fewer than 2 steps cannot represent it), and one of about a
# tenth of it, rounded down to 1, 2 or 5 x 10^k, is suggested: 0.5 s.
TIME_SCALE = 335.0 / 9 / (10 * 1852 / 3600)


def test_a_step_beyond_half_the_tows_time_scale_warns_with_a_suggestion(tmp_path):
    out = _run(
        "run", SCENARIO, "--dt", "20", "--duration", "40", "-q", "-o", str(tmp_path / "r.nc")
    )
    assert out.returncode == 0, out.stderr
    (warning,) = [line for line in out.stderr.splitlines() if "--dt = 20 s" in line]
    assert f"{TIME_SCALE:.3g} s the water takes to pass the shortest element" in warning
    assert "37.2 m at 10.0 kn" in warning and "use --dt 0.5" in warning


def test_under_strict_a_step_beyond_the_time_scale_fails_before_the_run(tmp_path, nothing_is_built):
    out = _run(
        "run", SCENARIO, "--dt", "20", "--duration", "40", "--strict", "-o", str(tmp_path / "r.nc")
    )
    assert out.returncode == 4 and not (tmp_path / "r.nc").exists()


def test_a_step_within_half_the_time_scale_is_not_warned(tmp_path):
    dt = 3.6  # just below 7.24 / 2
    assert dt < TIME_SCALE / 2
    args = ("--dt", str(dt), "--duration", str(2 * dt), "-q", "--strict")
    out = _run("run", SCENARIO, *args, "-o", str(tmp_path / "r.nc"))
    assert out.returncode == 0 and not out.stderr, out.stderr


@pytest.mark.parametrize("command", ["steady", "run", "design", "codegen"])
def test_a_problem_file_given_for_a_scenario_says_so(command, tmp_path, nothing_is_built):
    extra = {"run": ["-o", str(tmp_path / "r.nc")], "codegen": ["--out", str(tmp_path)]}
    extra["design"] = ["--target-depth", "300"]
    out = _run(command, PROBLEM, *extra.get(command, []))
    assert out.returncode == 2 and out.stderr.count("\n") == 1, out.stderr
    assert f"this is a problem file; {command} takes a scenario file" in out.stderr
    assert "`towopt optimize`" in out.stderr and "unknown" not in out.stderr


@pytest.mark.parametrize("given, kind", [(SCENARIO, "scenario"), (SWEEP, "sweep")])
def test_optimize_given_another_file_says_it_takes_a_problem_file(given, kind, nothing_is_built):
    out = _run("optimize", given)
    assert out.returncode == 2 and out.stderr.count("\n") == 1
    assert f"this is a {kind} file; optimize takes a problem file" in out.stderr
    assert "scenarios/optimization/" in out.stderr and "extra" not in out.stderr


def test_sweep_given_a_scenario_says_it_takes_a_sweep_file(tmp_path, nothing_is_built):
    out = _run("sweep", SCENARIO, "-o", str(tmp_path / "s.nc"))
    assert out.returncode == 2 and "this is a scenario file; sweep takes a sweep file" in out.stderr


# --- what the summaries say ------------------------------------------------------------------


def test_a_failed_first_step_is_named_in_the_summary(tmp_path):
    # a 10 m turning circle at 15 kn from t = 0 in 100 s steps, without retries: the first
    # step's Newton cannot converge
    text = open(SCENARIO).read().split("[tow]")[0]
    turn = '[tow]\ntype = "turn"\nspeed_knots = 15.0\nradius = 10.0\nangle_deg = 720.0\n'
    scenario = tmp_path / "hopeless.toml"
    scenario.write_text(text + turn + "[simulation]\nmax_halvings = 0\n")
    out = _run(
        "run", str(scenario), "--dt", "100", "--duration", "200", "-q", "-o", str(tmp_path / "h.nc")
    )
    assert out.returncode == 3
    header = out.stdout.splitlines()[0]
    assert "the first step failed, nothing simulated" in header
    assert "stopped at t = 0.0000 s" in header and "|residual| =" in header
    assert "0.0 s simulated" not in out.stdout and "0 steps" not in out.stdout


def test_a_resumed_sweep_counts_the_cases_from_before_and_now(tmp_path):
    sweep = tmp_path / "speeds.toml"
    sweep.write_text(
        f'scenario = "{(ROOT / SCENARIO).resolve()}"\n[parameters]\n"tow.speed_knots" = [5.0, 10.0]\n'
    )
    output = tmp_path / "speeds.nc"
    assert _run("sweep", str(sweep), "-o", str(output), "-q").returncode == 0
    ds = load_result(output)  # as if the run had stopped before its second case
    ds["status"] = (ds["status"].dims, np.array(["ok", "missing"]))
    write_dataset(ds, output)
    out = _run("sweep", str(sweep), "-o", str(output), "-q", "--resume")
    assert out.returncode == 0, out.stderr
    assert "2 cases, 2 ok, 0 failed, 0 missing" in out.stdout
    assert "(1 from before the resume, 1 computed now)" in out.stdout


def test_the_steady_table_prints_positions_in_fixed_notation_with_units():
    out = _run("steady", SCENARIO, "--turn-radius", "600")  # a turn: the body off the track
    assert out.returncode == 0, out.stderr
    table = [line for line in out.stdout.splitlines() if "|residual|" not in line]
    assert not [line for line in table if re.search(r"\d[eE][+-]?\d", line)]
    (position,) = [line for line in table if "body position" in line]
    assert re.fullmatch(
        r"\s+body position\s+x -?\d+\.\d\d, y -?\d+\.\d\d, z \d+\.\d\d m .*", position
    )


def test_titles_say_what_was_solved_not_the_scenarios_name():
    # the scenario's name says "straight tow at 10 kn"; the state solved is at 3 kn
    out = _run("steady", SCENARIO, "--speed-knots", "3")
    assert out.stdout.startswith("steady straight tow at 3.00 kn, 460.0 m of cable")
    assert "10 kn" not in out.stdout


def test_the_design_title_gives_the_cable_it_designed():
    out = _run("design", SCENARIO, "--target-depth", "350")
    assert out.returncode == 0, out.stderr
    first, title = out.stdout.splitlines()[:2]
    total = float(re.search(r"the whole cable (\d+\.\d+) m", first).group(1))
    assert total > 500  # deeper than the 460 m cable's 288 m: a longer cable
    assert title.startswith(f"steady straight tow at 10.00 kn, {total:.1f} m of cable")


def test_tables_print_tensions_in_kn_and_json_stays_in_newtons():
    table = _run("steady", SCENARIO).stdout
    data = json.loads(_run("steady", SCENARIO, "--json").stdout)
    tension_lines = [line for line in table.splitlines() if "tension" in line]
    assert tension_lines and all("kN" in line for line in tension_lines)
    assert not [line for line in tension_lines if re.search(r"\d N\b", line)]
    shown = float(re.search(r"tension at tow point\s+(\d+\.\d+) kN", table).group(1))
    assert shown == pytest.approx(data["tension"]["tow_point"] / 1e3, abs=5e-4)


def test_the_tests_compile_into_a_cache_of_their_own():
    from towopt.compile import cache_dir

    assert cache_dir() != Path.home() / ".cache" / "towopt"
    assert cache_dir().name.startswith("towopt-test-cache-")


def test_the_optimize_summary_says_what_was_asked_and_of_which_tow(tmp_path):
    # the scenario is named "straight tow at 10 kn"; the problem is a dive, coarse to be quick
    problem = tmp_path / "dive.toml"
    problem.write_text(
        f'scenario = "{(ROOT / SCENARIO).resolve()}"\nkind = "depth"\nintervals = 10\n'
        "depth_change = 5.0\n"
    )
    out = _run("optimize", str(problem), "--backend", "vm")
    assert out.returncode == 0, out.stderr
    summary = out.stdout.splitlines()[0]  # no IPOPT banner before it
    assert "s with VM node derivatives" in summary
    assert summary.startswith(
        "fastest +5 m change of the body depth by speed alone, from 10.00 kn with 460.0 m of cable"
    )
    assert "straight tow" not in summary and "optimum T = " in summary


def test_optimize_writes_valid_json_the_plan_as_a_run_file_and_its_figures(tmp_path):
    # stdout is the JSON alone (IPOPT's banner and iterations never reach it); -o holds the
    # plan in a run's layout, whose body depth is the plan's; --plot draws its controls
    from towopt import load_result

    problem = tmp_path / "dive.toml"
    problem.write_text(
        f'scenario = "{(ROOT / SCENARIO).resolve()}"\nkind = "depth"\nintervals = 10\n'
        "depth_change = 5.0\n"
    )
    plan, figures = tmp_path / "plan.nc", tmp_path / "figures"
    out = _run("optimize", str(problem), "--json", "-o", str(plan), "--plot", str(figures), "-v")
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    assert result["status"] == "success" and "iter" in out.stderr  # IPOPT's log, on stderr
    run = load_result(plan)
    np.testing.assert_allclose(run.body_depth, result["body_depth"], atol=1e-6)
    assert json.loads(run.attrs["plan"])["final_time"] == result["final_time"]
    assert {"plan_controls.png", "plan_tension.png", "time_histories.png"} <= {
        p.name for p in figures.iterdir()
    }
    # the plan flown from its controls: accurate to 2 % of the 5 m it plans (0.1 m)
    assert 0 < result["flown_max_depth_difference"] < 0.1
    # the peak pull of the plan, and of the plan flown (the accurate one, §10.6): that of the
    # run `fly` makes of the same plan here (IPOPT and the simulator are deterministic)
    from towopt import build_system, load_scenario
    from towopt.ocp import fly, load_problem, optimize

    spec, problem_ = load_problem(problem)
    system = build_system(load_scenario(spec.scenario))
    flown = fly(system, optimize(system, problem_))
    assert result["peak_tension_tow_point"] == max(result["tension_tow_point"])
    assert result["flown_peak_tension_tow_point"] == pytest.approx(
        float(flown.tension_tow_point.max()), rel=1e-9
    )
