"""MkDocs hooks: the gallery's examples run in the build with figures off screen, a compile
cache of the build's own, `gallery_support` importable (docs/ on sys.path), and its scratch
folder as the working directory while a page's examples run (from its Markdown to its
HTML; MkDocs itself reads and writes from where it was started)."""

import os
import shutil
import sys
import tempfile
from pathlib import Path

HERE = Path.cwd()


def on_config(config, **_):
    os.environ.setdefault("MPLBACKEND", "Agg")
    os.environ.setdefault("TOWOPT_CACHE", tempfile.mkdtemp(prefix="towopt-docs-cache-"))
    sys.path.insert(0, str(Path(__file__).parent))
    import gallery_support

    gallery_support.prepare()
    return config


def on_page_markdown(markdown, **_):
    import gallery_support

    os.chdir(gallery_support.WORK)
    return markdown


def on_page_content(html, **_):
    os.chdir(HERE)
    return html


def on_post_build(**_):
    import gallery_support

    os.chdir(HERE)
    shutil.rmtree(gallery_support.WORK, ignore_errors=True)
