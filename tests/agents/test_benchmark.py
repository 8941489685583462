"""``maxaccel benchmark``: score cards and per-episode CSVs on the splits' published seeds, the random baseline,
one-line refusals (bad flags, a policy trained on another config) and the training seed check."""

from __future__ import annotations

import csv
import json
import math
import shutil
from pathlib import Path

import gymnasium as gym
import pytest

from agents.baselines import RandomPolicy, make_baseline
from agents.cli import main
from agents.evaluate import run_episode, wilson_interval
from agents.policies import SHIPPED_DIR
from dynamics.errors import ConfigError
from envs.departure.splits import EVALUATION_SEEDS, SPLITS

ENV_ID = "maxaccel/IntersectionDeparture-v0"


def refused(argv: list[str], capsys: pytest.CaptureFixture[str], *words: str) -> str:
    """``maxaccel ARGV`` exits 2 with one stderr line containing ``words``; returns the line."""
    assert main(argv) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and all(w in lines[0] for w in words), lines
    return lines[0]


def bench(tmp_path: Path, *flags: str) -> list[str]:
    return ["benchmark", "--out", str(tmp_path / "out"), "--no-progress", *flags]


def test_benchmark_writes_one_csv_row_per_episode_with_its_seed_and_a_score_card(tmp_path, capsys):
    argv = bench(tmp_path, "--model", "baseline:random", "baseline:physics_aware", "--split", "easy",
                 "--episodes", "6", "--json")
    assert main(argv) == 0
    cards = json.loads(capsys.readouterr().out)
    assert [(c["policy"], c["split"], c["episodes"]) for c in cards] == [
        ("baseline:random", "easy", 6), ("baseline:physics_aware", "easy", 6)]
    seeds = list(SPLITS["easy"].eval_seeds[:6])
    for card in cards:
        assert card["split_version"] == SPLITS["easy"].version
        assert (card["first_seed"], card["last_seed"]) == (seeds[0], seeds[-1])
        name = card["policy"].replace(":", "-").replace("_", "-")
        with (tmp_path / "out" / f"{name}_easy_episodes.csv").open() as fh:
            rows = list(csv.DictReader(fh))
        for key, column in (("safe_success", "safe_success"), ("collision", "crashed")):
            k = sum(r[column] == "True" for r in rows)
            assert card[f"{key}_rate"] == k / 6
            assert tuple(card[f"{key}_ci95"]) == pytest.approx(wilson_interval(k, 6), abs=1e-12)
        low, high = card["hard_braking_ci95"]
        assert 0.0 <= low <= card["hard_braking_rate"] <= high <= 1.0
        assert "pet_p5_ci95" in card
        low, high = card["time_to_clear_ci95"]
        assert math.isnan(low) or 0.0 <= low <= card["time_to_clear_s"] <= high
        assert all(r["hard_braking_events"].isdigit() and r["severe_braking_events"].isdigit() for r in rows)
        assert [int(r["episode_seed"]) for r in rows] == seeds
        assert [int(r["episode"]) for r in rows] == list(range(6))
        assert {r["policy"] for r in rows} == {card["policy"]} and {r["split"] for r in rows} == {"easy"}
        assert sum(r["safe_success"] == "True" for r in rows) == round(card["safe_success_rate"] * 6)
        saved = json.loads((tmp_path / "out" / f"{name}_easy_scorecard.json").read_text())
        assert saved["episodes"] == 6 and saved["policy"] == card["policy"]


def test_benchmark_is_deterministic_and_prints_a_table(tmp_path, capsys):
    out = tmp_path / "out" / "baseline-random_hard_episodes.csv"
    assert main(bench(tmp_path, "--model", "baseline:random", "--split", "hard", "--episodes", "4")) == 0
    first = out.read_text()
    table = capsys.readouterr().out
    assert "| baseline:random | hard v" in table and "safe success" in table
    assert main(bench(tmp_path, "--model", "baseline:random", "--split", "hard", "--episodes", "4")) == 0
    assert out.read_text() == first


def test_the_random_baseline_samples_the_action_space_from_the_episode_seed():
    env = gym.make(ENV_ID, config={"split": "easy"})
    policy = make_baseline("random")
    assert isinstance(policy, RandomPolicy) and policy.action_space == env.action_space
    seed = SPLITS["easy"].eval_seeds[3]
    assert run_episode(env, policy, seed) == run_episode(env, policy, seed)
    obs, info = env.reset(seed=seed)
    policy.reset()
    actions = [float(policy(obs, info)[0]) for _ in range(20)]
    assert len(set(actions)) == 20 and all(-1.0 <= a <= 1.0 for a in actions)
    discrete = make_baseline("random", {"action_type": "discrete"})
    discrete.reset()
    picks = {discrete(obs, info) for _ in range(60)}
    assert picks == {0, 1, 2, 3, 4}
    with pytest.raises(ConfigError, match="episode_seed"):
        RandomPolicy()(obs, {})


