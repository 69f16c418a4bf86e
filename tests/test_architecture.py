"""The house rules of docs/architecture.md, read from the code's imports (an AST walk, no
import is executed): no import cycles between hymac's modules, and no room imports a room
above it."""

import ast
from pathlib import Path

import hymac

SRC = Path(hymac.__file__).parent

#: Rooms from the bottom up: a room may import its own layer and the layers below it.
LAYERS = (
    {"errors", "console", "units", "_validate", "_jit", "_lazy", "results", "expressions", "io", "tables",
     "data", "pages"},
    {"motion", "linkage", "drivetrain", "drives"},
    {"rig"},
    {"config", "config_two_input"},
    {"analysis"},
    {"simulation"},
    {"control", "bondgraph"},
    {"studies", "validation", "export"},
    {"report"},
    {"cli", "__main__", "app", "api", "examples_command"},
)


def _modules() -> dict[str, Path]:
    out = {}
    for path in SRC.rglob("*.py"):
        parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def _imports(name: str, path: Path, modules) -> set[str]:
    """Every hymac module ``name`` imports, at any depth of its code (a deferred import
    still makes the dependency)."""
    found = set()
    is_package = path.name == "__init__.py"
    tree = ast.parse(path.read_text(encoding="utf-8"))
    typing_only = {id(n) for block in ast.walk(tree) if _is_type_checking(block)
                   for n in ast.walk(block)}
    for node in ast.walk(tree):
        if id(node) in typing_only:            # `if TYPE_CHECKING:` imports never run
            continue
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = name.split(".")[: len(name.split(".")) - node.level + is_package]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module
            targets = [mod] + [f"{mod}.{a.name}" for a in node.names]
        else:
            continue
        for t in targets:
            # a module's own ancestor packages are imported before it anyway: not an edge
            if t in modules and not name.startswith(t + ".") and t != name:
                found.add(t)
    return found


def _is_type_checking(node) -> bool:
    return isinstance(node, ast.If) and (
        (isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING")
        or (isinstance(node.test, ast.Attribute) and node.test.attr == "TYPE_CHECKING"))


def _graph():
    modules = _modules()
    return {m: _imports(m, p, modules) for m, p in modules.items()}


def _cycles(graph) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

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


def _room(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def _layer(room: str) -> int:
    for k, rooms in enumerate(LAYERS):
        if room in rooms:
            return k
    raise AssertionError(f"room {room!r} is in no layer of LAYERS: add it where it belongs")


def test_no_import_cycles():
    assert _cycles(_graph()) == []


def test_no_room_imports_a_room_above_it():
    upward = sorted(f"{m} -> {t}" for m, targets in _graph().items() for t in targets
                    if _room(m) != "__init__" and _room(t) != "__init__"
                    and _layer(_room(t)) > _layer(_room(m)))
    assert upward == []


def test_the_checks_see_a_cycle_and_an_upward_import():
    graph = {"hymac.a.x": {"hymac.a.y"}, "hymac.a.y": {"hymac.a.x"}, "hymac.a.z": set()}
    assert _cycles(graph) == [["hymac.a.x", "hymac.a.y"]]
    assert _layer("report") > _layer("linkage")


#: The figure modules: the only ones that import matplotlib (docs/architecture.md).
MATPLOTLIB_MODULES = {
    "hymac.report.figures", "hymac.report.two_input_figures", "hymac.simulation.plotting",
    "hymac.control.figures", "hymac.studies.figures", "hymac.studies.drive_sizing_report",
    "hymac.bondgraph.draw", "hymac.pages.figures", "hymac.simulation.drive_plotting",
    "hymac.report.figure_canvas", "hymac.report.differential_figures",
    "hymac.studies.two_input_drive_sizing_report",
}


def _importers_of(package: str) -> set[str]:
    """The hymac modules that import ``package`` (or a sub-module of it) anywhere in their
    code, ``if TYPE_CHECKING`` blocks excepted."""
    out = set()
    for name, path in _modules().items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        typing_only = {id(n) for block in ast.walk(tree) if _is_type_checking(block)
                       for n in ast.walk(block)}
        for node in ast.walk(tree):
            if id(node) in typing_only:
                continue
            if isinstance(node, ast.Import):
                mods = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and not node.level:
                mods = [node.module or ""]
            else:
                continue
            if any(m == package or m.startswith(package + ".") for m in mods):
                out.add(name)
    return out


def test_matplotlib_only_in_the_figure_modules():
    assert _importers_of("matplotlib") - MATPLOTLIB_MODULES == set()


def test_one_toml_parser():
    """Every file kind is parsed by hymac.io.parse_toml (the one reader)."""
    assert _importers_of("tomllib") == {"hymac.io"}


def test_no_test_module_sets_mpmath_s_precision_at_import():
    """mpmath's working precision is process-wide, and test modules are all imported at
    collection, before any test runs: a module-level ``mp.dps = 30`` in one of them lowered
    the 80-digit dead-centre references (``tests/linkage/mp_reference.py``, the one module
    that sets it at import) for the whole run.  A module sets its digits per test
    (``mpmath.workdps`` in a fixture); ``tests/conftest.py`` restores them after each."""
    tests = Path(__file__).parent
    offenders = []
    for path in sorted(tests.rglob("*.py")):
        if path.name == "mp_reference.py":
            continue
        tree = ast.parse(path.read_text())
        for node in tree.body:                       # module level only
            if isinstance(node, (ast.Assign, ast.AugAssign)):
                targets = node.targets if isinstance(node, ast.Assign) else [node.target]
                for t in targets:
                    if isinstance(t, ast.Attribute) and t.attr in ("dps", "prec"):
                        offenders.append(f"{path.relative_to(tests)}:{node.lineno}")
    assert not offenders, offenders
