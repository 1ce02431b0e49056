"""What the gallery's executed examples share: run the command line in process and show its
output, and embed figures in the page (each returns the Markdown for the page to print).
Anything that fails raises, and fails the build."""

import base64
import contextlib
import io
import shlex
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent  # the repository: scenario paths start here
WORK = Path(tempfile.mkdtemp(prefix="towopt-docs-"))  # what the examples write


def towopt(command: str, expect: int = 0) -> str:
    """Run `towopt COMMAND` (from the repository's root): the command and its output as a
    text block; a different exit status than `expect` raises."""
    import os

    from towopt.cli import main

    out, err = io.StringIO(), io.StringIO()
    here = os.getcwd()
    os.chdir(ROOT)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(shlex.split(command))
    finally:
        os.chdir(here)
    text = (out.getvalue() + err.getvalue()).rstrip()
    if code != expect:
        raise RuntimeError(f"towopt {command}: exit status {code}, expected {expect}\n{text}")
    shown = command.replace(str(WORK) + "/", "")
    return f"```text\n$ towopt {shown}\n{text}\n```\n"


def figure(path_or_fig, alt: str, width: int = 720) -> str:
    """A PNG file, or a matplotlib Figure (closed afterwards), embedded as an image."""
    if isinstance(path_or_fig, str | Path):
        data = Path(path_or_fig).read_bytes()
    else:
        import matplotlib.pyplot as plt

        buffer = io.BytesIO()
        path_or_fig.savefig(buffer, format="png", dpi=90, bbox_inches="tight")
        plt.close(path_or_fig)
        data = buffer.getvalue()
    encoded = base64.b64encode(data).decode()
    return f'<img alt="{alt}" width="{width}" src="data:image/png;base64,{encoded}">\n'


def scenario(name: str) -> Path:
    """A shipped scenario (or sweep, problem) file by its path under scenarios/."""
    return ROOT / "scenarios" / name
