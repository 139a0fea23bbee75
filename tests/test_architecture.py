"""The layering of docs/architecture.md holds in the source: no import cycle between
modules, and each layer imports only the layers listed above it in the layer table.

The graph counts every import statement, those inside functions included (a deferred
import keeps start-up fast; it is still a dependency)."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
PKG = SRC / "hydroservo"


def _modules() -> dict[str, tuple[Path, bool]]:
    out = {}
    for p in PKG.rglob("*.py"):
        parts = list(p.relative_to(SRC).with_suffix("").parts)
        is_pkg = parts[-1] == "__init__"
        if is_pkg:
            parts = parts[:-1]
        out[".".join(parts)] = (p, is_pkg)
    return out


def import_graph() -> dict[str, set[str]]:
    """Module -> the hydroservo modules it imports (``from pkg import mod`` counts as ``pkg.mod``)."""
    mods = _modules()
    graph: dict[str, set[str]] = {m: set() for m in mods}
    for name, (path, is_pkg) in mods.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = name.split(".") if is_pkg else name.split(".")[:-1]
                    base = base[: len(base) - node.level + 1]
                    mod = ".".join(base + ([node.module] if node.module else []))
                else:
                    mod = node.module or ""
                targets = [f"{mod}.{a.name}" if f"{mod}.{a.name}" in mods else mod for a in node.names]
            for t in targets:
                while t and t not in mods:  # "hydroservo.x.y" where y is a symbol of module x
                    t = t.rpartition(".")[0]
                if t and t != name and t.startswith("hydroservo"):
                    graph[name].add(t)
    return graph


def strongly_connected(graph: dict[str, set[str]]) -> list[list[str]]:
    """Tarjan's algorithm; the components with more than one member (the cycles)."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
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
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def layer_table() -> list[list[str]]:
    """The packages of each row of docs/architecture.md's layer table, top row first."""
    rows = []
    for line in (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8").splitlines():
        cells = line.split("|")
        if len(cells) > 3 and "`hydroservo" in cells[2]:
            rows.append(re.findall(r"`(hydroservo(?:\.\w+)?)`", cells[2]))
    return rows


def _layer_of(module: str, rows: list[list[str]]) -> int | None:
    best = None
    for i, names in enumerate(rows):
        for n in names:
            if (module == n or module.startswith(n + ".")) and (best is None or len(n) > len(best[1])):
                best = (i, n)
    return None if best is None else best[0]


def test_the_walker_finds_a_cycle_and_a_known_edge():
    # the check itself: a three-module cycle is one component, an acyclic graph has none
    assert strongly_connected({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert strongly_connected({"a": {"b"}, "b": set()}) == []
    g = import_graph()
    assert "hydroservo.calcs.registry" in g["hydroservo.calcs.valve"]  # `from ... import calc`
    assert "hydroservo.errors" in g["hydroservo.units"]


def test_no_import_cycle_between_modules():
    assert strongly_connected(import_graph()) == []


def test_every_module_belongs_to_a_layer_of_the_table():
    rows = layer_table()
    assert len(rows) >= 10
    missing = sorted(m for m in import_graph() if m != "hydroservo" and _layer_of(m, rows) is None)
    assert missing == [], "modules outside docs/architecture.md's layer table"


def test_each_layer_imports_only_the_layers_above_it():
    rows = layer_table()
    wrong = []
    for m, targets in import_graph().items():
        lm = _layer_of(m, rows)
        for t in targets:
            lt = _layer_of(t, rows)
            if t == "hydroservo" or lm is None or lt is None:
                continue  # the package root (its version) is open to all
            if lt > lm:
                wrong.append(f"{m} ({rows[lm][0]}) imports {t} ({rows[lt][0]})")
    assert wrong == []


def test_the_package_root_imports_no_layer():
    # every module may read hydroservo.__version__: the root must not pull a layer in
    assert import_graph()["hydroservo"] == set()


def test_no_module_creates_names_through_globals():
    # slot indices and other constants are written out, one line each, where a reader finds them
    hits = [f"{p.relative_to(SRC)}:{i}" for p in PKG.rglob("*.py")
            for i, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1) if "globals()[" in line]
    assert hits == []


def test_slots_are_consecutive_and_refuse_a_name_twice():
    from hydroservo.simulation.slots import Slots

    s = Slots()
    assert (s.add("a"), s.add("b", 3), s.add("c")) == (0, 1, 4) and s.size == 5 and s.names == ("a", "b", "c")
    with pytest.raises(ValueError, match="twice"):
        s.add("a")


def test_modules_are_short_enough_to_read_in_one_sitting():
    # about 700 lines; a compiled kernel family may be longer where a "Module length:" comment says why
    long = [f"{p.relative_to(SRC)} ({n} lines)" for p in PKG.rglob("*.py")
            if (n := len(p.read_text(encoding="utf-8").splitlines())) > 750
            and "# Module length:" not in p.read_text(encoding="utf-8")]
    assert long == []
