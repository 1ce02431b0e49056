"""Helpers the study scripts share: where the towopt that ran comes from, figures and
report lines, scenario variants built from files (studies/*/run_*.py import this)."""

import contextlib
import copy
import os
import subprocess
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

import towopt
from towopt import parse_scenario
from towopt.scenario import read_toml


def git(folder: Path, *args: str) -> str:
    """A git command's output in `folder` ('' outside a checkout)."""
    command = ["git", "--no-optional-locks", "-C", str(folder), *args]
    return subprocess.run(command, capture_output=True, text=True).stdout.strip()


def towopt_source() -> str:
    """Where the towopt that ran comes from: its folder and git commit, clean or not."""
    folder = Path(towopt.__file__).resolve().parent
    commit = git(folder, "rev-parse", "--short", "HEAD")
    if not commit:
        return f"towopt from `{folder}` (not a git checkout)"
    dirty = git(folder, "status", "--porcelain", "--", ".")
    state = "with uncommitted changes" if dirty else "clean"
    return f"towopt from `{folder}`, git commit {commit} ({state})"


@contextlib.contextmanager
def fresh_compile_cache():
    """An empty compile cache (TOWOPT_CACHE) for the block, so that compile times are real;
    removed after, and the process's own cache variable restored (later benchmarks of one
    run keep theirs)."""
    saved = os.environ.get("TOWOPT_CACHE")
    with tempfile.TemporaryDirectory() as cache:
        os.environ["TOWOPT_CACHE"] = cache
        try:
            yield Path(cache)
        finally:
            if saved is None:
                os.environ.pop("TOWOPT_CACHE", None)
            else:
                os.environ["TOWOPT_CACHE"] = saved


def save(fig, folder: Path, name: str) -> str:
    """Write a figure into `folder` and close it; returns its file name."""
    folder.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(folder / name, dpi=110)
    plt.close(fig)
    return name


def figure_line(name: str, what: str) -> str:
    """The Markdown line showing figures/`name`."""
    return f"![{what}](figures/{name})"


def warning_text(warnings) -> str:
    return "; ".join(warnings) if warnings else "none"


def read_scenario(path: Path) -> dict:
    """A scenario file's data, to change before parsing."""
    return copy.deepcopy(read_toml(path, "[cable], [body], [tow]"))


def scenario(data: dict, name: str, base_dir: Path):
    """The scenario of `data`, named, its files found relative to `base_dir`."""
    return parse_scenario({**data, "name": name}, name, str(base_dir))
