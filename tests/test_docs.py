"""The documentation (mkdocs.yml, docs/): every key of every file format has a description,
the generated references list every key, command and page, and nothing cites files the
repository does not have. The site itself (`mkdocs build --strict`, which runs the
gallery's examples) is built by CI."""

import re
from pathlib import Path

import pytest

from towopt.cli import parser
from towopt.ocp import ProblemFile
from towopt.reference import cli_reference, file_reference, undocumented
from towopt.scenario import Scenario
from towopt.sweep import SweepFile

ROOT = Path(__file__).resolve().parent.parent
SCHEMAS = [Scenario, SweepFile, ProblemFile]


@pytest.mark.parametrize("schema", SCHEMAS, ids=lambda s: s.__name__)
def test_every_key_of_every_file_format_has_a_description(schema):
    assert undocumented(schema) == []


def _rows(markdown: str) -> dict[str, list[list[str]]]:
    """{table heading: rows of cells} of a generated file reference."""
    tables: dict[str, list[list[str]]] = {}
    heading = None
    for line in markdown.splitlines():
        if line.startswith("###"):
            heading = line.strip("# `")
            tables[heading] = []
        elif line.startswith("| `") and heading is not None:
            tables[heading].append([c.strip() for c in line.strip("|").split(" | ")])
    return tables


def test_the_scenario_reference_states_type_unit_default_and_rule_of_a_key():
    tables = _rows(file_reference(Scenario))
    sections = {row[0]: row for row in tables["[[cable.sections]]"]}
    assert sections["`length`"][1:5] == ["number", "m", "required", "> 0"]
    assert sections["`added_mass_coefficient`"][1:5] == ["number", "-", "1.0", ">= 0"]
    waves = {row[0]: row for row in tables["[environment.waves]"]}
    assert waves["`spectrum`"][4] == '"jonswap", "pierson-moskowitz", "table", "regular"'
    assert waves["`gamma`"][3:5] == ["3.3", ">= 1, <= 7"]
    # a table chosen by its kind is listed once per kind, with the kind's own keys
    assert 'body] with type = "rigid"' in " ".join(tables)
    assert {"`position`"} <= {row[0] for row in tables['[body] with type = "fixed"']}


@pytest.mark.parametrize("schema", SCHEMAS, ids=lambda s: s.__name__)
def test_the_reference_lists_every_key_of_every_table(schema):
    def keys(model, seen):
        for name, field in model.model_fields.items():
            if field.exclude:
                continue
            seen.add(name)
            from towopt.reference import _models

            for sub in _models(field.annotation):
                keys(sub, seen)
        return seen

    listed = {row[0].strip("`") for rows in _rows(file_reference(schema)).values() for row in rows}
    assert keys(schema, set()) == listed


def test_the_cli_reference_has_every_subcommand_and_option():
    text = cli_reference(parser())
    sub = next(a for a in parser()._actions if a.__class__.__name__ == "_SubParsersAction")
    for name, command in sub.choices.items():
        assert f"### `towopt {name}`" in text
        for action in command._actions:
            for flag in action.option_strings:
                if flag not in ("-h", "--help"):
                    assert flag in text, (name, flag)


def test_every_page_is_in_the_sites_navigation_and_every_link_to_the_repository_exists():
    nav = (ROOT / "mkdocs.yml").read_text()
    for page in (ROOT / "docs").rglob("*.md"):
        assert str(page.relative_to(ROOT / "docs")) in nav, page
    # files named in the docs, examples and README exist (no stale "MODEL.md")
    named = re.compile(r"`((?:scenarios|studies|towopt|docs|tests)/[\w./-]+\.\w+)`")
    texts = [
        *(ROOT / "docs").rglob("*.md"),
        ROOT / "README.md",
        *(ROOT / "scenarios").rglob("*.toml"),
    ]
    for path in texts:
        for name in named.findall(path.read_text()):
            assert (ROOT / name).exists(), (path.name, name)
        assert "MODEL.md" not in path.read_text(), path
        # and no control characters (a "\a" in a Python string once became a bell there)
        assert not re.search(r"[\x00-\x08\x0b\x0c\x0e-\x1f]", path.read_text()), path
