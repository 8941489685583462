"""The batched evaluation runner (agents.evaluate.run_episodes_batched) gives the episodes of the one-at-a-time
runner: exactly for an actor that acts row by row, and up to float32 rounding of the batched forward pass for a
trained policy (same outcomes)."""

from __future__ import annotations

import math
from dataclasses import asdict
from typing import Any

import numpy as np
import pytest

from agents.baselines import PhysicsAwarePolicy
from agents.evaluate import batchable, resolve_actor, run_episodes, run_episodes_batched
from dynamics.errors import ConfigError
from envs.departure.splits import SPLITS

ENV_ID = "maxaccel/IntersectionDeparture-v0"


class RowRule:
    """A stateless actor of observation rows: throttle from the first features (the same row gives the same
    action in any batch)."""

    batched = True

    def __init__(self, discrete: bool = False) -> None:
        self.discrete = discrete

    def __call__(self, obs: np.ndarray, info: Any = None) -> Any:
        rows = np.atleast_2d(obs)
        u = np.clip(0.9 - 1.7 * np.abs(rows[:, 3]) + 0.4 * rows[:, 1], -1.0, 1.0)
        if self.discrete:
            out = np.rint((u + 1.0) * 2.0).astype(np.int64)
        else:
            out = u.astype(np.float32).reshape(-1, 1)
        return out if np.ndim(obs) == 2 else out[0]


def _same(a: Any, b: Any) -> bool:
    da, db = asdict(a), asdict(b)
    return all(x == y or (isinstance(x, float) and math.isnan(x) and math.isnan(y)) for x, y in
               zip(da.values(), db.values(), strict=True))


@pytest.mark.parametrize("action_type", ["continuous", "discrete"])
def test_a_row_by_row_actor_gives_the_same_episodes_in_any_batch(action_type):
    kwargs = {"config": {"split": "standard", "acceleration_limits": "realistic", "action_type": action_type}}
    actor = RowRule(action_type == "discrete")
    one = run_episodes(actor, ENV_ID, kwargs, [SPLITS["standard"].eval_seeds.start], 30, batch=1)
    assert len({r.success for r in one}) == 2 or len({r.crashed for r in one}) == 2  # outcomes vary
    for batch in (7, 64):
        many = run_episodes(actor, ENV_ID, kwargs, [SPLITS["standard"].eval_seeds.start], 30, batch=batch)
        assert [r.seed for r in many] == [r.seed for r in one]
        assert all(_same(a, b) for a, b in zip(one, many, strict=True))
    assert sum(r.steps_at_bound for r in one) > 0  # the bound count is exercised


def test_a_trained_policy_gives_the_same_outcomes_batched():
    actor, env_id, kwargs = resolve_actor("shipped:realistic-ppo", None,
                                          {"config": {"split": "hard", "acceleration_limits": "realistic"}})
    assert batchable(actor, env_id)
    seeds = [SPLITS["hard"].eval_seeds.start]
    one = run_episodes(actor, env_id, kwargs, seeds, 40, batch=1)
    many = run_episodes(actor, env_id, kwargs, seeds, 40)
    for a, b in zip(one, many, strict=True):
        for key in ("seed", "success", "crashed", "safe_success", "steps", "committed", "short_lag_accepted",
                    "hard_braking_events", "truncated"):
            assert getattr(a, key) == getattr(b, key), key
        assert b.episode_return == pytest.approx(a.episode_return, rel=1e-4, abs=1e-4)


def test_stateful_actors_and_other_envs_run_one_at_a_time():
    assert not batchable(PhysicsAwarePolicy(), ENV_ID)
    assert not batchable(RowRule(), "maxaccel/Intersection-v0")
    with pytest.raises(ConfigError, match="batch"):
        run_episodes_batched(PhysicsAwarePolicy(), ENV_ID, {}, [1, 2], batch=2)


def test_the_lag_margin_is_negative_exactly_where_a_short_lag_was_accepted():
    kwargs = {"config": {"split": "hard", "acceleration_limits": "realistic"}}
    results = run_episodes(RowRule(), ENV_ID, kwargs, [SPLITS["hard"].eval_seeds.start], 60, batch=16)
    committed = [r for r in results if r.committed and not math.isnan(r.lag_margin_s)]
    assert len(committed) > 20
    assert all(r.short_lag_accepted == (r.lag_margin_s < 0) for r in committed)
    assert all(math.isnan(r.lag_margin_s) for r in results if not r.committed)


@pytest.mark.parametrize("batch", [0, -3, True, 1.5, "64"])
def test_a_bad_batch_or_episode_count_is_one_line(batch):
    with pytest.raises(ConfigError, match="batch"):
        run_episodes(RowRule(), ENV_ID, {}, [SPLITS["easy"].eval_seeds.start], 2, batch=batch)
    with pytest.raises(ConfigError, match="episodes"):
        run_episodes(RowRule(), ENV_ID, {}, [SPLITS["easy"].eval_seeds.start], -2)
