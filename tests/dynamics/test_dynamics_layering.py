"""The layering rule: ``dynamics`` never imports the RL stack, and has no import cycles."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[2] / "dynamics"
FORBIDDEN = ("gymnasium", "highway_env", "stable_baselines3", "torch")


def test_importing_dynamics_and_every_submodule_loads_no_rl_library() -> None:
    modules = sorted(
        ".".join(p.relative_to(PACKAGE.parent).with_suffix("").parts)
        for p in PACKAGE.rglob("*.py")
        if p.name != "__init__.py"
    )
    code = (
        "import importlib, sys\n"
        f"for m in {modules!r}:\n"
        "    importlib.import_module(m)\n"
        f"print(sorted(m for m in sys.modules if m.split('.')[0] in {FORBIDDEN!r}))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=300)
    assert out.stdout.strip() == "[]", out.stdout


def test_no_module_of_dynamics_imports_an_rl_library_anywhere(import_graph) -> None:
    """Static: every import statement, inside functions too, relative ones resolved."""
    assert import_graph.forbidden(PACKAGE, FORBIDDEN) == []


def test_dynamics_has_no_import_cycles(import_graph) -> None:
    assert import_graph.find_cycle(import_graph.graph(PACKAGE)) is None


def test_the_cycle_check_sees_relative_and_function_level_imports(import_graph, tmp_path: Path) -> None:
    pkg = tmp_path / "dynamics"
    (pkg / "fit").mkdir(parents=True)
    for name in ("__init__.py", "fit/__init__.py"):
        (pkg / name).write_text("")
    (pkg / "fit" / "eq4.py").write_text("def f():\n    from . import table1\n")
    (pkg / "fit" / "table1.py").write_text("from dynamics.fit import eq4\n")
    (pkg / "vehicle.py").write_text("def g():\n    import torch\n")
    assert import_graph.find_cycle(import_graph.graph(pkg)) == ["dynamics.fit.eq4", "dynamics.fit.table1",
                                                                "dynamics.fit.eq4"]
    assert import_graph.forbidden(pkg, FORBIDDEN) == [("dynamics.vehicle", "torch")]
