"""What the gallery's executed examples share: run the command line in process and show its
output, and embed figures in the page (each returns the Markdown for the page to print).
The examples run in a scratch folder of their own (`WORK`, the working directory while the
site builds) that sees the repository's `scenarios/`, so they read as a user's session run
from the repository's root. Anything that fails raises, and fails the build."""

import base64
import contextlib
import io
import shlex
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent  # the repository
WORK = Path(tempfile.gettempdir()) / "towopt-docs"  # what the examples write


def prepare() -> Path:
    """A fresh scratch folder that sees the repository's scenarios/."""
    import shutil

    shutil.rmtree(WORK, ignore_errors=True)
    WORK.mkdir(parents=True)
    (WORK / "scenarios").symlink_to(ROOT / "scenarios")
    return WORK


def towopt(command: str, expect: int = 0) -> str:
    """Run `towopt COMMAND`: the command and its output as a text block; a different exit
    status than `expect` raises."""
    from towopt.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(shlex.split(command))
    text = (out.getvalue() + err.getvalue()).rstrip()
    if code != expect:
        raise RuntimeError(f"towopt {command}: exit status {code}, expected {expect}\n{text}")
    return f"```text\n$ towopt {command}\n{text}\n```\n"


def figure(path_or_fig, alt: str, width: int = 720) -> str:
    """A PNG file, or a matplotlib Figure (closed afterwards), embedded as an image."""
    if isinstance(path_or_fig, str | Path):
        data = Path(path_or_fig).read_bytes()
    else:
        buffer = io.BytesIO()
        path_or_fig.savefig(buffer, format="png", dpi=90, bbox_inches="tight")
        if hasattr(path_or_fig, "number"):  # a pyplot figure: close it
            import matplotlib.pyplot as plt

            plt.close(path_or_fig)
        data = buffer.getvalue()
    encoded = base64.b64encode(data).decode()
    return f'<img alt="{alt}" width="{width}" src="data:image/png;base64,{encoded}">\n'


def show_file(path: str, language: str = "toml") -> str:
    """A shipped file's text as a code block."""
    return f"```{language}\n{Path(path).read_text()}```\n"
