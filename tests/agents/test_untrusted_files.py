"""A model folder runs no code: tampered SB3 zips, pickles and weights files are refused without
``--allow-pickle`` and their payload never runs; with the opt-in a trusted legacy folder loads and warns once."""

from __future__ import annotations

import base64
import json
import pickle
import shutil
import warnings
import zipfile
from pathlib import Path

import pytest
import torch
import yaml

from agents import legacy, policies
from agents.cli import main
from agents.safe_format import sha256_file


class Payload:
    """Unpickling this creates ``marker``: any code of the attacker's choice would run the same way."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (exec, (f"open({str(self.marker)!r}, 'w').close()",))


def sb3_zip(path: Path, marker: Path | None) -> None:
    """A real SB3 model zip; with ``marker``, its observation space is replaced by a cloudpickled payload."""
    from stable_baselines3 import PPO

    from agents.evaluate import make_env

    PPO("MlpPolicy", make_env("maxaccel/HighwayFast-v0", {}), n_steps=32, batch_size=32, device="cpu").save(path)
    if marker is None:
        return
    with zipfile.ZipFile(path) as z:
        members = {n: z.read(n) for n in z.namelist()}
    data = json.loads(members["data"])
    data["observation_space"][":serialized:"] = base64.b64encode(pickle.dumps(Payload(marker))).decode()
    members["data"] = json.dumps(data).encode()
    with zipfile.ZipFile(path, "w") as z:
        for name, blob in members.items():
            z.writestr(name, blob)


def legacy_run(folder: Path, marker: Path | None) -> Path:
    """A run folder of an older maxaccel: run.json without a policy record, model.zip, vecnormalize.pkl."""
    folder.mkdir(parents=True)
    meta = {"algo": "ppo", "env_id": "maxaccel/HighwayFast-v0",
            "config": {"env_kwargs": {"config": {"duration": 3}}}}
    (folder / "run.json").write_text(json.dumps(meta))
    sb3_zip(folder / "model.zip", marker)
    if marker is not None:
        (folder / "vecnormalize.pkl").write_bytes(pickle.dumps(Payload(marker)))
    return folder


def one_line(text: str) -> str:
    lines = text.strip().splitlines()
    assert len(lines) == 1, text
    return lines[0]


@pytest.fixture
def fresh_warning(monkeypatch):
    monkeypatch.setattr(legacy, "_warned", False)


def test_tampered_legacy_folder_is_refused_and_runs_nothing(tmp_path, capsys):
    marker = tmp_path / "pwned"
    run = legacy_run(tmp_path / "run", marker)
    for model in (run, run / "model.zip"):
        assert main(["evaluate", "--model", str(model), "--episodes", "1"]) == 2
        line = one_line(capsys.readouterr().err)
        assert "--allow-pickle" in line and "can run code" in line and "Traceback" not in line
    assert not marker.exists()
    with pytest.raises(Exception, match="can run code"):
        policies.load_policy(str(run))  # the Python API refuses the same way (allow_pickle=False)
    assert not marker.exists()


def test_the_payload_would_run_with_the_opt_in(tmp_path):
    """The payload is real: opting in runs it (which is why the opt-in exists)."""
    marker = tmp_path / "pwned"
    (tmp_path / "vecnormalize.pkl").write_bytes(pickle.dumps(Payload(marker)))
    with pytest.raises(Exception, match="VecNormalize"):
        legacy.load_sb3_normalization(tmp_path / "vecnormalize.pkl", allow_pickle=True)
    assert marker.exists()


def test_safe_folder_ignores_tampered_pickles_beside_it(tmp_path, capsys):
    marker = tmp_path / "pwned"
    run = tmp_path / "run"
    run.mkdir()
    meta = json.loads((policies.SHIPPED_DIR / "realistic-ppo.json").read_text())
    meta["policy"]["weights"] = "policy.pt"
    (run / "run.json").write_text(json.dumps(meta))
    shutil.copyfile(policies.SHIPPED_DIR / "realistic-ppo.pt", run / "policy.pt")
    (run / "vecnormalize.pkl").write_bytes(pickle.dumps(Payload(marker)))
    sb3_zip(run / "model.zip", marker)
    assert main(["evaluate", "--model", str(run), "--episodes", "1", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["episodes"] == 1
    assert not marker.exists()
    assert main(["evaluate", "--model", str(run / "model.zip"), "--episodes", "1"]) == 2
    assert f"give the run folder {run}" in one_line(capsys.readouterr().err)
    assert not marker.exists()


def test_weights_file_with_a_pickled_payload_is_refused_even_with_matching_sha(tmp_path, capsys):
    marker = tmp_path / "pwned"
    run = tmp_path / "run"
    run.mkdir()
    meta = json.loads((policies.SHIPPED_DIR / "realistic-ppo.json").read_text())
    torch.save({"policy": Payload(marker)}, run / "policy.pt")  # a torch file whose pickle runs code
    meta["policy"].update(weights="policy.pt", weights_sha256=sha256_file(run / "policy.pt"))
    (run / "run.json").write_text(json.dumps(meta))
    assert main(["evaluate", "--model", str(run), "--episodes", "1", "--allow-pickle"]) == 2
    assert "not a readable weights file" in one_line(capsys.readouterr().err)
    assert not marker.exists()


def test_damaged_zip_with_the_opt_in_is_one_line(tmp_path, capsys, fresh_warning):
    run = legacy_run(tmp_path / "run", None)
    blob = (run / "model.zip").read_bytes()
    for content in (blob[: len(blob) // 2], b"PK\x05\x06" + bytes(18), bytes(range(256)) * 4):
        (run / "model.zip").write_bytes(content)
        assert main(["evaluate", "--model", str(run), "--episodes", "1", "--allow-pickle"]) == 2
        err = capsys.readouterr().err
        assert "not a loadable stable-baselines3 model" in err and "Traceback" not in err


def test_trusted_legacy_folder_loads_with_the_opt_in_and_warns_once(tmp_path, capsys, fresh_warning):
    run = legacy_run(tmp_path / "run", None)
    (run / "vecnormalize.pkl").write_bytes(pickle.dumps(None))  # a second pickle, loaded too (and refused)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert main(["evaluate", "--model", str(run), "--episodes", "1", "--allow-pickle"]) == 2
        assert "does not hold VecNormalize statistics" in one_line(capsys.readouterr().err)
        assert not caught  # a refused load is the error line alone
        (run / "vecnormalize.pkl").unlink()
        for _ in range(2):
            assert main(["evaluate", "--model", str(run), "--episodes", "1", "--json", "--allow-pickle"]) == 0
            assert json.loads(capsys.readouterr().out)["episodes"] == 1
    assert [w.category for w in caught if issubclass(w.category, legacy.PickleWarning)] == [legacy.PickleWarning]


def test_resume_from_a_tampered_sb3_checkpoint_is_refused_and_runs_nothing(tmp_path, capsys):
    marker = tmp_path / "pwned"
    cfg = tmp_path / "tiny.yaml"
    cfg.write_text(yaml.safe_dump({"env_id": "maxaccel/HighwayFast-v0", "total_timesteps": 64, "n_envs": 1,
                                   "vec_env": "dummy", "hyperparams": {"n_steps": 32, "batch_size": 32}}))
    ckpt = tmp_path / "runs" / "tiny" / "seed_0" / "checkpoints"
    ckpt.mkdir(parents=True)
    sb3_zip(ckpt / "ppo_32_steps.zip", marker)
    (ckpt / "ppo_replay_buffer_32_steps.pkl").write_bytes(pickle.dumps(Payload(marker)))
    before = sorted(p.name for p in tmp_path.rglob("*"))
    assert main(["train", "--config", str(cfg), "--runs-dir", str(tmp_path / "runs"), "--resume",
                 "--no-progress"]) == 2
    assert "--allow-pickle" in one_line(capsys.readouterr().err)
    assert not marker.exists() and sorted(p.name for p in tmp_path.rglob("*")) == before
