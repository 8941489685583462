"""agents.stats: IQM, mean and probability of improvement over training seeds × episodes with rliable's
stratified bootstrap."""

import numpy as np
import pytest

from agents.stats import improvement_probability, relative_pct, score_matrix, seed_episode_intervals
from dynamics.errors import ConfigError

REPS = 300  # enough for these checks, fast; the report uses agents.stats.BOOTSTRAP_REPS


def _rates(p_per_seed, episodes, seed=0):
    """0/1 scores: one row per seed with success probability p."""
    rng = np.random.default_rng(seed)
    return (rng.random((len(p_per_seed), episodes)) < np.asarray(p_per_seed)[:, None]).astype(float)


def test_the_point_estimates_are_rliables_iqm_and_mean_and_lie_in_their_intervals():
    from rliable import metrics

    scores = np.random.default_rng(1).gamma(4.0, 2.0, size=(5, 60))
    e = seed_episode_intervals({"cell": scores}, reps=REPS)["cell"]
    assert e.iqm.estimate == pytest.approx(metrics.aggregate_iqm(scores))
    assert e.mean.estimate == pytest.approx(scores.mean())
    assert e.iqm.low <= e.iqm.estimate <= e.iqm.high and e.mean.low <= e.mean.estimate <= e.mean.high
    assert (e.runs, e.episodes, e.mean.n) == (5, 60, 300)


def test_the_interval_narrows_with_more_episodes():
    few = seed_episode_intervals({"c": _rates([0.9] * 5, 20)}, reps=REPS)["c"].mean
    many = seed_episode_intervals({"c": _rates([0.9] * 5, 500)}, reps=REPS)["c"].mean
    assert many.high - many.low < 0.5 * (few.high - few.low)


def test_the_interval_keeps_the_seed_to_seed_spread_that_more_episodes_cannot_remove():
    """Seeds that differ: the two-stage bootstrap's interval stays about as wide as the spread of the seed
    means needs, however many episodes each seed has."""
    spread = seed_episode_intervals({"c": _rates([0.75, 0.85, 0.9, 0.95, 0.99], 2000)}, reps=REPS)["c"].mean
    alike = seed_episode_intervals({"c": _rates([0.89] * 5, 2000)}, reps=REPS)["c"].mean
    assert spread.high - spread.low > 4 * (alike.high - alike.low)
    assert spread.high - spread.low > 0.05


def test_the_bootstrap_is_deterministic_with_its_seed_and_leaves_numpys_global_state_alone():
    scores = _rates([0.8, 0.9, 0.95], 50)
    np.random.seed(7)  # noqa: NPY002 (the legacy global state rliable draws from)
    before = np.random.get_state()[1].copy()  # noqa: NPY002
    a = seed_episode_intervals({"c": scores}, reps=REPS, seed=3)["c"]
    assert (np.random.get_state()[1] == before).all()  # noqa: NPY002
    np.random.seed(99)  # noqa: NPY002 (rliable draws from it: another global seed must not matter)
    b = seed_episode_intervals({"c": scores}, reps=REPS, seed=3)["c"]
    c = seed_episode_intervals({"c": scores}, reps=REPS, seed=4)["c"]
    assert a == b
    assert (c.mean.low, c.mean.high) != (a.mean.low, a.mean.high)
    pa = improvement_probability(scores, scores[::-1], reps=REPS, seed=3)
    assert pa == improvement_probability(scores, scores[::-1], reps=REPS, seed=3)


def test_undefined_scores_are_left_out_and_a_cell_without_any_is_nan():
    scores = np.array([[1.0, np.nan, 3.0], [np.nan, 5.0, np.nan]])
    out = seed_episode_intervals({"some": scores, "none": np.full((2, 3), np.nan), "one": [[2.0]]}, reps=REPS)
    assert out["some"].mean.estimate == pytest.approx(3.0) and out["some"].mean.n == 3
    assert np.isnan(out["none"].mean.estimate) and out["none"].mean.n == 0
    one = out["one"].iqm
    assert one.estimate == one.low == one.high == 2.0


def test_a_baseline_row_gets_an_interval_from_its_episodes():
    e = seed_episode_intervals({"rule": _rates([0.7], 200)}, reps=REPS)["rule"].mean
    assert e.low < e.estimate < e.high and e.high - e.low < 0.2


def test_probability_of_improvement_of_identical_and_dominating_cells():
    cell = _rates([0.6, 0.7, 0.8], 100)
    same = improvement_probability(cell, cell, reps=REPS)
    assert same.estimate == 0.5 and same.low < 0.5 < same.high
    better = improvement_probability(np.ones((3, 100)), np.zeros((3, 100)), reps=REPS)
    assert better.estimate == better.low == better.high == 1.0
    worse = improvement_probability(_rates([0.5] * 3, 100, seed=1), _rates([0.95] * 3, 100, seed=2), reps=REPS)
    assert worse.high < 0.5
    # 0/1 scores: 0.5 + (mean x − mean y) / 2
    x, y = _rates([0.9] * 3, 100, seed=3), _rates([0.7] * 3, 100, seed=4)
    assert improvement_probability(x, y, reps=REPS).estimate == pytest.approx(0.5 + (x.mean() - y.mean()) / 2)


