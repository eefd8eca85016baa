"""The import graph of ``src/isoscale``: no module imports from a layer above its own, and no circles.

A small check with the standard library's :mod:`ast`, not a framework. Every ``import`` and
``from ... import`` of an ``isoscale`` module counts, at the top of a file or inside a function (it
is still a dependency: it only runs later); those under ``if TYPE_CHECKING:`` do not (they never
run). ``from package import name`` depends on ``package.name`` where that is a module, else on the
package's ``__init__``.

The layers, bottom up (a module may import from its own layer and the layers below):

- ``_version``, ``errors``, ``files``, ``formatting``: the ground floor, no isoscale imports;
- ``numerics``, ``codegen``: linear algebra and interval kernels; the generator of cached entry modules;
- ``grids``, ``constraints``: the design and workspace grids, the design constraints;
- ``models``: the mechanisms, each with its NumPy model, compiled kernel and enclosures;
- ``problem``: a design problem (a model, its grids, the scaling matrices, the constraints);
- ``evaluation``, ``certification``, ``_certification_kernels``, ``testing``, ``sizing``: rating one design
  (GII over the workspace, certified bounds) and checking a model (``testing.check_model``
  compares a model's NumPy and compiled Jacobians: it needs the models and ``evaluation``, nothing
  of the optimisers);
- ``optimizers``: Culling, cell culling, exhaustive search and their shared machinery;
- ``studies``: study files, their units, running a study;
- ``plots``, ``visuals``: drawing what was computed (above the computing, as in optuna's split);
- ``reproduction``: the paper's examples and the report, which draws its figures with ``plots``;
- ``cli``, ``__main__``: the command line.

The package ``__init__`` is the public face and may import anything; no module inside may import
it (it sits above every layer).
"""

from __future__ import annotations

import ast
import functools
from dataclasses import dataclass
from pathlib import Path

SOURCE = Path(__file__).resolve().parents[1] / "src"
PACKAGE = "isoscale"

#: Bottom up: (layer name, the top-level modules or sub-packages of isoscale in it).
LAYERS: list[tuple[str, frozenset[str]]] = [
    ("ground floor", frozenset({"_version", "errors", "files", "formatting"})),
    ("numerics", frozenset({"numerics", "codegen"})),
    ("grids", frozenset({"grids", "constraints"})),
    ("models", frozenset({"models"})),
    ("problem", frozenset({"problem"})),
    ("evaluation", frozenset({"evaluation", "certification", "_certification_kernels", "testing", "sizing"})),
    ("optimizers", frozenset({"optimizers"})),
    ("studies", frozenset({"studies"})),
    ("drawing", frozenset({"plots", "visuals"})),
    ("reproduction", frozenset({"reproduction"})),
    ("command line", frozenset({"cli", "__main__"})),
]
ROOT_LAYER = (len(LAYERS), "the package root")


@dataclass(frozen=True)
class Import:
    """One import of an isoscale module: ``importer`` (its file and line) depends on ``imported``."""

    importer: str
    path: str
    line: int
    imported: str

    def where(self) -> str:
        return f"{self.path}:{self.line}"


def modules(source: Path = SOURCE, package: str = PACKAGE) -> dict[str, Path]:
    """Every module of the package by dotted name (a package by its own name, for its ``__init__``)."""
    found = {}
    for path in sorted((source / package).rglob("*.py")):
        parts = path.relative_to(source).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        found[".".join(parts)] = path
    return found


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


class _Imports(ast.NodeVisitor):
    def __init__(self, module: str, is_package: bool, known: dict[str, Path], package: str) -> None:
        self.module = module
        self.here = module.split(".") if is_package else module.split(".")[:-1]
        self.known = known
        self.package = package
        self.found: list[tuple[int, str]] = []

    def visit_If(self, node: ast.If) -> None:
        if _is_type_checking(node.test):
            for child in node.orelse:
                self.visit(child)
        else:
            self.generic_visit(node)

    def _ours(self, name: str) -> bool:
        return name == self.package or name.startswith(self.package + ".")

    def _module_of(self, name: str) -> str:
        """The most specific module that ``name`` names (``a.b.C`` depends on ``a.b``)."""
        while name not in self.known and "." in name:
            name = name.rpartition(".")[0]
        return name

    def visit_Import(self, node: ast.Import) -> None:
        for alias in node.names:
            if self._ours(alias.name):
                self.found.append((node.lineno, self._module_of(alias.name)))

    def visit_ImportFrom(self, node: ast.ImportFrom) -> None:
        if node.level:
            base = self.here[: len(self.here) - (node.level - 1)]
            source = ".".join([*base, *([node.module] if node.module else [])])
        else:
            source = node.module or ""
        if not self._ours(source):
            return
        for alias in node.names:
            submodule = f"{source}.{alias.name}"
            self.found.append(
                (node.lineno, submodule if submodule in self.known else self._module_of(source))
            )


def imports(source: Path = SOURCE, package: str = PACKAGE) -> list[Import]:
    """Every import of one of the package's modules by another (or by itself), in file and line order."""
    known = modules(source, package)
    found = []
    for module, path in known.items():
        visitor = _Imports(module, path.name == "__init__.py", known, package)
        visitor.visit(ast.parse(path.read_text(encoding="utf-8"), filename=str(path)))
        relative = path.relative_to(source).as_posix()
        found += [Import(module, relative, line, imported) for line, imported in sorted(set(visitor.found))]
    return found


def layer_of(module: str, package: str = PACKAGE) -> tuple[int, str] | None:
    """The layer (its rank bottom up and its name) of a module, None when no layer holds it."""
    if module == package:
        return ROOT_LAYER
    top = module.split(".")[1]
    for rank, (name, members) in enumerate(LAYERS):
        if top in members:
            return rank, name
    return None


