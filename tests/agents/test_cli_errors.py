"""The agents' subcommands turn the bad inputs of issue 16 into one line and exit code 2, before any work."""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest
import yaml

from agents.cli import main
from agents.env_ids import allowed_env_ids

TINY = {"env_id": "maxaccel/HighwayFast-v0", "total_timesteps": 64, "n_envs": 1, "vec_env": "dummy",
        "hyperparams": {"n_steps": 32, "batch_size": 32}}


def refused(argv: list[str], capsys: pytest.CaptureFixture[str], *words: str) -> str:
    """``maxaccel ARGV`` exits 2 with one stderr line containing ``words``; returns the line."""
    assert main(argv) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and all(w in lines[0] for w in words), lines
    return lines[0]


def files(tmp_path: Path) -> dict[str, Path]:
    """Bad user files: not UTF-8, nested too deep (YAML and JSON), duplicate keys, a regular file."""
    out = {"latin1": tmp_path / "latin1.yaml", "deep": tmp_path / "deep.yaml", "deep_json": tmp_path / "deep.json",
           "dupe": tmp_path / "dupe.yaml", "file": tmp_path / "a_file"}
    out["latin1"].write_bytes("env_id: caf\xe9".encode("latin-1"))
    out["deep"].write_text("[" * 3000 + "]" * 3000)
    out["deep_json"].write_text('{"a": ' * 3000 + "1" + "}" * 3000)
    out["dupe"].write_text("env_id: maxaccel/HighwayFast-v0\nenv_id: maxaccel/Intersection-v0\n")
    out["file"].write_text("a regular file")
    return out


@pytest.mark.parametrize(("kind", "words"), [("latin1", "not UTF-8"), ("deep", "nested deeper"),
                                             ("deep_json", "nested deeper"), ("dupe", "duplicate key")])
@pytest.mark.parametrize("command", ["train", "evaluate", "experiment"])
def test_unreadable_config_files_are_one_line(tmp_path, capsys, kind, words, command):
    path = files(tmp_path)[kind]
    flag = {"train": ["--config"], "evaluate": ["--model", "baseline:physics_aware", "--env-config"],
            "experiment": ["--config"]}[command]
    refused([command, *flag, str(path)], capsys, words)


@pytest.mark.parametrize(("argv", "words"), [
    (["evaluate", "--model", "baseline:physics_aware", "--episodes", "0"], ("--episodes",)),
    (["evaluate", "--model", "baseline:physics_aware", "--episodes", "nan"], ("--episodes", "invalid int")),
    (["evaluate", "--model", "baseline:physics_aware", "--seeds", "-1"], ("--seeds",)),
    (["evaluate", "--model", "baseline:physics_aware", "--seeds", "inf"], ("--seeds",)),
    (["evaluate", "--model", "baseline:physics_aware", "--seeds", str(2**32 - 1)], ("--seeds",)),
    (["evaluate", "--model", "baseline:nope"], ("--model: unknown baseline 'nope'", "baseline:physics_aware")),
    (["benchmark", "--model", "baseline:nope"], ("--model: unknown baseline 'nope'",)),
    (["benchmark", "--model", "baseline:random", "--out", ""], ("--out", "empty")),
    (["baselines", "--episodes", "-5"], ("--episodes",)),
    (["baselines", "--seed", str(2**40)], ("--seed",)),
    (["baselines", "--limits", "magic"], ("--limits",)),
    (["baselines", "--config", "[" * 5000 + "]" * 5000], ("--config", "nested deeper")),
    (["baselines", "--config", '{"traffic_flow_vph": NaN}'], ("--config", "NaN")),
    (["experiment", "--config", "x.yaml", "--workers", "1000"], ("--workers",)),
    (["train", "--config", "x.yaml", "--seed", "-1"], ("--seed",)),
    (["train", "--config", "x.yaml", "--allow-pickle"], ("--allow-pickle", "--resume")),
    (["train", "--config", "x.yaml", "--bogus"], ("unrecognized arguments",)),
    (["evaluate"], ("--model", "required")),
])
def test_bad_flags_are_one_line(capsys, argv, words):
    refused(argv, capsys, *words)


