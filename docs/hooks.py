"""MkDocs hooks: the gallery's examples run in the build with figures off screen, a compile
cache of the build's own, and `gallery_support` importable (docs/ on sys.path)."""

import os
import sys
import tempfile
from pathlib import Path


def on_startup(**_):
    os.environ.setdefault("MPLBACKEND", "Agg")
    os.environ.setdefault("TOWOPT_CACHE", tempfile.mkdtemp(prefix="towopt-docs-cache-"))
    sys.path.insert(0, str(Path(__file__).parent))


def on_post_build(**_):
    import shutil

    import gallery_support

    shutil.rmtree(gallery_support.WORK, ignore_errors=True)