@pytest.mark.parametrize(("scores", "problem"), [
    ([[1.0, 0.0], [1.0]], "ragged"), ([], "dimension"), ([[]], "empty"), (np.zeros((0, 5)), "empty"),
    ([1.0, 0.0], "dimension"), ([[1.0, np.inf]], "infinite"), ([["a", "b"]], "not numeric"),
])
def test_bad_score_matrices_are_one_clear_error_naming_the_cell(scores, problem):
    with pytest.raises(ConfigError) as err:
        seed_episode_intervals({"stock/flat": scores}, reps=REPS)
    assert err.value.field == "stock/flat" and problem in err.value.problem
    with pytest.raises(ConfigError):
        score_matrix(scores, "x")


def test_probability_of_improvement_needs_equal_shapes_without_undefined_scores():
    with pytest.raises(ConfigError, match="shape"):
        improvement_probability(np.ones((3, 10)), np.ones((2, 10)), reps=REPS)
    with pytest.raises(ConfigError, match="NaN"):
        improvement_probability(np.ones((2, 2)), [[1.0, np.nan], [0.0, 1.0]], reps=REPS)


def test_relative_percent_against_a_reference():
    assert relative_pct(0.9, 1.0) == pytest.approx(-10.0)
    assert relative_pct(1.0, 0.0) is None


@pytest.mark.slow
def test_the_two_stage_bootstrap_covers_the_mean_when_seeds_differ():
    """Simulated experiments of 5 seeds × 100 episodes: logit success = seed effect (normal, SD ``seed_sd``) +
    episode difficulty (normal, SD 1.5, the same episodes for every seed), mean 0.92 before the logistic. The
    estimand: the mean success over the seed population on these episodes. Coverage of the 95 % CIs of the
    mean by the two-stage bootstrap (agents.stats), rliable's default (seeds resampled within each episode)
    and a percentile bootstrap over the 5 per-seed means (Monte-Carlo error of a coverage: about ±0.03).
    Prints the table of docs/agents.md (Statistics)."""
    from rliable import library
    from scipy import stats
    from scipy.special import expit, logit

    rng = np.random.default_rng(0)
    trials, reps = 200, 500
    mean_only = lambda s: np.array([np.mean(s)])  # noqa: E731
    print("\nseed_sd  coverage: two-stage  rliable default  per-seed percentile   mean width")
    for seed_sd in (0.0, 0.5, 1.0):
        difficulty = rng.normal(0.0, 1.5, 100)
        population = rng.normal(logit(0.92), seed_sd, 20_000)
        truth = expit(population[:, None] + difficulty[None, :]).mean()
        hits, widths = np.zeros(3), np.zeros(3)
        for _ in range(trials):
            p = expit(rng.normal(logit(0.92), seed_sd, 5)[:, None] + difficulty[None, :])
            scores = (rng.random(p.shape) < p).astype(float)
            two = seed_episode_intervals({"c": scores}, reps=reps)["c"].mean
            np.random.seed(1)  # noqa: NPY002 (rliable's default layout, seeded as agents.stats does)
            _, default = library.get_interval_estimates({"c": scores}, mean_only, reps=reps)
            per_seed = stats.bootstrap((scores.mean(axis=1),), np.mean, n_resamples=reps, method="percentile",
                                       random_state=1).confidence_interval
            for k, (lo, hi) in enumerate([(two.low, two.high), tuple(default["c"][:, 0]),
                                          (per_seed.low, per_seed.high)]):
                hits[k] += lo <= truth <= hi
                widths[k] += hi - lo
        coverage = hits / trials
        print(f"{seed_sd:7.1f}  {coverage[0]:19.2f}  {coverage[1]:15.2f}  {coverage[2]:19.2f}   "
              + " / ".join(f"{w:.3f}" for w in widths / trials))
        assert coverage[0] >= 0.85  # below the nominal 95 % with 5 seeds: a bootstrap of 5 clusters is narrow
        if seed_sd >= 0.5:
            assert coverage[1] < coverage[0] - 0.1


def test_mean_difference_is_the_difference_of_defined_means_with_a_covering_interval():
    from agents.stats import mean_difference

    rng = np.random.default_rng(5)
    x = rng.normal(1.0, 1.0, (6, 300))
    y = rng.normal(0.0, 1.0, (6, 300))
    x[:, :20] = np.nan
    iv = mean_difference(x, y, reps=300)
    assert iv.estimate == pytest.approx(np.nanmean(x) - np.nanmean(y))
    assert iv.low < 1.0 < iv.high and iv.high - iv.low < 0.5 and iv.n == 6 * 280
    same = mean_difference(y, y, reps=100)
    assert same.estimate == 0.0 and same.low == 0.0 and same.high == 0.0
    shifted = mean_difference(y + 2.0, y, reps=100)
    assert shifted.estimate == pytest.approx(2.0) and shifted.low == pytest.approx(2.0)
    y_gaps = y.copy()
    y_gaps[:, -30:] = np.nan  # undefined in y only: x's scores there still count
    assert mean_difference(x, y_gaps, reps=50).estimate == pytest.approx(np.nanmean(x) - np.nanmean(y_gaps))
    with pytest.raises(ConfigError, match="shape"):
        mean_difference(x, y[:, :10])
