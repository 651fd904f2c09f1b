"""The package's dependency rules, read from the import statements of ``lib/peginhole``.

- Dependencies point down: the neutral modules (``axes``, ``config``, ``seeding``, ``paths``, ``progress``,
  ``stats``, ``tables``, ``projection``, ``cluster``, ``staging``)
  import nothing else of the package; ``sim`` imports no ``control``, ``envs`` or ``learn``;
  ``learn`` imports no ``sim`` or ``envs``; ``control`` imports no ``envs`` (a controller or a
  collection gets its env, or an env factory, from its caller); nothing below ``experiments``
  imports it.
- No experiments module imports another (each composes one notebook from the package).
- No module imports another module's private (``_``-prefixed) name.
- The module import graph has no cycle.
- No module is longer than ``MAX_LINES`` (700), except the ones listed with the issue that splits them.

Every import counts, also one inside a function.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from peginhole import paths

NEUTRAL = {"axes", "config", "seeding", "paths", "progress", "cluster", "stats", "tables", "projection", "staging"}
# what each part may import besides itself and the neutral modules
ALLOWED = {
    "sim": set(),
    "learn": set(),
    "control": {"sim", "learn"},  # the caller passes the scene (e.g. envs.insert.search_env)
    "envs": {"sim", "control"},  # rendering is sim.planar_render (PIL): an env never loads the plotting stack
    "plotting": {"sim", "learn", "control", "ledger"},  # ledger: the papers' numbers beside ours
    "experiments": {"sim", "learn", "control", "envs", "plotting", "run", "ledger", "__init__"},  # __init__ registers the envs
    "ledger": set(),
    "run": {"ledger", "timings"},
    "jobs": set(),
    "timings": set(),  # the timings record; imports only neutral modules (projection)
    "runner": {"ledger", "jobs", "timings"},
    "verify": set(),  # compares claims files; imports only neutral modules (tables)
    "__main__": {"ledger", "runner", "timings", "verify"},
    "__init__": {"envs"},
}
for name in NEUTRAL:
    ALLOWED[name] = set()


def module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    if parts[-1] == "__init__" and len(parts) > 1:
        parts = parts[:-1]
    return ".".join(parts)


def imports_of(path: Path, name: str) -> list[tuple[str, str | None, int]]:
    """``(module, imported name or None, line)`` for every import of a ``peginhole`` module."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(a.name, None, node.lineno) for a in node.names if a.name.split(".")[0] == "peginhole"]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.split(".")[0] == "peginhole":
                out += [(mod, a.name, node.lineno) for a in node.names]
    return out


def part(module: str) -> str:
    """``peginhole.sim.arm3d`` -> ``sim``; ``peginhole`` -> ``__init__``."""
    bits = module.split(".")
    return bits[1] if len(bits) > 1 else "__init__"


def scan(root: Path) -> dict[str, list[tuple[str, str | None, int]]]:
    return {module_name(p, root): imports_of(p, module_name(p, root)) for p in sorted(root.rglob("*.py"))}


def violations(graph: dict[str, list[tuple[str, str | None, int]]]) -> list[str]:
    modules = set(graph)
    bad = []
    for src, imps in graph.items():
        p = part(src)
        allowed = ALLOWED.get(p)
        for mod, name, line in imps:
            # "from peginhole.sim import planar" names a module: the edge goes to it
            target = f"{mod}.{name}" if name and f"{mod}.{name}" in modules else mod
            q = part(target)
            where = f"{src}:{line} imports {target}" + (f" ({name})" if name and target == mod else "")
            if allowed is None:
                bad.append(f"{where}: {p!r} has no dependency rule in tests/test_layout.py")
            elif q != p and q not in NEUTRAL and q not in allowed:
                bad.append(f"{where}: {p} may not import {q}")
            if p == "experiments" and q == "experiments" and target != src and target != "peginhole.experiments":
                bad.append(f"{where}: an experiments module imports another")
            if name and name.startswith("_") and target == mod and mod != src:
                bad.append(f"{where}: private name {name} imported from another module")
    return bad


def cycles(graph: dict[str, list[tuple[str, str | None, int]]]) -> list[list[str]]:
    modules = set(graph)
    edges = {m: set() for m in graph}
    for src, imps in graph.items():
        for mod, name, _ in imps:
            target = f"{mod}.{name}" if name and f"{mod}.{name}" in modules else mod
            # importing a package's submodule runs the package's __init__ first: not an edge back
            if target in modules and target != src and not src.startswith(target + "."):
                edges[src].add(target)
    found, state = [], {}

    def visit(m, stack):
        state[m] = 1
        for n in sorted(edges[m]):
            if state.get(n) == 1:
                found.append(stack[stack.index(n):] + [n])
            elif n not in state:
                visit(n, stack + [n])
        state[m] = 2

    for m in sorted(edges):
        if m not in state:
            visit(m, [m])
    return found


def test_the_package_keeps_its_dependency_rules():
    bad = violations(scan(paths.PACKAGE_DIR))
    assert not bad, "dependency rules broken:\n" + "\n".join(bad)


def test_the_module_import_graph_has_no_cycle():
    found = cycles(scan(paths.PACKAGE_DIR))
    assert not found, "import cycles:\n" + "\n".join(" -> ".join(c) for c in found)


def write(root: Path, files: dict[str, str]) -> Path:
    pkg = root / "peginhole"
    for rel, text in files.items():
        f = pkg / rel
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_text(text)
    return pkg