def layer_violations(found: list[Import], package: str = PACKAGE) -> list[str]:
    """One line for each import from a layer above the importer's (the package ``__init__`` is exempt)."""
    lines = []
    for imp in found:
        if imp.importer == package:
            continue
        mine, theirs = layer_of(imp.importer, package), layer_of(imp.imported, package)
        if mine is None or theirs is None:
            continue  # test_every_module_has_a_layer says so
        if theirs[0] > mine[0]:
            lines.append(
                f"{imp.where()}: {imp.importer} (layer {mine[0]}, {mine[1]}) imports {imp.imported} "
                f"(layer {theirs[0]}, {theirs[1]})"
            )
    return lines


def circles(found: list[Import]) -> list[list[Import]]:
    """The import circles: for each group of modules that import each other, the imports among them.

    The groups are the strongly connected components of the graph (Tarjan's algorithm) with more
    than one module, or one module that imports itself. The package ``__init__``'s own imports are
    left out: it imports everything, so any module importing it closes a circle, and that import is
    already an arrow up (:func:`layer_violations`).
    """
    found = [imp for imp in found if imp.importer != PACKAGE]
    graph: dict[str, set[str]] = {}
    for imp in found:
        graph.setdefault(imp.importer, set()).add(imp.imported)
        graph.setdefault(imp.imported, set())
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    groups: list[set[str]] = []

    def connect(node: str) -> None:  # recursion depth is at most the number of modules
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for other in sorted(graph[node]):
            if other not in index:
                connect(other)
                low[node] = min(low[node], low[other])
            elif other in on_stack:
                low[node] = min(low[node], index[other])
        if low[node] == index[node]:
            group = set()
            while True:
                member = stack.pop()
                on_stack.discard(member)
                group.add(member)
                if member == node:
                    break
            if len(group) > 1 or node in graph[node]:
                groups.append(group)

    for node in sorted(graph):
        if node not in index:
            connect(node)
    return sorted(
        ([imp for imp in found if imp.importer in group and imp.imported in group] for group in groups),
        key=lambda edges: edges[0].importer,
    )


def describe_circles(found: list[Import]) -> list[str]:
    lines = []
    for edges in circles(found):
        members = sorted({imp.importer for imp in edges})
        lines.append(f"import circle among {', '.join(members)}:")
        lines += [f"    {imp.where()}: {imp.importer} imports {imp.imported}" for imp in edges]
    return lines


# -- the package ------------------------------------------------------------------------------------


@functools.cache
def package_imports() -> list[Import]:
    return imports()


def test_every_module_has_a_layer():
    unplaced = sorted(m for m in modules() if layer_of(m) is None)
    assert not unplaced, "modules in no layer of LAYERS in tests/test_architecture.py: " + ", ".join(unplaced)


def test_no_module_imports_from_a_layer_above():
    violations = layer_violations(package_imports())
    assert not violations, "imports from a layer above the importer's:\n" + "\n".join(violations)


def test_no_import_circles():
    found = describe_circles(package_imports())
    assert not found, "\n".join(found)


# -- the checker itself, on a small package of its own -------------------------------------------


def _write(root: Path, files: dict[str, str]) -> Path:
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    return root


def test_the_checker_finds_imports_of_every_form(tmp_path):
    source = _write(
        tmp_path,
        {
            "isoscale/__init__.py": "from .cli import main\n",
            "isoscale/errors.py": "",
            "isoscale/cli/__init__.py": "from . import main\n",
            "isoscale/cli/main.py": "import isoscale.models.base as base\nfrom ..errors import Oops\n",
            "isoscale/models/__init__.py": "from .base import Model\n",
            "isoscale/models/base.py": (
                "from typing import TYPE_CHECKING\n"
                "if TYPE_CHECKING:\n"
                "    from isoscale.cli import main\n"
                "else:\n"
                "    import json\n"
                "def f():\n"
                "    from isoscale import errors\n"
                "    from .. import grids\n"
            ),
        },
    )
    found = {(imp.importer, imp.line, imp.imported) for imp in imports(source)}
    assert found == {
        ("isoscale", 1, "isoscale.cli.main"),  # main is a module: the import depends on it
        ("isoscale.cli", 1, "isoscale.cli.main"),
        ("isoscale.cli.main", 1, "isoscale.models.base"),
        ("isoscale.cli.main", 2, "isoscale.errors"),
        ("isoscale.models", 1, "isoscale.models.base"),
        ("isoscale.models.base", 7, "isoscale.errors"),
        ("isoscale.models.base", 8, "isoscale"),  # grids is no module here: the package
    }


def test_the_checker_finds_arrows_up_and_circles(tmp_path):
    source = _write(
        tmp_path,
        {
            "isoscale/__init__.py": "from .models import a\nfrom . import cli\n",
            "isoscale/errors.py": "def f():\n    from .models import a\n",
            "isoscale/models/__init__.py": "",
            "isoscale/models/a.py": "from . import b\nimport isoscale\n",
            "isoscale/models/b.py": "x = 1\nfrom .a import y\n",
            "isoscale/cli.py": "from .models import a\n",
        },
    )
    found = imports(source)
    assert layer_violations(found) == [
        "isoscale/errors.py:2: isoscale.errors (layer 0, ground floor) imports isoscale.models.a (layer 3, models)",
        "isoscale/models/a.py:2: isoscale.models.a (layer 3, models) imports isoscale (layer 11, the package root)",
    ]
    assert describe_circles(found) == [
        "import circle among isoscale.models.a, isoscale.models.b:",
        "    isoscale/models/a.py:1: isoscale.models.a imports isoscale.models.b",
        "    isoscale/models/b.py:2: isoscale.models.b imports isoscale.models.a",
    ]