def test_output_paths_are_checked_before_any_work(tmp_path, capsys):
    cfg = tmp_path / "tiny.yaml"
    cfg.write_text(yaml.safe_dump(TINY))
    bad = files(tmp_path)["file"]
    refused(["train", "--config", str(cfg), "--runs-dir", str(bad / "runs")], capsys, "--runs-dir", "not a folder")
    refused(["train", "--config", str(cfg), "--runs-dir", "/proc/maxaccel"], capsys, "--runs-dir")
    t0 = time.perf_counter()
    refused(["baselines", "--episodes", "100000", "--output", str(bad / "b.md")], capsys, "--output")
    refused(["baselines", "--output", str(tmp_path)], capsys, "--output", "folder")
    assert time.perf_counter() - t0 < 5.0  # refused before the first of 600 000 episodes


def test_env_ids_are_never_imported_by_name(tmp_path, capsys):
    assert "maxaccel/IntersectionDeparture-v0" in allowed_env_ids() and "highway-fast-v0" in allowed_env_ids()
    assert "CartPole-v1" not in allowed_env_ids()
    env_config = tmp_path / "env.yaml"
    for env_id in ("tests.agents.evil:Env", "os:system", "CartPole-v1"):
        env_config.write_text(yaml.safe_dump({"env_id": env_id}))
        refused(["evaluate", "--model", "baseline:physics_aware", "--env-config", str(env_config)], capsys,
                "not an allowed env id")
        cfg = tmp_path / "train.yaml"
        cfg.write_text(yaml.safe_dump({**TINY, "env_id": env_id}))
        refused(["train", "--config", str(cfg), "--runs-dir", str(tmp_path / "runs")], capsys, "env_id")
    run = tmp_path / "run"
    run.mkdir()
    (run / "run.json").write_text(json.dumps({"algo": "ppo", "env_id": "os:system", "config": {}}))
    refused(["evaluate", "--model", str(run)], capsys, "env_id", "not an allowed env id")
    assert not (tmp_path / "runs").exists()


def test_a_policy_on_an_env_with_other_spaces_is_one_line(tmp_path, capsys):
    env_config = tmp_path / "env.yaml"
    env_config.write_text(yaml.safe_dump({"config": {"action_type": "discrete"}}))
    refused(["evaluate", "--model", "shipped:realistic-ppo", "--env-config", str(env_config), "--episodes", "1"],
            capsys, "action space")


def test_training_file_errors_name_the_file_inside_an_experiment(tmp_path, capsys):
    train = tmp_path / "train.yaml"
    train.write_text(yaml.safe_dump({**TINY, "hyperparams": {"batch_size": 0}}))
    experiment = tmp_path / "e.yaml"
    experiment.write_text(yaml.safe_dump({"train": {"stock": str(train)}, "runs_dir": str(tmp_path / "runs"),
                                          "results_dir": str(tmp_path / "results")}))
    refused(["experiment", "--config", str(experiment), "--stage", "report"], capsys,
            "train.stock (train.yaml) hyperparams.batch_size")


def test_unreachable_ray_address_is_one_line_within_seconds(tmp_path, capsys):
    experiment = tmp_path / "e.yaml"
    train = tmp_path / "train.yaml"
    train.write_text(yaml.safe_dump(TINY))
    experiment.write_text(yaml.safe_dump({"train": {"stock": str(train)}, "seeds": [0], "runs_dir": str(tmp_path / "r"),
                                          "results_dir": str(tmp_path / "results")}))
    t0 = time.perf_counter()
    refused(["experiment", "--config", str(experiment), "--backend", "ray", "--address", "127.0.0.1:1"], capsys,
            "--address", "cannot reach Ray")
    assert time.perf_counter() - t0 < 15.0
    assert not (tmp_path / "r").exists()
