"""The project's module graph: no import cycle (imports inside functions count too), and neither the ECU nor the
plant imports the other.

Every `.py` of the packages is parsed with `ast` (nothing is imported). An import of `a.b.c` is an edge to the
project module `a.b.c`; `from a.b import c` is an edge to `a.b.c` if that is a module, else to `a.b`; relative
imports are resolved against the importing module. A package's `__init__` importing its own submodules is no
cycle by itself: the edge from a submodule up to its own package (Python runs the package first) is left out,
so there is a cycle only if the submodule explicitly imports back from the package something that is not itself.
"""
from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("common", "ecu", "plant_sim", "dbc", "node", "hil", "bench", "typedtoml", "rrlog")


def module_files(root: Path = ROOT, packages: tuple[str, ...] = PACKAGES) -> dict[str, Path]:
    """Dotted module name -> file, for every .py under the packages (a package is its __init__)."""
    mods = {}
    for pkg in packages:
        for path in sorted((root / pkg).rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            mods[".".join(parts)] = path
    return mods


def base_of(mods: dict[str, Path], module: str, level: int) -> str:
    """The package a relative import with `level` dots in `module` starts from."""
    parts = module.split(".")
    if mods[module].name != "__init__.py":
        parts = parts[:-1]
    if level > len(parts):
        raise AssertionError(f"{module}: relative import beyond the top-level package")
    return ".".join(parts[:len(parts) - level + 1])


def named(mods: dict[str, Path], module: str) -> set[str]:
    """Every module name `module` imports, anywhere in its file (module level, in functions, in branches):
    `from pkg import name` names pkg.name if that is a module, else pkg."""
    tree = ast.parse(mods[module].read_text(), filename=str(mods[module]))
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            pkg = node.module
            if node.level:
                base = base_of(mods, module, node.level)
                pkg = f"{base}.{node.module}" if node.module else base
            out.update(f"{pkg}.{a.name}" if f"{pkg}.{a.name}" in mods else pkg for a in node.names)
    return out


def imported(mods: dict[str, Path], module: str) -> set[str]:
    """The project modules `module` imports. Importing itself (a submodule's `from pkg import itself`) is no edge;
    an explicit import of a name from its own package is one (pkg then must not import the submodule)."""
    targets = set()
    for name in named(mods, module):
        while name and name not in mods:      # outside the project (or a missing submodule: its package)
            name = name.rpartition(".")[0]
        if name and name != module:
            targets.add(name)
    return targets


def graph() -> dict[str, set[str]]:
    mods = module_files()
    return {m: imported(mods, m) for m in mods}


def find_cycle(g: dict[str, set[str]]) -> list[str] | None:
    """One cycle of the graph as [m0, m1, ..., m0], or None (iterative depth-first search)."""
    state: dict[str, int] = {}              # 1: on the current path, 2: done
    for root in sorted(g):
        if state.get(root):
            continue
        path, stack = [root], [iter(sorted(g[root]))]
        state[root] = 1
        while stack:
            nxt = next(stack[-1], None)
            if nxt is None:
                state[path.pop()] = 2
                stack.pop()
            elif state.get(nxt) == 1:
                return path[path.index(nxt):] + [nxt]
            elif not state.get(nxt):
                state[nxt] = 1
                path.append(nxt)
                stack.append(iter(sorted(g[nxt])))
    return None


def cyclic_groups(g: dict[str, set[str]]) -> list[list[str]]:
    """The modules that lie on a cycle, grouped (strongly connected components of more than one module)."""
    groups, done = [], set()
    for m in sorted(g):
        if m in done:
            continue
        group = sorted(n for n in reachable(g, m) if m in reachable(g, n))
        done.update(group or [m])
        if group:
            groups.append(group)
    return groups


def reachable(g: dict[str, set[str]], start: str) -> set[str]:
    seen, todo = set(), [start]
    while todo:
        m = todo.pop()
        for n in g[m] - seen:
            seen.add(n)
            todo.append(n)
    return seen


def in_package(module: str, pkg: str) -> bool:
    return module == pkg or module.startswith(pkg + ".")


def test_every_package_is_found():
    mods = module_files()
    assert set(PACKAGES) <= set(mods)
    assert "hil.bus_run" in mods and "node.transport" in mods


def test_no_import_cycle():
    g = graph()
    found = []
    for group in cyclic_groups(g):
        inside = {m: g[m] & set(group) for m in group}
        found.append(f"{{{', '.join(group)}}}, e.g. {' -> '.join(find_cycle(inside))}")
    assert not found, "import cycles: " + "; ".join(found)


@pytest.mark.parametrize("a, b", [("ecu", "plant_sim"), ("plant_sim", "ecu")])
def test_ecu_and_plant_import_nothing_of_each_other(a, b):
    g = graph()
    direct = {f"{m} -> {n}" for m in g if in_package(m, a) for n in g[m] if in_package(n, b)}
    assert not direct, f"{a} imports {b}: {', '.join(sorted(direct))}"
    through = {f"{m} -> ... -> {n}" for m in g if in_package(m, a) for n in reachable(g, m) if in_package(n, b)}
    assert not through, f"{a} imports {b} through other packages: {', '.join(sorted(through))}"


# --- the checker itself, on small made-up graphs ----------------------------------------------------------------

def test_find_cycle_reports_the_modules():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b", "c"}, "b": {"c"}, "c": set()}) is None
    g = {"a": {"b"}, "b": {"a", "c"}, "c": {"d"}, "d": {"c"}, "e": {"a"}}
    assert cyclic_groups(g) == [["a", "b"], ["c", "d"]]


def test_imports_are_resolved(tmp_path):
    files = {
        "p/__init__.py": "from .a import f\nfrom . import b\n",
        "p/a.py": "import p.sub.c\nimport os.path\ndef g():\n    from .b import h\n    from p import a, sub\n",
        "p/b.py": "from p.sub import c, NAME\n",
        "p/sub/__init__.py": "NAME = 1\n",
        "p/sub/c.py": "from .. import a\nfrom ..sub import NAME\n",
    }
    for rel, text in files.items():
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(text)
    mods = module_files(tmp_path, ("p",))
    assert sorted(mods) == ["p", "p.a", "p.b", "p.sub", "p.sub.c"]
    assert imported(mods, "p") == {"p.a", "p.b"}
    assert imported(mods, "p.a") == {"p.sub.c", "p.b", "p.sub"}         # `from p import a`: itself, no edge
    assert imported(mods, "p.b") == {"p.sub.c", "p.sub"}
    assert imported(mods, "p.sub.c") == {"p.a", "p.sub"}                # NAME from its own package: an edge
    g = {m: imported(mods, m) for m in mods}
    cycle = find_cycle(g)
    assert cycle in (["p.a", "p.b", "p.sub.c", "p.a"], ["p.a", "p.sub.c", "p.a"])
    g["p.sub.c"] = {"p.sub"}
    assert find_cycle(g) is None                                         # p.sub does not import c


@pytest.mark.parametrize("module", ["plant_sim.params", "plant_sim.scenario", "plant_sim.derived", "plant_sim.layout",
                                    "ecu.calibration", "ecu.vehicle_model", "hil.subparsers.run"])
def test_configuration_imports_no_compiler(module):
    """Loading parameters, scenarios or the command line compiles no physics: numba is not even imported."""
    code = f"import sys, {module}; sys.exit('numba' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], cwd=ROOT).returncode == 0, f"{module} imports numba"
