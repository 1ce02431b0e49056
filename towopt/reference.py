"""The reference of every file format and command, generated from the schemas and the
command-line parser themselves, so it cannot go stale (the documentation site prints it;
tests/test_docs.py checks that every field has a description).

`file_reference(model, title)`: Markdown tables of a pydantic schema (a scenario, a sweep,
a problem), one per TOML table, with each key's type, unit, default, allowed values and
description. `cli_reference(parser)`: every subcommand with its usage and options.
`undocumented(model)`: the dotted keys without a description.
"""

import argparse
import ast
import functools
import inspect
import re
import textwrap
import types
import typing
from collections.abc import Iterator
from itertools import pairwise
from typing import Annotated, Any, Literal, Union

import annotated_types as at
from pydantic import BaseModel
from pydantic.fields import FieldInfo

# [m], [kg m^2], [-]: no commas, no nesting, not a TOML heading [[tow.legs]]
UNIT = re.compile(r"(?<!\[)\[([^\],\[]{1,12})\](?!\])")
ASIDE = re.compile(r"\([^()]*\)")  # units inside parentheses are about something else
_NAMES = {float: "number", int: "integer", str: "string", bool: "true or false"}


def _strip(annotation) -> tuple[Any, list]:
    """(the bare type, the constraints) of an annotation: Annotated and Optional unwrapped."""
    constraints: list = []
    while True:
        origin = typing.get_origin(annotation)
        if origin is Annotated:
            annotation, *extra = typing.get_args(annotation)
            for item in extra:
                constraints += item.metadata if isinstance(item, FieldInfo) else [item]
        elif origin in (Union, types.UnionType):
            args = [a for a in typing.get_args(annotation) if a is not type(None)]
            if len(args) != 1 or _is_model(args[0]):
                return annotation, constraints
            annotation = args[0]
        else:
            return annotation, constraints


def _is_model(annotation) -> bool:
    return isinstance(annotation, type) and issubclass(annotation, BaseModel)


def _models(annotation) -> list[type[BaseModel]]:
    """The schema tables an annotation holds (one, a list of one, or a union of several)."""
    bare, _ = _strip(annotation)
    origin = typing.get_origin(bare)
    if _is_model(bare):
        return [bare]
    if origin is list:
        return _models(typing.get_args(bare)[0])
    if origin in (Union, types.UnionType):
        return [m for a in typing.get_args(bare) for m in _models(a)]
    return []


def _type_name(annotation) -> str:
    bare, _ = _strip(annotation)
    origin, args = typing.get_origin(bare), typing.get_args(bare)
    if origin is Literal:
        return "string" if all(isinstance(a, str) for a in args) else "value"
    if origin is list:
        return f"list of {_plural(_type_name(args[0]))}"
    if origin is tuple:
        return "[" + ", ".join(_type_name(a) for a in args) + "]"
    if origin is dict:
        return "table of lists or ranges"
    if origin in (Union, types.UnionType):
        return " or ".join(_type_name(a) for a in args if a is not type(None))
    return _NAMES.get(bare, getattr(bare, "__name__", str(bare)))


def _plural(name: str) -> str:
    return name if name.startswith(("[", "list")) else name + "s"


def _allowed(annotation, constraints: list | None = None) -> str:
    bare, inner = _strip(annotation)
    constraints = (constraints or []) + inner
    if typing.get_origin(bare) is Literal:
        return ", ".join(f'"{a}"' if isinstance(a, str) else str(a) for a in typing.get_args(bare))
    if typing.get_origin(bare) is tuple:  # the same bound on every entry, if any
        each = {_allowed(a) for a in typing.get_args(bare)}
        return each.pop() if len(each) == 1 else ""
    if typing.get_origin(bare) is list:
        item = _allowed(typing.get_args(bare)[0])
        length = _bounds(constraints, "length")
        return "; ".join(x for x in (length, f"each {item}" if item else "") if x)
    return _bounds(constraints, "")


def _bounds(constraints: list, what: str) -> str:
    signs = {at.Gt: ("> ", "gt"), at.Ge: (">= ", "ge"), at.Lt: ("< ", "lt"), at.Le: ("<= ", "le")}
    out = []
    for c in constraints:
        for kind, (sign, attribute) in signs.items():
            if isinstance(c, kind) and not what:
                out.append(f"{sign}{getattr(c, attribute):g}")
        if isinstance(c, at.MinLen) and what:
            out.append(f"at least {c.min_length} long")
        if isinstance(c, at.MaxLen) and what:
            out.append(f"at most {c.max_length} long")
    if what and len(out) == 2 and out[0].split()[2] == out[1].split()[2]:
        return f"exactly {out[0].split()[2]} long"  # at least and at most the same
    return ", ".join(out)


def _default(field: FieldInfo, presets: bool = False) -> str:
    if field.is_required():
        return "required unless `preset`" if presets else "required"
    value = field.get_default(call_default_factory=True)
    if value is None:
        return "none"
    if _is_model(type(value)):
        return "(table)"
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, tuple):
        value = list(value)
    return f"{value}"


def _table_default(field: FieldInfo) -> str:
    if field.is_required():
        return "required"
    return "none" if field.get_default(call_default_factory=True) is None else "optional"


