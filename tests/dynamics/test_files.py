"""Reading user files: every bad file is one ConfigError that names it, nothing else."""

from __future__ import annotations

from pathlib import Path

import pytest

from dynamics.errors import ConfigError
from dynamics.files import check_output_path, load_json, load_yaml, parse_json, parse_yaml


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("a: 1\na: 2\n", "duplicate key 'a'"),
        ("[" * 5000, "nested deeper"),
        ("a: [" + "[" * 40 + "]" * 40 + "]", "nested deeper"),
        ("!!python/object/apply:os.system [echo pwned]", "invalid YAML"),
        ("a: [1, 2", "invalid YAML"),
    ],
)
def test_bad_yaml_is_one_config_error(text: str, problem: str) -> None:
    with pytest.raises(ConfigError, match=problem):
        parse_yaml(text, "vehicle")


@pytest.mark.parametrize(
    ("text", "problem"),
    [('{"a": 1, "a": 2}', "duplicate key"), ("[" * 100_000, "nested deeper"), ('{"c": NaN}', "NaN"),
     ('{"c": -Infinity}', "Infinity"), ("{", "invalid JSON")],
)
def test_bad_json_is_one_config_error(text: str, problem: str) -> None:
    with pytest.raises(ConfigError, match=problem):
        parse_json(text, "limits_files.V1")


def test_good_files_parse(tmp_path: Path) -> None:
    (tmp_path / "a.yaml").write_text("a: {b: [1, 2.5, x]}\n")
    (tmp_path / "a.json").write_text('{"a": {"b": [1, 2.5, null]}}')
    assert load_yaml(tmp_path / "a.yaml", "f") == {"a": {"b": [1, 2.5, "x"]}}
    assert load_json(tmp_path / "a.json", "f") == {"a": {"b": [1, 2.5, None]}}
    assert parse_json('{"c": NaN}', "f", allow_nan=True)["c"] != 0


def test_unreadable_files_name_the_file(tmp_path: Path) -> None:
    (tmp_path / "latin1.yaml").write_bytes("name: Citro\xebn\n".encode("latin-1"))
    with pytest.raises(ConfigError, match="not UTF-8"):
        load_yaml(tmp_path / "latin1.yaml", "vehicle")
    with pytest.raises(ConfigError, match="is a folder"):
        load_yaml(tmp_path, "vehicle")
    with pytest.raises(ConfigError, match="cannot read"):
        load_json(tmp_path / "missing.json", "limits_files.V1")


def test_output_paths_are_checked_without_writing(tmp_path: Path) -> None:
    (tmp_path / "file").write_text("x")
    for bad, problem in ((tmp_path, "is a folder"), (tmp_path / "file" / "out.json", "is not a folder"),
                         (Path("/proc/maxaccel-out.json"), "cannot write")):
        with pytest.raises(ConfigError, match=problem):
            check_output_path(bad, "--out")
    before = sorted(p.name for p in tmp_path.iterdir())
    assert check_output_path(tmp_path / "new" / "out.json", "--out") == tmp_path / "new" / "out.json"
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_config_errors_survive_a_process_boundary() -> None:
    import pickle

    err = pickle.loads(pickle.dumps(ConfigError("--out", "cannot write")))
    assert (err.field, err.problem, str(err)) == ("--out", "cannot write", "--out: cannot write")


def test_an_overlong_output_name_is_one_config_error(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="--out"):
        check_output_path(tmp_path / ("x" * 300) / "y.json", "--out")


def test_a_yaml_alias_bomb_is_refused_at_once() -> None:
    import time

    lines = ['a: &a ["x","x","x","x","x","x","x","x","x"]']
    for prev, name in zip("abcdefgh", "bcdefghi", strict=True):
        lines.append(f"{name}: &{name} [" + ",".join([f"*{prev}"] * 9) + "]")
    start = time.perf_counter()
    with pytest.raises(ConfigError, match="aliases"):
        parse_yaml("\n".join(lines), "vehicle")
    assert time.perf_counter() - start < 1.0


def test_replace_atomically_keeps_the_old_file_on_failure_and_the_suffix_for_writers(tmp_path):
    from dynamics.files import replace_atomically

    out = tmp_path / "report.png"
    out.write_text("old")
    seen = []

    def failing(tmp):
        seen.append(tmp.suffix)
        tmp.write_text("half")
        raise OSError("disk full")

    with pytest.raises(OSError):
        replace_atomically(out, failing)
    assert out.read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == ["report.png"]
    assert seen == [".png"]
    assert replace_atomically(out, lambda tmp: tmp.write_text("new")) == 3 and out.read_text() == "new"
