"""The layering, read from the source with ast (module- and function-level imports alike):

- the core (simplan/) never imports planners/ by name (it finds planners through entry points);
- planners and controllers never import the simulation, rendering or CLI layers;
- no import circle between the project's modules;
- no module imports another module's private (_underscore) name.

KNOWN lists violations other open work is removing; each entry must still occur (so a fixed one is
deleted here), and nothing beyond them may appear.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("simplan", "planners", "controllers", "mjcf")
UPPER = (
    "simplan.sim",
    "simplan.render",
    "simplan.cli",
    "simplan.disturbances",
    "simplan.pipeline",
    "simplan.loop",
)
KNOWN_EDGES: set[tuple[str, str]] = set()  # (importer, imported): back edges that close a circle, if one is ever tolerated
KNOWN_PRIVATE: set[tuple[str, str, str]] = set()  # (importer, imported, name)


def _modules() -> dict[str, Path]:
    mods = {}
    for pkg in PACKAGES:
        for f in (ROOT / pkg).rglob("*.py"):
            parts = list(f.relative_to(ROOT).with_suffix("").parts)
            mods[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = f
    return mods


def _imports(mods: dict[str, Path]):
    """{module: {imported project modules}} and [(importer, module, private name)]."""
    edges, private = {}, []
    for mod, path in mods.items():
        here = mod.split(".") if path.name == "__init__.py" else mod.split(".")[:-1]
        out = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                out.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom):
                base = here[: len(here) - node.level + 1] if node.level else []
                target = ".".join(base + ([node.module] if node.module else []))
                for a in node.names:
                    if f"{target}.{a.name}" in mods:
                        out.add(f"{target}.{a.name}")  # a submodule
                        continue
                    out.add(target)
                    if a.name.startswith("_") and not a.name.startswith("__") and target != mod:
                        private.append((mod, target, a.name))
        edges[mod] = {m for m in out if m in mods and m != mod}
    return edges, private


def _circles(edges: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, found, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return found


MODS = _modules()
EDGES, PRIVATE = _imports(MODS)


def test_the_parser_sees_function_level_imports():
    assert "simplan.sim" in EDGES["simplan.pipeline"]  # imported inside execute_plan only
    assert "simplan.scene" in EDGES["simplan.sim"] and "planners.base" in EDGES["planners.straight"]


def test_the_core_never_imports_a_planner_by_name():
    bad = {
        (m, t) for m, ts in EDGES.items() if m.startswith("simplan") for t in ts if t.startswith("planners")
    }
    assert not bad


def test_planners_and_controllers_never_import_sim_render_or_cli():
    bad = {
        (m, t)
        for m, ts in EDGES.items()
        if m.startswith(("planners", "controllers"))
        for t in ts
        if t.startswith(UPPER)
    }
    assert not bad


def test_no_import_circle():
    present = {e for e in KNOWN_EDGES if e[1] in EDGES.get(e[0], ())}
    assert present == KNOWN_EDGES, f"fixed, delete from KNOWN_EDGES: {KNOWN_EDGES - present}"
    pruned = {m: {t for t in ts if (m, t) not in KNOWN_EDGES} for m, ts in EDGES.items()}
    assert _circles(pruned) == []


def test_no_module_imports_another_modules_private_names():
    found = set(PRIVATE)
    assert KNOWN_PRIVATE <= found, f"fixed, delete from KNOWN_PRIVATE: {KNOWN_PRIVATE - found}"
    assert found - KNOWN_PRIVATE == set()


def test_the_circle_finder_finds_a_circle():
    assert _circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
