"""Shared test configuration: headless plotting, and the hypothesis profiles of the fuzz suites.

Fuzz suites (``tests/*/test_fuzz_*.py``) run the ``fast`` profile in ``make test``. Their
``@pytest.mark.slow`` twins run the ``full`` profile in ``make test-all``. To fuzz longer, set
``MAXACCEL_FUZZ_EXAMPLES`` (examples per property), e.g.
``MAXACCEL_FUZZ_EXAMPLES=5000 .venv/bin/python -m pytest -m "" tests -k fuzz``.
"""

import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

#: examples per property: a quick subset by default, the full suite in ``make test-all``
FUZZ_FAST_EXAMPLES = 25
FUZZ_FULL_EXAMPLES = int(os.environ.get("MAXACCEL_FUZZ_EXAMPLES", "400"))

_COMMON = {"deadline": None, "suppress_health_check": [HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
           "derandomize": True, "database": None}
settings.register_profile("fast", max_examples=FUZZ_FAST_EXAMPLES, **_COMMON)
settings.register_profile("full", max_examples=FUZZ_FULL_EXAMPLES, **_COMMON)
settings.load_profile("fast")


def _module_name(path, root):
    """Dotted module name of ``path`` below the repository ``root`` (a package's ``__init__`` is the package)."""
    parts = path.relative_to(root).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports_of(path, root):
    """Every module ``path`` imports, anywhere in the file (functions included), relative imports resolved."""
    import ast

    package = _module_name(path, root).split(".")
    if path.name != "__init__.py":
        package = package[:-1]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                prefix = package[: len(package) - node.level + 1]
                base = ".".join([*prefix, base] if base else prefix)
            out.add(base)
            out.update(f"{base}.{alias.name}" for alias in node.names)
    return out


def _import_graph(package_dir):
    """{module: set of modules of the same package it imports} for every module of ``package_dir``."""
    root = package_dir.parent
    modules = {_module_name(p, root): p for p in package_dir.rglob("*.py")}
    return {name: {m for m in _imports_of(p, root) if m in modules and m != name} for name, p in modules.items()}


def _find_cycle(graph):
    """One import cycle of ``graph`` as a list of modules, or None."""
    state, stack = {}, []

    def visit(node):
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state:
                found = visit(nxt)
                if found:
                    return found
        stack.pop()
        state[node] = 2
        return None

    for name in sorted(graph):
        if name not in state:
            found = visit(name)
            if found:
                return found
    return None


def _forbidden_imports(package_dir, forbidden):
    """(module, imported name) for every import of a ``forbidden`` top-level package in ``package_dir``."""
    root = package_dir.parent
    return sorted((_module_name(p, root), m) for p in package_dir.rglob("*.py") for m in _imports_of(p, root)
                  if m.split(".")[0] in forbidden)


@pytest.fixture(scope="session")
def import_graph():
    """Static import analysis of this repository's packages (layering and cycle tests)."""
    import types

    return types.SimpleNamespace(graph=_import_graph, find_cycle=_find_cycle, forbidden=_forbidden_imports,
                                 repo=Path(__file__).resolve().parents[1])
