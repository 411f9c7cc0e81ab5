"""The package's layers: every import points down (or stays inside its own layer).

The order is declared once, here, bottom first; the README's module map follows
it. A module's layer is its top-level name under ``amputee_gait`` (a subpackage
or a root module). Imports inside functions count too: a deferred import is
still a dependency.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "amputee_gait"

LAYERS = (
    ("errors", "conventions", "vector_layout", "argtypes", "io", "parameter_fields", "body_scaling", "run_files",
     "output_paths"),
    # shared by everything: errors, constants, strict files (parameter declarations' machinery and their body
    # scaling, run folders)
    ("model",),  # the body: anthropometry, URDF building, validation, loading
    ("dynamics",),  # contact, integration, gait events, Pinocchio views
    ("gait", "interop"),  # reference curves and gait-lab metrics; the gait lab's file formats, both ways
    ("control",),  # PD tracking, knee mechanisms, prosthesis and amputee controllers
    ("walking",),  # the walks and their comparison
    ("optimisation", "visualisation"),  # jobs over walks; replays and figures of walks
    ("studies",),  # many designs: geometry sweeps that re-optimise each geometry
    ("report", "bench", "mujoco_anchor", "cli"),  # the study, the benchmark (MuJoCo as its anchor), the command line
    ("entry_point", "__main__"),  # the console command and `python -m amputee_gait`: process settings before NumPy, then the CLI
)


def _layer_of(name: str) -> int | None:
    for index, names in enumerate(LAYERS):
        if name in names:
            return index
    return None


def _module_name(path: Path, root: Path) -> tuple[str, ...]:
    parts = path.relative_to(root).with_suffix("").parts
    return parts[:-1] if parts[-1] == "__init__" else parts


def _imported_modules(path: Path, root: Path) -> list[tuple[int, tuple[str, ...]]]:
    """(line, module path under the package) of every import of our own package in ``path``."""
    module = _module_name(path, root)
    package = module if path.name == "__init__.py" else module[:-1]
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                parts = tuple(alias.name.split("."))
                if parts[0] == root.name:
                    found.append((node.lineno, parts[1:]))
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - (node.level - 1)]
                target = base + tuple(node.module.split(".") if node.module else ())
            elif node.module and node.module.split(".")[0] == root.name:
                target = tuple(node.module.split(".")[1:])
            else:
                continue
            if target:
                found.append((node.lineno, target))
            else:  # `from . import x` at the root: x is a module or a name of __init__
                found.extend((node.lineno, (alias.name,)) for alias in node.names)
    return found


def layer_violations(root: Path) -> list[str]:
    """Every upward import, and every module whose layer is not declared, under package ``root``."""
    problems = []
    for path in sorted(root.rglob("*.py")):
        module = _module_name(path, root)
        if not module:
            continue  # the package's __init__ only holds the version
        own = _layer_of(module[0])
        where = path.relative_to(root.parent)
        if own is None:
            problems.append(f"{where}: '{module[0]}' is in no layer; add it to LAYERS in {Path(__file__).name}")
            continue
        for line, target in _imported_modules(path, root):
            theirs = _layer_of(target[0])
            if theirs is not None and theirs > own:
                problems.append(f"{where}:{line} imports {'.'.join(target)} from a higher layer")
    return problems


def test_every_import_points_down():
    assert layer_violations(SRC) == []


def _write(root: Path, relative: str, text: str = "") -> None:
    path = root / relative
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)


@pytest.mark.parametrize(
    ("importer", "statement"),
    [
        ("model/builder.py", "from ..control.knee import law\n"),
        ("model/builder.py", "def f():\n    from ..walking import walk\n"),
        ("dynamics/contact.py", "import amputee_gait.gait.metrics\n"),
        ("io.py", "from .model import builder\n"),
    ],
)
def test_an_upward_import_is_caught(tmp_path, importer, statement):
    root = tmp_path / "amputee_gait"
    for package in ("model", "dynamics", "gait", "control", "walking"):
        _write(root, f"{package}/__init__.py")
    _write(root, "__init__.py")
    _write(root, importer, statement)
    problems = layer_violations(root)
    assert len(problems) == 1 and "from a higher layer" in problems[0]


def test_a_downward_import_passes_and_an_undeclared_module_is_named(tmp_path):
    root = tmp_path / "amputee_gait"
    _write(root, "__init__.py")
    _write(root, "control/__init__.py", "from ..model.builder import x\nfrom ..errors import E\n")
    _write(root, "surveys/sweep.py", "from ..walking import walk\n")
    assert layer_violations(root) == [
        "amputee_gait/surveys/sweep.py: 'surveys' is in no layer; add it to LAYERS in test_import_layers.py"
    ]
