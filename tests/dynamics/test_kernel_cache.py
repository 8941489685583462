"""The numba cache key covers the kernel sources of every sub-package and what they import."""

from __future__ import annotations

import shutil
from pathlib import Path

import numba

from dynamics.physics import kernels

PACKAGE = Path(kernels.__file__).resolve().parents[1]


def _copy(tmp_path: Path) -> Path:
    root = tmp_path / "dynamics"
    shutil.copytree(PACKAGE, root, ignore=shutil.ignore_patterns("__pycache__", "data"))
    return root


def test_the_cache_folder_is_keyed_by_the_kernel_sources() -> None:
    assert Path(numba.config.CACHE_DIR).name == kernels.kernel_source_hash()


def test_a_changed_kernel_in_a_sub_package_changes_the_key(tmp_path: Path) -> None:
    root = _copy(tmp_path)
    before = kernels.kernel_source_hash(root)
    tyre = root / "physics" / "tyre.py"
    assert b"@kernel" in tyre.read_bytes()
    tyre.write_text(tyre.read_text() + "\n# changed\n")
    assert kernels.kernel_source_hash(root) != before


def test_a_new_kernel_module_deeper_in_the_tree_changes_the_key(tmp_path: Path) -> None:
    root = _copy(tmp_path)
    before = kernels.kernel_source_hash(root)
    extra = root / "physics" / "extra"
    extra.mkdir()
    source = "from dynamics.physics.kernels import kernel\n\n\n@kernel\ndef f(x):\n    return x\n"
    (extra / "brake.py").write_text(source)
    assert kernels.kernel_source_hash(root) != before


def test_a_constant_a_kernel_reads_from_a_plain_module_changes_the_key(tmp_path: Path) -> None:
    """numba compiles module constants into the kernel: the module they live in is part of the key,
    whether imported absolutely or relatively."""
    root = _copy(tmp_path)
    (root / "physics" / "tyre_constants.py").write_text("PEAK_SCALE = 1.0\n")
    tyre = root / "physics" / "tyre.py"
    tyre.write_text("from .tyre_constants import PEAK_SCALE  # noqa: F401\n" + tyre.read_text())
    before = kernels.kernel_source_hash(root)
    (root / "physics" / "tyre_constants.py").write_text("PEAK_SCALE = 0.3\n")
    assert kernels.kernel_source_hash(root) != before


def test_a_change_outside_the_kernels_and_their_imports_keeps_the_key(tmp_path: Path) -> None:
    root = _copy(tmp_path)
    before = kernels.kernel_source_hash(root)
    eq3 = root / "fit" / "eq3.py"
    assert b"@kernel" not in eq3.read_bytes()
    eq3.write_text(eq3.read_text() + "\n# changed\n")
    assert kernels.kernel_source_hash(root) == before
