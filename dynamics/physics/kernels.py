"""Compiled-or-pure-Python kernels: one source, two executions.

Every force-balance function of the models is written once, as a plain Python function decorated
with :func:`kernel`. The decorator returns the numba-compiled dispatcher (cached on disk), and
:func:`pure_python` rebuilds any kernel as an ordinary Python function whose calls to other kernels
also stay in Python. The scipy integrators use the pure-Python right-hand side, so the benchmark
compares the two honestly.
"""

from __future__ import annotations

import ast
import hashlib
import os
import types
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numba

#: the package whose kernel sources key the on-disk cache
PACKAGE_ROOT = Path(__file__).resolve().parents[1]


def _module_imports(path: Path, root: Path) -> set[Path]:
    """Files below ``root`` that the module at ``path`` imports (absolute ``dynamics...`` and relative)."""
    package = path.parent.relative_to(root.parent).parts  # e.g. ("dynamics", "physics")
    found: set[Path] = set()
    for node in ast.walk(ast.parse(path.read_bytes())):
        names: list[tuple[str, ...]] = []
        if isinstance(node, ast.Import):
            names = [tuple(alias.name.split(".")) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = tuple((node.module or "").split(".")) if node.module else ()
            if node.level:
                base = package[: len(package) - node.level + 1] + base
            names = [base] + [base + (alias.name,) for alias in node.names]
        for parts in names:
            if parts[:1] != (root.name,):
                continue
            target = root.parent.joinpath(*parts)
            for candidate in (target.with_suffix(".py"), target / "__init__.py"):
                if candidate.is_file():
                    found.add(candidate)
    return found


def kernel_source_hash(root: Path = PACKAGE_ROOT) -> str:
    """Hash of every module below ``root`` that defines kernels, and of every module they import,
    directly or through others (the constants a kernel reads are compiled into it), with their paths.

    numba's on-disk cache does not notice when a kernel that another kernel calls, or a constant it
    reads, changes in a different file, so the cache lives in a folder keyed by all of that source.
    (The self-contained ``numba.njit`` evaluators of :mod:`dynamics.limits` read nothing from other
    files; numba's own per-file cache check covers them.)"""
    todo = [p for p in root.rglob("*.py") if b"@kernel" in p.read_bytes() or b" = kernel(" in p.read_bytes()]
    seen: set[Path] = set()
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        seen.add(path)
        todo.extend(_module_imports(path, root) - seen)
    digest = hashlib.sha256()
    for path in sorted(seen):
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


_CACHE_ROOT = Path(os.environ.get("MAXACCEL_NUMBA_CACHE", Path.home() / ".cache" / "maxaccel" / "numba"))
numba.config.CACHE_DIR = str(_CACHE_ROOT / kernel_source_hash())  # type: ignore[attr-defined]

_KERNELS: dict[str, Any] = {}
_PURE: dict[str, Callable[..., Any]] = {}


def kernel(fn: Callable[..., Any]) -> Any:
    """Compile ``fn`` with numba (nopython, cached) and remember its Python source for :func:`pure_python`."""
    dispatcher = numba.njit(cache=True, fastmath=False, error_model="numpy")(fn)
    _KERNELS[fn.__name__] = dispatcher
    return dispatcher


def pure_python(dispatcher: Any) -> Callable[..., Any]:
    """The pure-Python version of a kernel: same code, with every kernel it calls also in Python."""
    name = dispatcher.py_func.__name__
    if name in _PURE:
        return _PURE[name]
    fn = dispatcher.py_func
    # One shared globals dict per module: kernel names resolve to pure versions, created lazily.
    namespace = dict(fn.__globals__)
    pure = types.FunctionType(fn.__code__, namespace, name, fn.__defaults__, fn.__closure__)
    _PURE[name] = pure
    for other_name, other in _KERNELS.items():
        if other_name in fn.__code__.co_names:
            namespace[other_name] = pure_python(other)
    return pure
