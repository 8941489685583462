"""agents.evaluate's safety and efficiency metrics (issue 15 item 3) and agents.stats.quantile_interval."""

from __future__ import annotations

import math

import numpy as np
import pytest

from agents.evaluate import EpisodeResult, _episode_result, evaluate_policy, format_markdown, format_table, summarize
from agents.stats import quantile_interval


def result(seed=0, *, success=True, crashed=False, decel=0.0, pet=2.0, committed=True, short=False,
           safe=None) -> EpisodeResult:
    """A synthetic episode (safe success as the env defines it unless ``safe`` says otherwise)."""
    safe = (success and not crashed and decel <= 3.4) if safe is None else safe
    return EpisodeResult(seed=seed, success=success, crashed=crashed, red_light_violation=False, truncated=False,
                         time_to_clear_s=5.0 if success else math.nan, max_decel_imposed_mps2=decel, jerk_rms=1.0,
                         steps=10, steps_at_bound=2, episode_return=1.0, safe_success=safe,
                         hard_braking_events=float(decel > 3.4), severe_braking_events=float(decel >= 6.0),
                         pet_s=pet, committed=committed, short_lag_accepted=short)


def test_safety_and_efficiency_rates_with_their_denominators():
    results = ([result(i, decel=2.0) for i in range(6)]
               + [result(6, decel=3.4), result(7, decel=4.0, short=True), result(8, decel=6.0, pet=0.3),
                  result(9, success=False, crashed=True, decel=8.0, pet=0.0, short=True),
                  result(10, success=False, committed=False, pet=math.nan)])
    s = summarize(results)
    assert s["episodes"] == 11
    assert s["collision_rate"] == pytest.approx(1 / 11)
    assert s["hard_braking_rate"] == pytest.approx(3 / 11)  # 3.4 itself is not hard (strictly above)
    assert s["severe_braking_rate"] == pytest.approx(2 / 11)  # 6.0 is severe (at or above)
    assert s["safe_success_rate"] == pytest.approx(7 / 11) and s["success_rate"] == pytest.approx(9 / 11)
    assert s["committed_episodes"] == 10 and s["short_lag_rate"] == pytest.approx(2 / 10)
    assert s["pet_episodes"] == 10
    assert s["pet_p5_s"] == pytest.approx(np.percentile([2.0] * 7 + [2.0, 0.3, 0.0], 5))
    for name in ("collision", "hard_braking", "severe_braking", "short_lag", "safe_success", "success"):
        low, high = s[f"{name}_ci95"]
        assert low <= s[f"{name}_rate"] <= high


def test_a_highway_env_info_gives_missing_safety_values_not_zeros():
    info = {"is_success": True, "crashed": False}  # what a highway-env episode reports
    r = _episode_result(3, info, False, 5, 0, 1.0)
    assert r.safe_success is None and r.committed is None and math.isnan(r.pet_s)
    s = summarize([r, r])
    for key in ("safe_success_rate", "hard_braking_rate", "short_lag_rate", "pet_p5_s", "max_decel_imposed_mps2"):
        assert math.isnan(s[key]), key
    assert s["success_rate"] == 1.0 and s["committed_episodes"] == 0


def test_inf_pet_of_the_env_is_missing_per_episode():
    info = {"is_success": True, "pet_s": math.inf, "safe_success": True, "committed": True,
            "short_lag_accepted": False, "max_decel_imposed_mps2": 0.0}
    assert math.isnan(_episode_result(0, info, False, 1, 0, 0.0).pet_s)
    assert _episode_result(0, {**info, "pet_s": 0.4}, False, 1, 0, 0.0).pet_s == 0.4


def test_quantile_interval_covers_the_true_quantile():
    rng = np.random.default_rng(7)
    true_p5 = -math.log(0.95)  # 5th percentile of Exp(1)
    hits = 0
    for _ in range(400):
        ci = quantile_interval(rng.exponential(size=200).tolist(), 0.05)
        assert ci.low <= ci.estimate <= ci.high and ci.n == 200
        hits += ci.low <= true_p5 <= ci.high
    assert hits / 400 >= 0.93  # nominal >= 95 % (conservative order statistics); 400 trials: SE 1.1 %
    empty = quantile_interval([math.nan, math.inf], 0.05)
    assert empty.n == 0 and math.isnan(empty.estimate)


def test_table_and_markdown_report_safety_apart_from_efficiency():
    s = summarize([result(0, decel=5.0), result(1)])
    table = format_table(s)
    assert table.index("-- efficiency") < table.index("safe success rate") < table.index("time to clear")
    assert table.index("time to clear") < table.index("-- safety") < table.index("PET p5") < table.index("-- comfort")
    assert "hard braking > 3.4 m/s² [%, 95 % CI]       50.0 [" in table
    md = format_markdown([{**s, "name": "x"}], (("policy", "name"),)).splitlines()
    assert len(md) == 3 and md[0].count("|") == md[1].count("|") == md[2].count("|")
    assert md[0].index("**efficiency**") < md[0].index("**safety**")


def test_evaluate_policy_reports_the_safety_metrics_of_the_departure_env():
    s = evaluate_policy("baseline:full_throttle", seeds=[0], episodes=12, per_episode=True)
    per = s["per_episode"]
    assert s["hard_braking_rate"] == pytest.approx(np.mean([e["max_decel_imposed_mps2"] > 3.4 for e in per]))
    assert s["safe_success_rate"] <= s["success_rate"]
    assert s["pet_episodes"] == sum(e["pet_s"] is not None and not math.isnan(e["pet_s"]) for e in per)
    assert s["hard_braking_rate"] > 0.0  # full throttle forces braking: the metric is exercised


def test_a_quantile_interval_the_sample_cannot_bound_is_missing_on_that_side():
    import math

    from agents.stats import quantile_interval

    small = quantile_interval(list(range(20)), 0.05)
    assert math.isnan(small.low) and small.high <= 19
    large = quantile_interval(list(range(200)), 0.05)
    assert 0 <= large.low <= large.estimate <= large.high
