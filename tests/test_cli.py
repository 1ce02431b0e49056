"""The command line: JSON contract, plots, and clean failures."""

import json
import subprocess
import sys

import numpy as np
import pytest

from .conftest import run_cli as _run

SCENARIO = "scenarios/paper/cable460_straight.toml"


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


def test_negative_speed_override_is_rejected():
    out = _run("steady", SCENARIO, "--speed-knots", "-3")
    assert out.returncode == 2 and "--speed-knots" in out.stderr


def test_output_into_a_closed_pipe_ends_quietly(tmp_path):
    """`towopt steady ... | head -1`: the plot delays the last line until head has exited."""
    plot = tmp_path / "p.png"
    cmd = f"{sys.executable} -m towopt.cli steady {SCENARIO} --plot {plot} | head -1"
    out = subprocess.run(cmd, shell=True, capture_output=True, text=True)
    assert out.stdout.startswith("460 m paper cable") and "Traceback" not in out.stderr
