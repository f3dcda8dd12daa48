"""The import layering of the packages (read from the sources, nothing is imported).

Packages, lowest first: solver < sweepfiles < analysis < sweepmps, and the command
lines (sweepmps.cli over analysis.cli) on top.  No module imports one of a higher
package, only a command line imports a command line, no private name is imported
across packages, and no module imports another in a circle (lazy imports inside
functions count; a package's ``__init__`` re-exporting its modules is not a cycle).
"""

import ast
from pathlib import Path

from conftest import ROOT

PACKAGES = ["solver", "sweepfiles", "analysis", "sweepmps"]          # lowest first
CLIS = {"sweepmps.cli", "analysis.cli"}


def _modules() -> dict:
    mods = {}
    for pkg in PACKAGES:
        for f in sorted((ROOT / pkg).rglob("*.py")):
            parts = list(f.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            mods[".".join(parts)] = f
    return mods


def _imports(name: str, path: Path, known: set) -> list:
    """(imported module, imported names) of every import statement of module ``name``."""
    is_pkg = path.name == "__init__.py"
    out = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out += [(a.name, []) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".") if is_pkg else name.split(".")[:-1]
                base = base[:len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module
            names = [a.name for a in node.names]
            # "from package import module" imports the module
            subs = [f"{target}.{n}" for n in names if f"{target}.{n}" in known]
            out += [(s, []) for s in subs] or [(target, names)]
    return [(m, n) for m, n in out if m.split(".")[0] in PACKAGES]


def _graph():
    mods = _modules()
    return {name: _imports(name, path, set(mods)) for name, path in mods.items()}


def _layer(mod: str) -> int:
    return PACKAGES.index(mod.split(".")[0])


def test_no_lower_layer_imports_a_higher_one():
    bad = [(m, t) for m, imps in _graph().items() for t, _ in imps if _layer(t) > _layer(m)]
    assert not bad, bad


def test_only_a_command_line_imports_a_command_line():
    bad = [(m, t) for m, imps in _graph().items() for t, _ in imps if t in CLIS and m not in CLIS]
    assert not bad, bad


def test_no_private_name_across_packages():
    bad = [(m, t, n) for m, imps in _graph().items() for t, names in imps for n in names
           if n.startswith("_") and t.split(".")[0] != m.split(".")[0]]
    assert not bad, bad


def test_no_import_cycle():
    mods = set(_modules())
    graph = {m: sorted({t for t, _ in imps if t in mods and t != m and t != m.split(".")[0]})
             for m, imps in _graph().items() if m in mods}
    state, cycles = {}, []

    def visit(m, stack):
        state[m] = 1
        for t in graph.get(m, []):
            if state.get(t) == 1:
                cycles.append(stack[stack.index(t):] + [t])
            elif t not in state:
                visit(t, stack + [t])
        state[m] = 2

    for m in graph:
        if m not in state:
            visit(m, [m])
    assert not cycles, cycles
