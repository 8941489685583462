"""Reading user files: UTF-8 text, YAML and JSON, with every failure as one :class:`ConfigError`.

Every spec sheet, grid, config and coefficient file that maxaccel reads goes through here, so a
file that is missing, a folder, not UTF-8, not valid YAML or JSON, nested absurdly deep, or that
repeats a key is refused with one line that names the file, instead of a traceback or a silent
last-key-wins.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable, Hashable
from pathlib import Path
from typing import Any

import yaml

from dynamics.errors import ConfigError

#: the deepest nesting of mappings and lists accepted in a user file (ours need fewer than 10)
MAX_DEPTH = 32
#: the largest user file read [bytes] (our largest config is a few hundred kB)
MAX_BYTES = 64 * 1024 * 1024


def read_text(path: str | os.PathLike[str], field: str) -> str:
    """The UTF-8 text of ``path``. Raises ConfigError naming ``field`` and the file."""
    p = Path(path)
    try:
        if p.is_dir():
            raise ConfigError(field, f"{str(p)!r} is a folder, not a file")
        if p.stat().st_size > MAX_BYTES:
            raise ConfigError(field, f"{str(p)!r} is larger than {MAX_BYTES // 2**20} MiB")
        data = p.read_bytes()
    except OSError as err:
        raise ConfigError(field, f"cannot read {str(p)!r}: {err.strerror or err}") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise ConfigError(field, f"{str(p)!r} is not UTF-8 text (byte {err.start})") from None


def _check_depth(value: Any, field: str) -> None:
    """Refuse nesting deeper than :data:`MAX_DEPTH` (iteratively: no recursion to overflow)."""
    stack: list[tuple[Any, int]] = [(value, 0)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, dict | list):
            if depth >= MAX_DEPTH:
                raise ConfigError(field, f"nested deeper than {MAX_DEPTH} levels")
            children = item.values() if isinstance(item, dict) else item
            stack.extend((child, depth + 1) for child in children)


class _UniqueKeyLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that refuses a mapping which repeats a key, and aliases (``*name``): a few
    hundred bytes of nested aliases expand to billions of nodes (the "billion laughs" file), and no
    maxaccel file needs them."""

    def compose_node(self, parent: Any, index: Any) -> Any:
        if self.check_event(yaml.events.AliasEvent):
            mark = self.peek_event().start_mark
            raise yaml.composer.ComposerError(None, None, f"aliases (*name) are not accepted (line {mark.line + 1})",
                                              mark)
        return super().compose_node(parent, index)


def _construct_mapping(loader: _UniqueKeyLoader, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
    loader.flatten_mapping(node)
    mapping: dict[Any, Any] = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if not isinstance(key, Hashable):
            raise yaml.constructor.ConstructorError(None, None, "a mapping key must be a scalar", key_node.start_mark)
        if key in mapping:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r} (line {key_node.start_mark.line + 1})", key_node.start_mark
            )
        mapping[key] = loader.construct_object(value_node, deep=deep)
    return mapping


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def parse_yaml(text: str, field: str) -> Any:
    """Parse YAML ``text`` safely (no tags that build objects); duplicate keys and deep nesting are refused."""
    try:
        data = yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as err:
        problem = str(err).replace("\n", " ")
        raise ConfigError(field, f"invalid YAML: {problem}") from None
    except RecursionError:
        raise ConfigError(field, f"nested deeper than {MAX_DEPTH} levels") from None
    _check_depth(data, field)
    return data


def _unique_pairs(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise ValueError(f"duplicate key {key!r}")
        out[key] = value
    return out


def _no_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a number JSON allows")


def parse_json(text: str, field: str, *, allow_nan: bool = False) -> Any:
    """Parse JSON ``text``; duplicate keys, deep nesting and (unless ``allow_nan``) NaN or Infinity are refused."""
    try:
        if allow_nan:
            data = json.loads(text, object_pairs_hook=_unique_pairs)
        else:
            data = json.loads(text, object_pairs_hook=_unique_pairs, parse_constant=_no_constant)
    except RecursionError:
        raise ConfigError(field, f"nested deeper than {MAX_DEPTH} levels") from None
    except ValueError as err:
        raise ConfigError(field, f"invalid JSON: {err}") from None
    _check_depth(data, field)
    return data


def load_yaml(path: str | os.PathLike[str], field: str) -> Any:
    """Read and parse the YAML file ``path`` (see :func:`read_text`, :func:`parse_yaml`)."""
    return parse_yaml(read_text(path, field), f"{field} ({Path(path).name})")


def load_json(path: str | os.PathLike[str], field: str, *, allow_nan: bool = False) -> Any:
    """Read and parse the JSON file ``path`` (see :func:`read_text`, :func:`parse_json`)."""
    return parse_json(read_text(path, field), f"{field} ({Path(path).name})", allow_nan=allow_nan)


def check_output_path(path: str | os.PathLike[str], field: str) -> Path:
    """Refuse an output path that cannot be written, before any long work starts.

    The path must not be a folder, its nearest existing parent must be a folder, and a probe file
    must be creatable there (this catches read-only and pseudo file systems such as /proc even for
    root). The probe is removed again; nothing else is created."""
    p = Path(path)
    try:
        if p.is_dir():
            raise ConfigError(field, f"{str(p)!r} is a folder; give a file name")
        existing = p.parent
        while not existing.exists() and existing != existing.parent:
            existing = existing.parent
        if not existing.is_dir():
            raise ConfigError(field, f"{str(existing)!r} is not a folder")
    except OSError as err:  # e.g. a name longer than the file system allows
        raise ConfigError(field, f"cannot use {str(p)[:80]!r}: {err.strerror or err}") from None
    try:
        if p.exists():
            with p.open("ab"):
                pass
        else:
            with tempfile.NamedTemporaryFile(dir=existing, prefix=".maxaccel-probe-"):
                pass
    except OSError as err:
        raise ConfigError(field, f"cannot write {str(p)!r}: {err.strerror or err}") from None
    return p


def replace_atomically(out: str | os.PathLike[str], write: Callable[[Path], None],
                       check: Callable[[Path], None] | None = None) -> int:
    """Write a file through ``write(tmp)`` to a temporary file beside ``out`` (same suffix, so writers
    that pick the format from it work), run ``check(tmp)``, then move it onto ``out`` (``os.replace``);
    returns the file's size [bytes]. On any failure, an interrupt included, the temporary file is
    removed and ``out`` is left as it was. The file gets the mode of one created the ordinary way."""
    target = Path(out)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=f".tmp{target.suffix}")
    tmp = Path(tmp_name)
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(fd, 0o666 & ~umask)  # mkstemp's own mode is 0600
        os.close(fd)
        write(tmp)
        if check is not None:
            check(tmp)
        size = tmp.stat().st_size
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return size
