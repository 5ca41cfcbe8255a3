"""The package's layout rules: a Drake-free core, no import cycles, no private names across
modules, arrows that point down (physics below systems and separation, separation never
importing systems)."""

from __future__ import annotations

import ast
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np

import hexsep

ROOT = Path(hexsep.__file__).parent


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _top_level_imports(path: Path) -> list[tuple[str, list[str]]]:
    """(module, names) of every import at module level (not inside functions: those are lazy
    by design and cannot make a cycle at import time)."""
    tree = ast.parse(path.read_text())
    found = []
    for node in tree.body:
        if isinstance(node, ast.If):  # `if TYPE_CHECKING:` blocks are not run
            continue
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.append((node.module, [a.name for a in node.names]))
        elif isinstance(node, ast.Import):
            found.extend((a.name, []) for a in node.names)
    return found


MODULES = {_module_name(p): p for p in ROOT.rglob("*.py")}


def test_separation_and_logs_import_and_replay_without_drake():
    # pydrake blocked in sys.modules: importing it raises, so any path to it fails the test.
    code = textwrap.dedent("""
        import sys
        import numpy as np
        sys.modules["pydrake"] = None
        import hexsep.separation, hexsep.logs
        from hexsep.separation.phases import PhaseConfig
        from hexsep.separation.replay import replay
        n = 400
        t = np.arange(n) * 0.05
        F = np.tile([0.3, -0.2, 0.1], (n, 1))
        F[250:, 1] += 5.0  # a push of 5 N along body y from sample 250
        series = {"t": t, "tau_obse": np.zeros((n, 3)), "F_obse": F,
                  "rotor_speeds": np.full((n, 6), 700.0), "q_WB": np.tile([1.0, 0, 0, 0], (n, 1)),
                  "w_B": np.zeros((n, 3)), "v_B": np.zeros((n, 3))}
        config = PhaseConfig(hover_start=0.0, calibration_samples=40)
        run = replay(series, "hover_baseline", seed=0, config=config)
        # hover mean (0.3, -0.2, 0.1) subtracted: the 5 N push alone, from the interaction on
        print(repr(run.F_inte_hat[-1].tolist()))
        print(sorted(m for m in sys.modules if m.startswith("pydrake") and sys.modules[m]))
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.splitlines()
    np.testing.assert_allclose(eval(out[0]), [0.0, 5.0, 0.0], rtol=0, atol=1e-12)
    assert out[1] == "[]"


def _all_imports(path: Path) -> list[tuple[str, list[str]]]:
    """(module, names) of every import in the file: at module level, inside functions and
    under ``if TYPE_CHECKING:`` alike (a lazy import hides an arrow, it does not remove it)."""
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.append((node.module, [a.name for a in node.names]))
        elif isinstance(node, ast.Import):
            found.extend((a.name, []) for a in node.names)
    return found


def _annotation_imports(path: Path) -> set[str]:
    """Modules imported only under ``if TYPE_CHECKING:`` at module level."""
    found = set()
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            for inner in ast.walk(node):
                if isinstance(inner, ast.ImportFrom) and inner.module:
                    found.add(inner.module)
    return found


def test_physics_imports_no_drake_and_nothing_above_it():
    """Not at module level, not in a function, not for annotations: physics takes plain
    values, never a scenario's (or any upper floor's) objects. The one allowance: the
    physical parameter dataclasses of hexsep.params named in annotations only."""
    for name, path in MODULES.items():
        if not name.startswith("hexsep.physics"):
            continue
        annotations = _annotation_imports(path)
        for module, _ in _all_imports(path):
            assert not module.startswith("pydrake"), f"{name} imports {module}"
            assert not module.startswith("hexsep.scenario"), f"{name} imports {module}"
            if module.startswith("hexsep") and not module.startswith("hexsep.physics"):
                assert module == "hexsep.params" and module in annotations, (
                    f"{name} imports {module}")


def test_separation_never_imports_the_systems_or_the_studies():
    for name, path in MODULES.items():
        if not name.startswith(("hexsep.separation", "hexsep.logs")):
            continue
        for module, _ in _top_level_imports(path):
            assert not module.startswith(("pydrake", "hexsep.systems", "hexsep.studies",
                                          "hexsep.diagram", "hexsep.simulate")), (
                f"{name} imports {module}")


def import_graph(modules: dict[str, Path]) -> dict[str, set[str]]:
    """{module: the hexsep modules it imports}, every import counted (:func:`_all_imports`),
    a submodule's import reaching its parent packages too (Python runs their __init__ first);
    a package's __init__ importing its own submodules is the package's face, not an arrow."""
    graph = {}
    for name, path in modules.items():
        targets = set()
        for module, names in _all_imports(path):
            if not module.startswith("hexsep"):
                continue
            # `from hexsep.pkg import mod` imports the submodule hexsep.pkg.mod
            subs = {f"{module}.{n}" for n in names} & modules.keys()
            for target in subs or {module}:
                parts = target.split(".")
                targets |= {".".join(parts[:k]) for k in range(1, len(parts) + 1)}
        face = path.name == "__init__.py"
        graph[name] = {t for t in targets if t in modules and t != name
                       and not (face and t.startswith(name + "."))
                       and not name.startswith(t + ".")}  # a module's own parents: its face
    return graph


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Every strongly connected set of more than one module (Tarjan), sorted."""
    index, low, stack, on, found = {}, {}, [], set(), []

    def connect(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            connect(v)
    return found


def test_no_import_cycles():
    """docs/layout.md: no import cycles, lazy imports (in functions, for annotations) counted."""
    cycles = import_cycles(import_graph(MODULES))
    assert not cycles, "import cycles: " + "; ".join(" <-> ".join(c) for c in cycles)


def test_the_cycle_search_finds_a_lazy_cycle_and_passes_a_package_face(tmp_path):
    """On a made-up package: a cycle through a function-level and an annotation-only import
    is found; a package's __init__ importing its own submodule, which imports a sibling
    through the package, is not a cycle."""
    files = {
        "hexsep/__init__.py": "",
        "hexsep/a.py": "def f():\n    from hexsep.pkg import b\n",
        "hexsep/pkg/__init__.py": "from hexsep.pkg.b import g\n",
        "hexsep/pkg/b.py": ("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
                            "    from hexsep.c import C\ndef g():\n    pass\n"),
        "hexsep/pkg/d.py": "from hexsep.pkg import b\n",
        "hexsep/c.py": "import hexsep.a\n",
    }
    for rel, text in files.items():
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(text)
    root = tmp_path / "hexsep"

    def name(p):
        parts = p.relative_to(tmp_path).with_suffix("").parts
        return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)

    modules = {name(p): p for p in root.rglob("*.py")}
    cycles = import_cycles(import_graph(modules))
    assert any({"hexsep.a", "hexsep.c", "hexsep.pkg.b"} <= set(c) for c in cycles), cycles
    (tmp_path / "hexsep/c.py").write_text("")  # the lazy cycle broken: the face remains
    assert import_cycles(import_graph(modules)) == []


def test_no_private_name_is_imported_from_another_module():
    for name, path in MODULES.items():
        for module, names in _top_level_imports(path):
            if module.startswith("hexsep"):
                private = [n for n in names if n.startswith("_") and n != "__version__"]
                assert not private, f"{name} imports private {private} from {module}"
    for path in ROOT.rglob("*.py"):  # the lazy imports inside functions too
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("hexsep"):
                private = [a.name for a in node.names if a.name.startswith("_")]
                assert not private, f"{path.name} imports private {private} from {node.module}"
                hidden = [part for part in node.module.split(".") if part.startswith("_")]
                assert not hidden, f"{path.name} imports from the private module {node.module}"


def test_version_is_the_package_metadata():
    from importlib.metadata import version

    assert hexsep.__version__ == version("hexsep")