@pytest.mark.parametrize("files, expected", [
    ({"sim/__init__.py": "", "sim/a.py": "def f():\n    from peginhole.control import b\n",
      "control/__init__.py": "", "control/b.py": ""}, "sim may not import control"),
    ({"learn/__init__.py": "", "learn/a.py": "from peginhole.sim import planar\n",
      "sim/__init__.py": "", "sim/planar.py": ""}, "learn may not import sim"),
    ({"experiments/__init__.py": "", "experiments/a.py": "from peginhole.experiments import b\n",
      "experiments/b.py": ""}, "an experiments module imports another"),
    ({"envs/__init__.py": "", "envs/a.py": "from peginhole.sim.arm3d import _cross\n",
      "sim/__init__.py": "", "sim/arm3d.py": ""}, "private name _cross"),
    ({"axes.py": "from peginhole.sim import units\n", "sim/__init__.py": "", "sim/units.py": ""},
     "axes may not import sim"),
    ({"tasks/__init__.py": "", "tasks/a.py": "from peginhole import axes\n", "axes.py": ""},
     "no dependency rule"),
    ({"control/__init__.py": "", "control/a.py": "def f():\n    from peginhole.envs import insert\n",
      "envs/__init__.py": "", "envs/insert.py": ""}, "control may not import envs"),
    ({"envs/__init__.py": "", "envs/a.py": "from peginhole.plotting import planar\n",
      "plotting/__init__.py": "", "plotting/planar.py": ""}, "envs may not import plotting"),
])
def test_each_rule_catches_its_violation(tmp_path, files, expected):
    bad = violations(scan(write(tmp_path, files)))
    assert any(expected in b for b in bad), bad


def test_a_cycle_is_found(tmp_path):
    pkg = write(tmp_path, {"control/__init__.py": "", "control/a.py": "from peginhole.control import b\n",
                           "control/b.py": "def f():\n    from peginhole.control.a import x\n"})
    assert cycles(scan(pkg)) == [["peginhole.control.a", "peginhole.control.b", "peginhole.control.a"]]


MAX_LINES = 700
"""a module one can read in one sitting; above it a module is two concepts"""
OVER_MAX = {"experiments/gvf_fldvtsp.py": "#28"}
"""the modules still above MAX_LINES, each with the issue that splits it"""


def line_counts(root: Path) -> dict[str, int]:
    return {str(p.relative_to(root)): len(p.read_text(encoding="utf-8").splitlines()) for p in sorted(root.rglob("*.py"))}


def test_no_module_is_longer_than_one_sitting_except_those_being_split():
    counts = line_counts(paths.PACKAGE_DIR)
    over = {name: n for name, n in counts.items() if n > MAX_LINES}
    assert set(over) <= set(OVER_MAX), f"over {MAX_LINES} lines: {sorted(set(over) - set(OVER_MAX))}"
    shrunk = sorted(set(OVER_MAX) - set(over))
    assert not shrunk, f"now within {MAX_LINES} lines (take them off OVER_MAX): {shrunk}"


def test_the_line_rule_catches_a_long_module(tmp_path):
    (tmp_path / "short.py").write_text("x = 1\n" * MAX_LINES)
    (tmp_path / "long.py").write_text("x = 1\n" * (MAX_LINES + 1))
    assert {k for k, n in line_counts(tmp_path).items() if n > MAX_LINES} == {"long.py"}


# ----------------------------------------------------------------------------- notebook imports
def alias_violations(cells: list[str]) -> list[str]:
    """The imports of package modules in notebook code cells that break the alias convention of
    docs/README.md: the experiment module as ``exp``, a plotting module as ``plots`` or
    ``<module>_plots``, every other package name under its own name."""
    bad = []
    for src in cells:
        code = "\n".join("" if line.lstrip().startswith(("%", "!")) else line for line in src.splitlines())
        for node in ast.walk(ast.parse(code)):
            if isinstance(node, ast.Import):
                bad += [f"import {a.name} as {a.asname}" for a in node.names
                        if a.asname and a.name.startswith("peginhole")]
            elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("peginhole"):
                for a in node.names:
                    if not a.asname:
                        continue
                    if node.module == "peginhole.experiments":
                        ok = a.asname == "exp"
                    elif node.module == "peginhole.plotting":
                        ok = a.asname in ("plots", f"{a.name}_plots")
                    else:
                        ok = False
                    if not ok:
                        bad.append(f"from {node.module} import {a.name} as {a.asname}")
    return bad


def test_every_notebook_imports_the_package_by_the_alias_convention():
    import nbformat

    bad = {}
    for nb_path in sorted(paths.NOTEBOOKS_DIR.glob("*.ipynb")):
        cells = [c.source for c in nbformat.read(nb_path, as_version=4).cells if c.cell_type == "code"]
        if found := alias_violations(cells):
            bad[nb_path.name] = found
    assert not bad, f"aliases outside the convention (docs/README.md): {bad}"


def test_the_alias_rule_catches_each_kind_of_violation():
    assert alias_violations(["%matplotlib inline\nfrom peginhole.experiments import search_mlp as exp\n"
                             "from peginhole.plotting import gvf as plots, mean_ci\n"
                             "from peginhole.plotting import fldvtsp as fldvtsp_plots\n"
                             "from peginhole.learn import direction_mlp\nimport numpy as np"]) == []
    assert alias_violations(["from peginhole.experiments import search_mlp as sm",
                             "from peginhole.plotting import gvf as plots2",
                             "from peginhole.learn import direction_mlp as dm\nimport peginhole.stats as st"]) == [
        "from peginhole.experiments import search_mlp as sm", "from peginhole.plotting import gvf as plots2",
        "from peginhole.learn import direction_mlp as dm", "import peginhole.stats as st"]
