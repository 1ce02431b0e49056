"""Robustness: hard manoeuvres, interrupted runs, resume, bad and hostile input."""

import json
import os
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from towopt import build_system, generate_program, load_result, load_scenario, simulate

from .conftest import run_cli

HARD = sorted(Path("scenarios/robustness").glob("*.toml"))


@pytest.mark.parametrize("path", HARD, ids=[p.stem for p in HARD])
def test_hard_cases_run_through_with_sensible_results(path):
    run = simulate(build_system(load_scenario(path)), backend="vm")
    assert run.complete, run.message  # every step converged: the simulator refuses NaN/inf
    if path.stem.startswith("ship_stop"):
        assert run.body_depth.max() > run.body_depth[0] + 50  # the body sinks while stopped
    if path.stem == "slack_snap":
        assert run.tension_tow_point.max() > 10 * run.tension_tow_point[0]  # the snap load
    if path.stem == "speed_doubling":
        assert run.body_depth[-1] < run.body_depth[0] - 50  # faster: much shallower


def _cli(*args, **kw):
    return subprocess.Popen(
        [sys.executable, "-m", "towopt.cli", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        **kw,
    )


def _read_until(proc, text, timeout):
    """proc's stderr up to and including `text` [str]; fails if the process ends or
    `timeout` [s] passes first. Reads the pipe's descriptor directly, so that a later
    communicate() gets the rest."""
    fd, seen = proc.stderr.fileno(), b""
    deadline = time.monotonic() + timeout
    while text.encode() not in seen:
        ready, _, _ = select.select([fd], [], [], max(deadline - time.monotonic(), 0.0))
        chunk = os.read(fd, 65536) if ready else b""
        assert chunk, f"no {text!r} on stderr within {timeout} s: {seen.decode()!r}"
        seen += chunk
    return seen.decode()


def test_interrupted_run_leaves_a_valid_incomplete_file_and_resume_finishes_it(tmp_path):
    scenario = "scenarios/paper/cable460_uturn_10kn.toml"
    out = tmp_path / "run.nc"
    args = ("-o", str(out), "--backend", "vm", "--duration", "3000", "--dt", "0.2")
    proc = _cli("run", scenario, *args)  # with its progress bar on stderr
    # the bar's first "x real time" comes after the first chunk of steps: the run is under
    # way, with its interrupt handler installed, whatever the machine's speed
    early = _read_until(proc, "real time", timeout=300)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    err = early + err
    assert proc.returncode == 3, err
    assert "interrupted at t =" in err and "Traceback" not in err
    ds = load_result(out)
    assert ds.attrs["complete"] == 0 and 0 < ds["time"].values[-1] < 3000
    assert np.all(np.isfinite(ds["body_depth"].values))
    stopped = ds["time"].values[-1]

    resumed = _cli("run", scenario, *args, "-q", "--resume")
    _, err = resumed.communicate(timeout=120)
    assert resumed.returncode == 0, err
    ds = load_result(out)
    assert ds.attrs["complete"] == 1 and ds.attrs["resumed_at"] == stopped
    whole = simulate(build_system(load_scenario(scenario)), duration=3000.0, dt=0.2, backend="vm")
    np.testing.assert_allclose(ds["time"].values, whole.time, atol=1e-9)
    np.testing.assert_allclose(ds["body_depth"].values, whole.body_depth, rtol=1e-9)
    np.testing.assert_allclose(ds["tension_body"].values, whole.tension_body, rtol=1e-8)


BASE = Path("scenarios/paper/cable460_straight.toml").read_text()
BAD_FILES = [
    (
        "wrong type",
        BASE.replace("elements = 9", 'elements = "nine"'),
        "cable.sections.0.elements = 'nine'",
    ),
    (
        "units typo",
        BASE.replace("speed_knots = 10.0", "speed_kn = 10.0"),
        "tow.speed_kn: unknown key",
    ),
    (
        "unknown key",
        BASE.replace("[body]", "[body]\ncolour = 'red'"),
        "body.colour: unknown key",
    ),
    ("missing section", BASE[: BASE.index("[tow]")], "tow: missing"),
    (
        "negative value",
        BASE.replace("length = 335.0", "length = -335.0"),
        "cable.sections.0.length = -335.0",
    ),
    (
        "zero stiffness",
        BASE.replace("axial_stiffness = 2.625e7", "axial_stiffness = 0.0", 1),
        "axial_stiffness = 0.0",
    ),
    ("empty file", "", "empty file"),
    (
        "huge element count",
        BASE.replace("elements = 9", "elements = 1000000"),
        "less than or equal to 5000",
    ),
    ("bad drag law", BASE.replace('law = "bare"', 'law = "smooth"'), "cable.sections.0.drag"),
    ("not toml", "name = [unclosed", "not valid TOML"),
    (
        "bad track",
        BASE[: BASE.index("[tow]")] + '[tow]\ntype = "track"\nfile = "missing.csv"\n',
        "missing.csv: no such track file",
    ),
]


@pytest.mark.parametrize("label, text, message", BAD_FILES, ids=[b[0] for b in BAD_FILES])
def test_bad_scenario_files_give_one_line_naming_file_and_field(tmp_path, label, text, message):
    path = tmp_path / "case.toml"
    path.write_text(text)
    for command in (["steady", str(path)], ["run", str(path), "-q", "-o", str(tmp_path / "x.nc")]):
        proc = run_cli(*command)
        err = proc.stderr
        assert proc.returncode == 2, (label, err)
        assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
        assert str(path.parent) in err and message in err, err
    assert not (tmp_path / "x.nc").exists()


def test_non_utf8_file(tmp_path):
    path = tmp_path / "case.toml"
    path.write_bytes(BASE.encode("utf-16"))
    proc = run_cli("steady", str(path))
    assert proc.returncode == 2 and "not UTF-8" in proc.stderr and "Traceback" not in proc.stderr


HOSTILE = 'x"; system("touch /tmp/towopt_pwned"); /* $(rm -rf ~) ../../etc \n*/ `id`'


def test_hostile_names_never_reach_generated_code_unescaped(tmp_path):
    data = json.loads(json.dumps({"name": HOSTILE}))
    text = BASE.replace(
        'name = "460 m paper cable, straight tow at 10 kn"', f"name = {json.dumps(data['name'])}"
    )
    path = tmp_path / "hostile.toml"
    path.write_text(text)
    scenario = load_scenario(path)
    assert scenario.name == HOSTILE  # parsed as data, not evaluated
    out = generate_program(build_system(scenario), tmp_path / "gen")
    header = (out / "towopt_data.h").read_text()
    name_line = next(line for line in header.splitlines() if "TOWOPT_SCENARIO_NAME" in line)
    literal = name_line.split('"')[1]
    assert name_line.count('"') == 2 and not set(literal) & set('"\\;$`/*\n')
    assert sorted(p.name for p in out.iterdir()) == sorted(
        [
            "Makefile",
            "main.c",
            "stepper.c",
            "towopt_api.c",
            "towopt_api.h",
            "towopt_data.h",
            "towopt_model.c",
            "towopt_model.h",
            "towopt_stepper.h",
            "towopt_stepper_data.h",
            "towopt_work.h",
        ]
    )
    assert not os.path.exists("/tmp/towopt_pwned")
