"""The safe policy format: shipped policies act exactly as their former SB3 zip + pickle, the converter
and checkpoints round-trip, and damaged or altered files are one ConfigError."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import torch
from stable_baselines3 import DQN, PPO, SAC
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecNormalize

from agents import policies
from agents.checkpoints import read_checkpoint, restore_checkpoint, write_checkpoint
from agents.legacy import convert_sb3_policy
from agents.policies import load_policy, resolve_policy, shipped_names
from agents.safe_format import NormalizationStats, PolicyRecord, write_policy
from dynamics.errors import ConfigError

DATA = Path(__file__).parent / "data"
#: stand-in envs of the three algorithms (cheap Gymnasium classics: discrete and continuous actions)
SMALL = {"ppo": (PPO, "CartPole-v1", {"n_steps": 32, "batch_size": 32, "n_epochs": 1}),
         "sac": (SAC, "Pendulum-v1", {"learning_starts": 16, "buffer_size": 500, "batch_size": 16}),
         "dqn": (DQN, "CartPole-v1", {"learning_starts": 16, "buffer_size": 500, "batch_size": 16})}


def small_model(algo: str, steps: int = 0, seed: int = 0) -> tuple[object, VecNormalize]:
    cls, env_id, kwargs = SMALL[algo]
    venv = VecNormalize(make_vec_env(env_id, n_envs=1, seed=seed), norm_obs=True, norm_reward=True)
    model = cls("MlpPolicy", venv, seed=seed, device="cpu", policy_kwargs={"net_arch": [16, 16],
                                                                           "activation_fn": torch.nn.Tanh}, **kwargs)
    if steps:
        model.learn(steps)
    return model, venv


@pytest.mark.parametrize("name", ["realistic-ppo", "stock-ppo"])
def test_shipped_policy_reproduces_its_runs_sb3_zip_and_pickle_actions(name):
    """``data/shipped_actions.npz`` (``data/make_shipped_actions.py``): 200 observations of departure episodes
    (physics-aware baseline on the policy's evaluation env, seeds 500…) and 100 uniform ones in the
    observation box, with the deterministic actions of the SB3 ``model.zip`` (``PPO.load``) and
    ``vecnormalize.pkl`` (``pickle.load``) that its training run wrote beside ``policy.pt``. The safe files are
    checked with the stored statistics as they are; a loaded policy floors their variance
    (tests/envs/test_departure_observation_artefacts.py), which changes some actions by design."""
    fixture = np.load(DATA / "shipped_actions.npz", allow_pickle=False)
    obs, expected = fixture[f"{name}/obs"], fixture[f"{name}/actions"]
    assert obs.shape == (300, 74)
    policy = load_policy(f"shipped:{name}")
    assert policy.files.record is not None and policy.files.record.normalization is not None
    stored = policy.files.record.normalization
    actions = np.stack([policy.policy.predict(stored.normalize(o), deterministic=True)[0] for o in obs])
    # identical here; a BLAS of another machine may round the last bit of a float32 differently
    np.testing.assert_allclose(actions, expected, rtol=0, atol=1e-5)
    assert len(np.unique(expected)) > 40  # not a saturated constant: the comparison has teeth


def test_no_pickle_or_zip_ships_and_every_shipped_file_is_summed():
    shipped = sorted(p.name for p in policies.SHIPPED_DIR.iterdir())
    assert not [n for n in shipped if n.endswith((".zip", ".pkl"))]
    assert set(policies.recorded_sums()) == {f"{n}.{ext}" for n in shipped_names() for ext in ("json", "pt")}


@pytest.mark.parametrize("victim", ["realistic-ppo.pt", "realistic-ppo.json"])
def test_an_altered_shipped_file_is_refused(tmp_path, monkeypatch, victim):
    folder = tmp_path / "policies"
    shutil.copytree(policies.SHIPPED_DIR, folder)
    monkeypatch.setattr(policies, "SHIPPED_DIR", folder)
    assert resolve_policy("shipped:realistic-ppo").record is not None  # the copy itself is fine
    data = bytearray((folder / victim).read_bytes())
    data[len(data) // 2] ^= 0x01
    (folder / victim).write_bytes(bytes(data))
    with pytest.raises(ConfigError, match="does not match its SHA-256"):
        load_policy("shipped:realistic-ppo")


@pytest.mark.parametrize("algo", ["ppo", "sac", "dqn"])
def test_converter_reproduces_sb3_actions(tmp_path, algo):
    model, venv = small_model(algo)
    rng = np.random.default_rng(1)
    shape = venv.observation_space.shape
    venv.obs_rms.mean = rng.normal(0.0, 2.0, shape)
    venv.obs_rms.var = rng.uniform(0.1, 5.0, shape)
    model.save(tmp_path / "model.zip")
    venv.save(tmp_path / "vecnormalize.pkl")
    meta = {"algo": algo, "env_id": "maxaccel/HighwayFast-v0", "config": {"env_kwargs": {}}}
    (tmp_path / "run.json").write_text(json.dumps(meta))
    convert_sb3_policy(tmp_path / "model.zip", tmp_path / "run.json", tmp_path / "vecnormalize.pkl",
                       tmp_path / "policy.pt", allow_pickle=True)
    (tmp_path / "model.zip").unlink()
    (tmp_path / "vecnormalize.pkl").unlink()
    safe = load_policy(str(tmp_path))
    obs = rng.normal(0.0, 3.0, (300, *shape)).astype(np.float32)
    expected = [model.predict(venv.normalize_obs(o), deterministic=True)[0] for o in obs]
    assert [np.asarray(safe(o)).tolist() for o in obs] == [np.asarray(a).tolist() for a in expected]


def test_normalization_statistics_round_trip_exactly():
    _, venv = small_model("ppo", seed=3)
    venv.obs_rms.mean = np.array([0.1, 1 / 3, -2e-7, 12345.678])
    stats = NormalizationStats.from_vec_normalize(venv, "normalize")
    again = NormalizationStats.from_json(json.loads(json.dumps(stats.to_json())), "normalize")
    assert again.obs_mean is not None and np.array_equal(again.obs_mean, venv.obs_rms.mean)
    obs = np.array([0.5, -1.0, 3.0, 2.0], dtype=np.float32)
    assert np.array_equal(again.normalize(obs), venv.normalize_obs(obs))


@pytest.mark.parametrize("algo", ["ppo", "sac", "dqn"])
def test_checkpoint_restores_weights_optimizers_statistics_buffer_and_counters(tmp_path, algo):
    model, _ = small_model(algo, steps=64)
    found = write_checkpoint(model, tmp_path)
    fresh, _ = small_model(algo, seed=9)
    assert restore_checkpoint(fresh, read_checkpoint(found)) == 64
    for name, state in model.get_parameters().items():
        again = fresh.get_parameters()[name]
        assert torch.equal(torch.cat([t.flatten().float() for t in _tensors(state)]),
                           torch.cat([t.flatten().float() for t in _tensors(again)])), name
    assert (fresh.num_timesteps, fresh._n_updates, fresh._episode_num) == (64, model._n_updates, model._episode_num)
    a, b = model.get_vec_normalize_env(), fresh.get_vec_normalize_env()
    assert np.array_equal(a.obs_rms.mean, b.obs_rms.mean) and a.ret_rms.var == b.ret_rms.var
    if algo != "ppo":
        assert fresh.replay_buffer.pos == model.replay_buffer.pos == 64
        assert np.array_equal(fresh.replay_buffer.observations, model.replay_buffer.observations)
        assert np.array_equal(fresh.replay_buffer.rewards, model.replay_buffer.rewards)
    if algo == "sac":
        assert torch.equal(fresh.log_ent_coef, model.log_ent_coef)


def _tensors(state):
    """Every tensor of a (nested) state dict, in order."""
    if isinstance(state, torch.Tensor):
        return [state]
    if isinstance(state, dict):
        return [t for v in state.values() for t in _tensors(v)]
    if isinstance(state, list | tuple):
        return [t for v in state for t in _tensors(v)]
    return []


def test_checkpoint_of_another_buffer_size_is_refused(tmp_path):
    model, _ = small_model("dqn", steps=64)
    found = write_checkpoint(model, tmp_path)
    cls, env_id, kwargs = SMALL["dqn"]
    smaller = cls("MlpPolicy", VecNormalize(make_vec_env(env_id, n_envs=1)), device="cpu",
                  policy_kwargs={"net_arch": [16, 16], "activation_fn": torch.nn.Tanh}, **{**kwargs, "buffer_size": 32})
    with pytest.raises(ConfigError, match="buffer"):
        restore_checkpoint(smaller, read_checkpoint(found))


def _run_folder(tmp_path: Path) -> Path:
    """A safe run folder holding a copy of shipped:realistic-ppo."""
    run = tmp_path / "run"
    run.mkdir()
    meta = json.loads((policies.SHIPPED_DIR / "realistic-ppo.json").read_text())
    meta["policy"]["weights"] = "policy.pt"
    (run / "run.json").write_text(json.dumps(meta))
    shutil.copyfile(policies.SHIPPED_DIR / "realistic-ppo.pt", run / "policy.pt")
    return run


@pytest.mark.parametrize(("change", "match"), [
    (lambda rec: rec.update(weights_sha256="0" * 64), "does not match the SHA-256"),
    (lambda rec: rec.update(weights="../../etc/passwd"), "file name"),
    (lambda rec: rec.update(format="maxaccel-policy/0"), "format"),
    (lambda rec: rec["policy_kwargs"].update(net_arch=[64, 65]), "does not fit"),
    (lambda rec: rec["policy_kwargs"].update(net_arch=[10**6]), "net_arch"),
    (lambda rec: rec["observation_space"].update(shape=[10**9]), "shape"),
    (lambda rec: rec["normalization"].update(obs_var=[-1.0] * 75), "obs_var"),
    (lambda rec: rec.update(algo="a2c"), "algo"),
])
def test_a_damaged_record_is_one_config_error(tmp_path, change, match):
    run = _run_folder(tmp_path)
    meta = json.loads((run / "run.json").read_text())
    change(meta["policy"])
    (run / "run.json").write_text(json.dumps(meta))
    with pytest.raises(ConfigError, match=match):
        load_policy(str(run))


@pytest.mark.parametrize("content", [b"", b"\x00" * 100, b"PK\x03\x04garbage", None])
def test_a_weights_file_that_is_no_torch_file_is_one_config_error(tmp_path, content):
    from agents.safe_format import sha256_file

    run = _run_folder(tmp_path)
    weights = run / "policy.pt"
    weights.write_bytes(weights.read_bytes()[:5000] if content is None else content)  # None: truncated
    meta = json.loads((run / "run.json").read_text())
    meta["policy"]["weights_sha256"] = sha256_file(weights)  # an attacker rewrites the record too
    (run / "run.json").write_text(json.dumps(meta))
    with pytest.raises(ConfigError, match="not a readable weights file"):
        load_policy(str(run))


def test_written_record_round_trips(tmp_path):
    model, venv = small_model("sac")
    stats = NormalizationStats.from_vec_normalize(venv, "normalize")
    record = write_policy(model, tmp_path / "policy.pt", stats, "policy")
    again = PolicyRecord.from_json(json.loads(json.dumps(record.to_json())), "policy")
    assert again.to_json() == record.to_json() and again.policy_kwargs["activation_fn"] == "tanh"


def test_ship_policy_copies_a_safe_run_and_records_its_sums(tmp_path, monkeypatch):
    folder = tmp_path / "policies"
    shutil.copytree(policies.SHIPPED_DIR, folder)
    monkeypatch.setattr(policies, "SHIPPED_DIR", folder)
    run = _run_folder(tmp_path)
    files = policies.ship_policy(run, "copy-ppo")
    assert files.record is not None and files.record.weights == "copy-ppo.pt"
    assert {"copy-ppo.json", "copy-ppo.pt", "realistic-ppo.pt"} <= set(policies.recorded_sums())
    assert load_policy("shipped:copy-ppo").files.meta["shipped_from"] == str(run)
    with pytest.raises(ConfigError, match="name"):
        policies.ship_policy(run, "../escape")
    meta = json.loads((run / "run.json").read_text())
    for version in ("5a146ca-dirty", "unknown", "5a146ca-DIRTY", " 5a146ca", "garbage value", None, 0, ["x"]):
        (run / "run.json").write_text(json.dumps({**meta, "code_version": version}))
        with pytest.raises(ConfigError, match="code_version.*clean"):
            policies.ship_policy(run, "dirty-ppo")


def test_checkpoint_of_another_algorithm_env_or_normalization_is_refused_before_resuming(tmp_path):
    from agents.checkpoints import check_fits

    model, venv = small_model("ppo", steps=32)
    checkpoint = read_checkpoint(write_checkpoint(model, tmp_path))
    spaces = (venv.observation_space, venv.action_space)
    check_fits(checkpoint, "ppo", *spaces, (True, True))  # the config it was written with
    for algo, obs_space, normalize in (("dqn", spaces[0], (True, True)), ("ppo", spaces[0], (True, False)),
                                       ("ppo", small_model("sac")[1].observation_space, (True, True))):
        with pytest.raises(ConfigError, match="start a new run"):
            check_fits(checkpoint, algo, obs_space, spaces[1], normalize)


def test_variance_floor_raises_only_variances_below_it_and_spares_runs_trained_with_it():
    from envs.departure.observation import OBS_VARIANCE_FLOOR

    def stats(epsilon: float) -> NormalizationStats:
        return NormalizationStats(True, False, 10.0, 10.0, epsilon, 0.99, np.zeros(3), np.array([5e-10, 0.01, 2.0]),
                                  100.0, 0.0, 1.0, 100.0)

    floored = stats(1e-8).with_variance_floor(OBS_VARIANCE_FLOOR)
    np.testing.assert_allclose(floored.obs_var + floored.epsilon, [OBS_VARIANCE_FLOOR, OBS_VARIANCE_FLOOR, 2.0 + 1e-8])
    assert floored.obs_var[2] == 2.0
    assert float(np.abs(floored.normalize(np.ones(3, dtype=np.float32))).max()) == pytest.approx(5.0)  # not the clip
    trained = stats(OBS_VARIANCE_FLOOR)  # maxaccel train: epsilon = the floor
    assert trained.with_variance_floor(OBS_VARIANCE_FLOOR) is trained