@functools.cache
def docstrings(model: type[BaseModel]) -> dict[str, str]:
    """A schema's field descriptions, {key: text}: the string under each field in its class
    (and its bases), read from the source here, so that importing a schema does not parse
    its source (pydantic's use_attribute_docstrings would, ~40 ms at `import`)."""
    out: dict[str, str] = {}
    for cls in reversed(model.__mro__):
        if not (isinstance(cls, type) and issubclass(cls, BaseModel)) or cls is BaseModel:
            continue
        try:
            tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
        except (OSError, TypeError):  # no source: nothing to read
            continue
        body = tree.body[0].body if tree.body and isinstance(tree.body[0], ast.ClassDef) else []
        for field, text in pairwise(body):
            if (
                isinstance(field, ast.AnnAssign)
                and isinstance(field.target, ast.Name)
                and isinstance(text, ast.Expr)
                and isinstance(text.value, ast.Constant)
                and isinstance(text.value.value, str)
            ):
                out[field.target.id] = inspect.cleandoc(text.value.value)
    return out


def description(model: type[BaseModel], name: str) -> str:
    """The description of key `name` of the schema table `model`, on one line."""
    field = model.model_fields[name]
    return " ".join((field.description or docstrings(model).get(name, "")).split())


def _selector(model: type[BaseModel]) -> tuple[str, str] | None:
    """(key, value) of a table's single-valued Literal key (`type = "rigid"`), if it has one."""
    for name, field in model.model_fields.items():
        bare, _ = _strip(field.annotation)
        if typing.get_origin(bare) is Literal and len(typing.get_args(bare)) == 1:
            return name, typing.get_args(bare)[0]
    return None


def _tables(model: type[BaseModel], path: str, array: bool) -> Iterator[tuple]:
    """(TOML heading, model, selector) of a table and every table below it, depth first."""
    selector = _selector(model)
    yield (f"[[{path}]]" if array else f"[{path}]") if path else "top level", model, selector
    for name, field in model.model_fields.items():
        if field.exclude:
            continue
        bare, _ = _strip(field.annotation)
        is_list = typing.get_origin(bare) is list
        for sub in _models(field.annotation):
            yield from _tables(sub, f"{path}.{name}" if path else name, is_list)


def file_reference(model: type[BaseModel], level: int = 3) -> str:
    """Markdown: one table per TOML table of the schema `model`, each key's type, unit,
    default, allowed values and description (headings at Markdown `level`)."""
    out = []
    for heading, table, selector in _tables(model, "", False):
        title = heading + (f' with {selector[0]} = "{selector[1]}"' if selector else "")
        out.append(f"{'#' * level} `{title}`\n")
        doc = " ".join((table.__doc__ or "").split("\n\n")[0].split())
        if doc and table.__doc__ != BaseModel.__doc__:
            out.append(doc + "\n")
        rows = [
            "| key | type | unit | default | allowed | description |",
            "|---|---|---|---|---|---|",
        ]
        presets = "preset" in table.model_fields  # a preset supplies the required keys
        for name, field in table.model_fields.items():
            if field.exclude:
                continue
            text = description(table, name)
            subs = _models(field.annotation)
            kind = "table" if subs else _type_name(field.annotation)
            # a number's unit; a string (a file, a name) has none, whatever its text says
            units = {} if "string" in kind else dict.fromkeys(UNIT.findall(ASIDE.sub("", text)))
            if subs and typing.get_origin(_strip(field.annotation)[0]) is list:
                kind = "array of tables"
            cells = [
                f"`{name}`",
                kind,
                ", ".join(units),
                _default(field, presets) if not subs else _table_default(field),
                _allowed(field.annotation, field.metadata) if not subs else "",
                text.replace("|", "\\|"),
            ]
            rows.append("| " + " | ".join(cells) + " |")
        out.append("\n".join(rows) + "\n")
    return "\n".join(out)


def undocumented(model: type[BaseModel]) -> list[str]:
    """The dotted keys of the schema `model` (all its tables) that have no description."""
    missing = []
    for heading, table, _ in _tables(model, "", False):
        for name, field in table.model_fields.items():
            if not field.exclude and not description(table, name):
                missing.append(f"{heading.strip('[]')}.{name}" if heading != "top level" else name)
    return missing


def cli_reference(parser: argparse.ArgumentParser, level: int = 3) -> str:
    """Markdown: each subcommand of `parser` with its usage, description and options."""
    out = []
    for action in parser._actions:
        if not isinstance(action, argparse._SubParsersAction):
            continue
        for name, sub in action.choices.items():
            out.append(f"{'#' * level} `towopt {name}`\n")
            if sub.description:
                out.append(" ".join(sub.description.split()) + "\n")
            out.append("```text\n" + sub.format_usage().strip() + "\n```\n")
            rows = ["| argument | meaning |", "|---|---|"]
            for arg in sub._actions:
                if isinstance(arg, argparse._HelpAction):
                    continue
                flags = ", ".join(arg.option_strings) or arg.dest
                meta = f" {arg.metavar}" if arg.option_strings and arg.metavar else ""
                help_text = (arg.help or "") % {"default": arg.default} if arg.help else ""
                if arg.choices:
                    help_text += " (one of: " + ", ".join(map(str, arg.choices)) + ")"
                rows.append(f"| `{flags}{meta}` | {' '.join(help_text.split())} |")
            out.append("\n".join(rows) + "\n")
    return "\n".join(out)
