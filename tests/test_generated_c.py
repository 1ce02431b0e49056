"""Simulation through generated C (docs/model.md §11): the standalone program, the embedding API
and the Python backend give the same run.

Consistency checks, not validation: one model through three drivers. Each step converges to
1e-9 of the force scale, so runs agree to about that fraction; rtol 1e-8 leaves 10x for what
carries over from step to step.
"""

import csv
import shutil
import subprocess

import numpy as np
import pytest

from towopt import build_program, build_system, generate_program, load_scenario, simulate
from towopt.compile import find_compiler

from .conftest import BARE

UTURN = "scenarios/paper/cable460_uturn_15kn.toml"
QUICK = "-O0"  # half the compile time; the module's own program keeps the default -O1 build
pytestmark = pytest.mark.skipif(
    find_compiler() is None or shutil.which("make") is None, reason="needs a C compiler and make"
)

HOST = r"""
#include <math.h>
#include <stdio.h>
#include "towopt_api.h"
#include "towopt_data.h"
/* drive the tow point from the host (here: the built-in path evaluated by the host), and
   run the built-in path alongside; print the largest difference in the outputs */
int main(void) {
  towopt_sim *host = towopt_alloc(), *own = towopt_alloc();
  double tow[9], a[TOWOPT_N_OUTPUTS], b[TOWOPT_N_OUTPUTS], worst = 0.0, dt = 0.1;
  int i, k;
  for (i = 0; i < 3000; ++i) {
    towopt_tow_state(towopt_time(host) + dt, tow); /* where the tow point is at the step's end */
    if (towopt_step_with_tow(host, dt, tow) || towopt_step(own, dt)) return 3;
    towopt_outputs(host, a);
    towopt_outputs(own, b);
    for (k = 0; k < TOWOPT_N_OUTPUTS; ++k)
      if (fabs(a[k] - b[k]) / (1.0 + fabs(b[k])) > worst) worst = fabs(a[k] - b[k]) / (1.0 + fabs(b[k]));
  }
  printf("%.3e %.6f\n", worst, b[2]);
  towopt_free(host);
  towopt_free(own);
  return 0;
}
"""


@pytest.fixture(scope="module")
def program(tmp_path_factory):
    out = tmp_path_factory.mktemp("generated")
    generate_program(build_system(load_scenario(UTURN)), out)
    return build_program(out)  # the Makefile builds with -Wall -Werror