@pytest.mark.parametrize(("flags", "words"), [
    (["--model", "baseline:random", "--split", "medium"], ("--split", "easy", "standard", "hard", "all")),
    (["--model", "baseline:random", "--episodes", "0"], ("--episodes", "[1, 1000]")),
    (["--model", "baseline:random", "--episodes", "-3"], ("--episodes",)),
    (["--model", "baseline:random", "--episodes", "1001"], ("--episodes", "[1, 1000]")),
    (["--model", "baseline:random", "--episodes", "many"], ("--episodes", "invalid int")),
    (["--model", "baseline:nobody"], ("--model: unknown baseline", "baseline:physics_aware")),
    (["--model", "shipped:nobody"], ("--model", "no shipped policy")),
    (["--model", "baseline:random", "baseline:random"], ("--model", "label")),
])
def test_bad_flags_are_one_line_and_exit_2(tmp_path, capsys, flags, words):
    refused(bench(tmp_path, *flags), capsys, *words)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("out", ["", "  "])
def test_an_empty_out_is_one_line(tmp_path, capsys, monkeypatch, out):
    monkeypatch.chdir(tmp_path)
    refused(["benchmark", "--model", "baseline:random", "--split", "easy", "--episodes", "1", "--out", out], capsys,
            "--out", "empty")
    assert not list(tmp_path.iterdir())


def test_an_unwritable_out_is_one_line_before_any_episode(tmp_path, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    refused(["benchmark", "--model", "baseline:random", "--split", "easy", "--episodes", "2", "--out",
             str(blocker / "sub")], capsys, "--out", "not a folder")
    refused(["benchmark", "--model", "baseline:random", "--episodes", "2", "--out", "/proc/maxaccel"], capsys, "--out")


def _copied_policy(tmp_path: Path, change) -> Path:
    """A run folder holding the shipped realistic-ppo with its run.json changed by ``change(meta)``."""
    folder = tmp_path / "run"
    folder.mkdir()
    meta = json.loads((SHIPPED_DIR / "realistic-ppo.json").read_text())
    change(meta)
    (folder / "run.json").write_text(json.dumps(meta))
    shutil.copyfile(SHIPPED_DIR / "realistic-ppo.pt", folder / meta["policy"]["weights"])
    return folder


def test_a_policy_trained_on_another_config_is_one_line(tmp_path, capsys):
    def forget_observation(meta):
        meta["config"]["env_kwargs"]["config"]["observation_features"] = "privileged"  # 75 entries, the policy 74

    folder = _copied_policy(tmp_path, forget_observation)
    refused(bench(tmp_path, "--model", str(folder), "--split", "easy", "--episodes", "2"), capsys,
            "--model", "observation space", "trained on another config")
    other = tmp_path / "other"
    other.mkdir()

    def other_env(meta):
        meta["env_id"] = "maxaccel/HighwayFast-v0"

    shutil.move(str(_copied_policy(other, other_env)), tmp_path / "highway")
    refused(bench(tmp_path, "--model", str(tmp_path / "highway"), "--episodes", "2"), capsys,
            "--model", "HighwayFast-v0", ENV_ID)


def test_the_shipped_policies_fit_every_split():
    from agents.benchmark import plan

    cells = plan(["shipped:realistic-ppo", "shipped:stock-ppo"], list(SPLITS.values()), 3, Path("unused"))
    assert len(cells) == 6
    for cell in cells:
        assert cell.env_kwargs == {"config": {"action_type": "continuous", "split": cell.split.name}}


def test_mean_interval():
    from agents.benchmark import mean_interval

    low, high = mean_interval([1.0, 2.0, 3.0, 4.0])
    assert 1.0 <= low < 2.5 < high <= 4.0
    assert mean_interval([1.0, 2.0, 3.0, 4.0]) == (low, high)  # seeded: deterministic
    assert mean_interval([3.0, 3.0]) == (3.0, 3.0)
    assert all(math.isnan(v) for v in mean_interval([1.0]))
    # small samples of a positive time, where a Student-t interval goes below 0 s: never negative
    for sample in ([0.2, 9.0], [0.1, 0.2, 12.0], [0.5, 0.5, 0.6, 30.0]):
        low, high = mean_interval(sample)
        assert min(sample) <= low <= sum(sample) / len(sample) <= high <= max(sample)


@pytest.mark.parametrize("seed", [EVALUATION_SEEDS.start, EVALUATION_SEEDS.start + 12345, EVALUATION_SEEDS.start - 1])
def test_train_refuses_a_seed_in_the_evaluation_space(tmp_path, capsys, seed):
    cfg = tmp_path / "train.yaml"
    cfg.write_text(f"env_id: {ENV_ID}\ntotal_timesteps: 64\nn_envs: 1\nvec_env: dummy\n")
    refused(["train", "--config", str(cfg), "--seed", str(seed), "--runs-dir", str(tmp_path / "runs")], capsys,
            "--seed", "evaluation seed space")
    cfg.write_text(f"env_id: {ENV_ID}\ntotal_timesteps: 64\nn_envs: 1\nvec_env: dummy\nseed: {seed}\n")
    refused(["train", "--config", str(cfg), "--runs-dir", str(tmp_path / "runs")], capsys,
            "seed", "evaluation seed space")
    assert not (tmp_path / "runs").exists()
