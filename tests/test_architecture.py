"""The package's structure: modules in layers, each importing only from layers below it (so
there are no import circles), and `import towopt` light.

Every import is counted, at the top of a module or inside a function alike: a deferred
import still ties the two modules together.
"""

import ast
import subprocess
import sys
from pathlib import Path

import towopt

PACKAGE = Path(towopt.__file__).parent

LAYERS = (
    ("errors", "frames", "reference", "netcdf", "evaluation"),  # no towopt imports
    # (reference: schema tables; netcdf: the NetCDF-4 writer; evaluation: Functions on
    # numpy memory)
    ("sea", "waves"),  # the water: current profile; the sea state and ship motion
    ("cable", "scenario"),  # the element law; the file schema
    ("body",),  # the body law (shares the cable's flow regularization)
    ("system", "towpath", "loads", "winch"),  # assembly; the tow path; load checks; the winch
    ("integrators", "steady", "compile"),  # solvers on the assembled model; the C cache
    ("results", "stepper"),  # results; the compiled time stepper
    ("simulation",),
    ("codegen", "sizing", "linear", "calibration", "ocp", "sweep", "moordyn"),  # drivers; I/O
    ("control",),  # feedback control: a plant, and controllers on linearize and ocp
    ("plotting",),
    ("cli", "__init__"),
)
LAYER = {module: i for i, names in enumerate(LAYERS) for module in names}


def towopt_imports(path: Path) -> set[str]:
    """The towopt modules a source file imports, anywhere in it."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level == 1:  # from .x import y
            if node.module:
                found.add(node.module.split(".")[0])
            else:
                found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("towopt."):
            found.add(node.module.split(".")[1])
        elif isinstance(node, ast.Import):
            found.update(a.name.split(".")[1] for a in node.names if a.name.startswith("towopt."))
    return found


def test_every_module_has_a_layer():
    modules = {p.stem for p in PACKAGE.glob("*.py")}
    assert modules == set(LAYER), "a module was added or removed: place it in LAYERS"


def test_modules_import_only_from_lower_layers():
    upward = []
    for path in sorted(PACKAGE.glob("*.py")):
        here = LAYER[path.stem]
        for target in towopt_imports(path):
            if path.stem == "__init__":
                continue  # the public API re-exports from every layer
            if LAYER[target] >= here:
                upward.append(
                    f"{path.stem} (layer {here}) imports {target} (layer {LAYER[target]})"
                )
    assert not upward, "\n".join(upward)


def test_import_towopt_loads_neither_casadi_nor_xarray_nor_scipy():
    code = (
        "import sys, towopt; heavy = [m for m in ('casadi', 'xarray', 'scipy', 'pydantic', "
        "'matplotlib') if m in sys.modules]; print(','.join(heavy))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_the_public_api_is_sorted_and_every_name_resolves():
    assert towopt.__all__ == sorted(towopt.__all__)
    for name in towopt.__all__:
        assert getattr(towopt, name) is not None


def test_no_public_name_is_also_a_module_name():
    """Importing a submodule binds its name on the package: a public function of the same
    name (towopt.simulate, towopt.design, ...) would then silently become the module."""
    modules = {p.stem for p in PACKAGE.glob("*.py")}
    assert not set(towopt.__all__) & modules