def _read(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def test_generated_program_matches_the_python_backend(program, tmp_path):
    out = tmp_path / "run.csv"
    run = subprocess.run(
        [str(program), "--duration", "300", "--output", str(out)], capture_output=True, text=True
    )
    assert run.returncode == 0, run.stderr
    c = _read(out)
    py = simulate(build_system(load_scenario(UTURN)), duration=300.0, backend="vm")
    np.testing.assert_allclose(c["time_s"], py.time, atol=1e-9)
    np.testing.assert_allclose(c["body_depth_m"], py.body_depth, rtol=1e-8)
    np.testing.assert_allclose(c["tension_body_N"], py.tension_body, rtol=1e-8)
    np.testing.assert_allclose(c["tension_tow_point_N"], py.tension_tow_point, rtol=1e-8)
    for k, name in enumerate("xyz"):  # the end forces themselves, [N]: 1e-8 of their size
        scale = 1e-8 * np.abs(py.tow_point_force).max()
        np.testing.assert_allclose(
            c[f"tow_point_force_{name}_N"], py.tow_point_force[:, k], atol=scale
        )
        scale = 1e-8 * np.abs(py.body_force).max()
        np.testing.assert_allclose(c[f"body_force_{name}_N"], py.body_force[:, k], atol=scale)
    declination, azimuth = py.tow_point_angles
    np.testing.assert_allclose(c["tow_point_declination_deg"], declination, atol=1e-6)
    np.testing.assert_allclose(c["tow_point_azimuth_deg"], azimuth, atol=1e-6)
    assert c["body_depth_m"].max() > c["body_depth_m"][0] + 1.0  # the turn happened


def test_program_help_and_bad_arguments(program):
    help_ = subprocess.run([str(program), "--help"], capture_output=True, text=True)
    assert help_.returncode == 0 and "CSV" in help_.stdout and "tension" in help_.stdout
    bad = subprocess.run([str(program), "--dt", "-1"], capture_output=True, text=True)
    assert bad.returncode == 2 and "bad argument" in bad.stderr
    # neither rounded silently (0.3 used to become 0 rows apart: a division by zero)
    every = subprocess.run([str(program), "--every", "0.3"], capture_output=True, text=True)
    assert every.returncode == 2 and "whole number" in every.stderr
    args = [str(program), "--duration", "0.5", "--dt", "0.2"]
    steps = subprocess.run(args, capture_output=True, text=True)
    assert steps.returncode == 2 and "whole number of steps" in steps.stderr


def _host_run(program, tmp_path):
    """Build HOST against a generated program's library and run it: (worst, depth)."""
    folder = program.parent
    src = tmp_path / "host.c"
    src.write_text(HOST)
    exe = tmp_path / "host"
    cc = find_compiler()
    build = subprocess.run(
        [
            cc,
            "-O1",
            "-Wall",
            "-Werror",
            "-I",
            str(folder),
            str(src),
            str(folder / "libtowopt.a"),
            "-lm",
            "-o",
            str(exe),
        ],
        capture_output=True,
        text=True,
    )
    assert build.returncode == 0, build.stderr
    run = subprocess.run([str(exe)], capture_output=True, text=True)
    assert run.returncode == 0
    worst, depth = (float(x) for x in run.stdout.split())
    return worst, depth


def test_host_driven_run_through_the_embedding_api_matches_the_built_in_path(program, tmp_path):
    worst, depth = _host_run(program, tmp_path)
    assert worst < 1e-9 and depth > 100.0  # the host sums time without compensation


def test_host_tow_states_are_interpolated_to_generalized_alphas_evaluation_time(tmp_path):
    # generalized-alpha evaluates the equations at t + (1 - alpha_f) dt; the host gives the
    # tow state at the step's end and the API interpolates it with the step's start. On a
    # straight tow at constant speed the tow point moves linearly in time, so the
    # interpolation is exact and the host-driven run is the built-in one; weighting the
    # ends the other way round would put the tow point alpha_f dt U off (~1 m here)
    sc = load_scenario("scenarios/paper/cable460_straight.toml")
    settings = sc.simulation.model_copy(update={"integrator": "generalized-alpha"})
    out = tmp_path / "generated"
    generate_program(build_system(sc.model_copy(update={"simulation": settings})), out)
    assert "TOWOPT_ALPHA_F 0.4" in (out / "towopt_data.h").read_text()  # rho_inf 0.8
    worst, depth = _host_run(build_program(out, flags=QUICK), tmp_path)
    assert worst < 1e-9 and depth > 100.0


def test_generated_program_carries_the_ship_motion_in_waves(tmp_path):
    # the wave-frequency tow-point motion is part of the tow path, so it is in the generated
    # step and tow functions: the program and the Python backend give the same run
    sea = load_scenario("scenarios/examples/sea_state.toml")
    system = build_system(sea)
    program = build_program(generate_program(system, tmp_path / "sea"), flags=QUICK)
    out = tmp_path / "sea.csv"
    args = [str(program), "--duration", "60", "--every", "2", "--output", str(out)]
    run = subprocess.run(args, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    c = _read(out)
    py = simulate(system, duration=60.0, backend="vm")
    np.testing.assert_allclose(c["time_s"], py.time, atol=1e-9)
    np.testing.assert_allclose(c["tension_tow_point_N"], py.tension_tow_point, rtol=1e-8)
    np.testing.assert_allclose(c["body_depth_m"], py.body_depth, rtol=1e-8)
    assert np.ptp(c["tension_tow_point_N"][py.time > 30]) > 5e3  # the sea is in it


def tension_winch():
    """A point body towed from 5 to 6 kn by a constant-tension winch (its length a
    coordinate of the model)."""
    from towopt import parse_scenario

    section = BARE  # one 335 m bare section
    data = {
        "cable": {"sections": [section]},
        "body": {"type": "point", "mass": 500.0, "drag_area": 4.0},
        "tow": {
            "type": "legs",
            "speed_knots": 5.0,
            "legs": [{"type": "straight", "length": 100.0}],
            "speed_changes": [{"time": 20.0, "speed_knots": 6.0}],
        },
        "winch": {"mode": "tension", "target_tension": 30000.0},
        "simulation": {"dt": 0.2, "output_every": 5},
    }
    return parse_scenario(data, "tension winch")


@pytest.mark.parametrize("mode", ["length", "tension"])
def test_generated_program_carries_the_winch(tmp_path, mode):
    # a length winch's schedule is a closed-form path of the parameters, like the tow path;
    # a tension winch is a coordinate of the model: either way it is in the generated steps
    # and outputs, the program's run is the Python run, and a host driving the tow point
    # through the embedding API gets the winch too (its run is the built-in path's)
    scenario = (
        load_scenario("scenarios/examples/payout.toml") if mode == "length" else tension_winch()
    )
    system = build_system(scenario)
    program = build_program(generate_program(system, tmp_path / mode), flags=QUICK)
    out = tmp_path / "winch.csv"
    args = [str(program), "--duration", "120", "--output", str(out)]
    run = subprocess.run(args, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    c = _read(out)
    py = simulate(system, duration=120.0, backend="vm")
    assert py.cable_length[-1] > py.cable_length[0] + 10.0  # it paid out
    np.testing.assert_allclose(c["body_depth_m"], py.body_depth, rtol=1e-8)
    np.testing.assert_allclose(c["tension_tow_point_N"], py.tension_tow_point, rtol=1e-8)
    worst, depth = _host_run(program, tmp_path)
    assert worst < 1e-9 and depth > 50.0
