"""The splits experiment's mechanism diagnostics, the two the design names (docs/results/departure_splits_design.md).

Usage (after ``maxaccel experiment --config configs/experiments/departure_splits.yaml --stage report``)::

    .venv/bin/python bench/diag_departure_mechanism.py [--episodes docs/results/departure_splits_per_episode.csv.gz]
        [--plot docs/results/departure_splits_mechanism.png]

1. **Accepted lags against the ego's own clearing time.** Per condition, evaluation limits and training mode:
   the share of commitments on a lag shorter than the ego's own full-throttle clearing time
   (``short_lag_rate``) and the median ``lag_margin_s`` (accepted lag minus that clearing time, the smallest over
   the lanes), pooled over the seeds × episodes; with the mean per-seed share's range. If realistic limits make
   a policy safer because it stops accepting lags its vehicle cannot use, the stock-trained policy's short-lag
   share must rise from stock to realistic evaluation (its clearing time grows, its acceptance does not follow),
   and the realistic-trained policy's must stay lower there.
2. **Time to clear against the vehicle's acceleration.** On the loaded-V3 conditions, each policy's time to clear
   (successful episodes) next to the full-throttle baseline's on the same episodes (the physics minimum under
   those limits): the difference is time spent waiting for a gap. Under stock limits a 40 t truck clears as fast
   as a car; under realistic limits it cannot.

Prints both as Markdown tables; the figure shows the lag-margin distributions and the clearing times.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

#: the training labels of the experiment and the baseline of diagnostic 2
MODES = ("stock", "realistic")
FULL_THROTTLE = "baseline-full_throttle"


def lag_table(df: pd.DataFrame) -> pd.DataFrame:
    """Per (condition, eval limits, policy): committed episodes, short-lag share [%], its range over the training
    seeds [%], median lag margin [s]."""
    rows = []
    trained = df[df["policy"].isin(MODES)]
    for (cond, lim, policy), g in trained.groupby(["condition", "eval_limits", "policy"], sort=False):
        committed = g.dropna(subset=["short_lag_rate"])
        per_seed = 100 * committed.groupby("train_seed")["short_lag_rate"].mean()
        rows.append({"condition": cond, "eval limits": lim, "trained": policy, "commits": len(committed),
                     "short lag [%]": 100 * committed["short_lag_rate"].mean(),
                     "seed range [%]": f"{per_seed.min():.1f}–{per_seed.max():.1f}",
                     "median margin [s]": committed["lag_margin_s"].median()})
    return pd.DataFrame(rows)


def clear_table(df: pd.DataFrame) -> pd.DataFrame:
    """Per loaded-V3 condition and eval limits: median time to clear [s] of each policy and of full throttle on the
    same episodes, and the policies' median excess over it."""
    rows = []
    v3 = df[df["condition"].str.contains("v3")]
    for (cond, lim), g in v3.groupby(["condition", "eval_limits"], sort=False):
        full = g[g["policy"] == FULL_THROTTLE].set_index("episode_seed")["time_to_clear_s"]
        row = {"condition": cond, "eval limits": lim, "full throttle [s]": full.median()}
        for mode in MODES:
            mine = g[g["policy"] == mode]
            excess = mine["time_to_clear_s"].to_numpy() - full.reindex(mine["episode_seed"]).to_numpy()
            row[f"{mode}-trained [s]"] = mine["time_to_clear_s"].median()
            row[f"{mode} − full throttle [s]"] = float(np.nanmedian(excess))
        rows.append(row)
    return pd.DataFrame(rows)


def markdown(table: pd.DataFrame) -> str:
    """``table`` as a Markdown table, numbers with two decimals."""
    def cell(v: object) -> str:
        return f"{v:.2f}" if isinstance(v, float) else str(v)

    lines = ["| " + " | ".join(table.columns) + " |", "|" + "---|" * len(table.columns)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in table.itertuples(index=False)]
    return "\n".join(lines)


def plot(df: pd.DataFrame, clear: pd.DataFrame, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(15, 4))
    for ax, lim in zip(axes[:2], ("stock", "realistic"), strict=True):
        g = df[(df["condition"] == "hard") & (df["eval_limits"] == lim)]
        for mode, color in zip(MODES, ("tab:orange", "tab:blue"), strict=True):
            m = np.sort(g[g["policy"] == mode]["lag_margin_s"].dropna().to_numpy())
            if m.size:
                ax.plot(m, np.arange(1, m.size + 1) / m.size, color=color, label=f"{mode}-trained (n={m.size})")
        ax.axvline(0.0, color="k", lw=0.8)
        ax.set_xlim(-4, 12)
        ax.set_xlabel("accepted lag − own full-throttle clearing time [s]")
        ax.set_ylabel("share of commitments (ECDF)")
        ax.set_title(f"hard split, {lim} evaluation limits")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    ax = axes[2]
    labels = [f"{c.replace('hard_', '').replace('_loaded_v3', ' V3')}\n{lim}" for c, lim in
              zip(clear["condition"], clear["eval limits"], strict=True)]
    x = np.arange(len(clear))
    for k, (col, color) in enumerate((("full throttle [s]", "grey"), ("stock-trained [s]", "tab:orange"),
                                      ("realistic-trained [s]", "tab:blue"))):
        ax.bar(x + (k - 1) * 0.27, clear[col], 0.27, color=color, label=col.replace(" [s]", ""))
    ax.set_xticks(x, labels, fontsize=8)
    ax.set_ylabel("median time to clear [s]")
    ax.set_title("loaded V3 (24 925 kg): time to clear")
    ax.legend(fontsize=8)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=Path, default=Path("docs/results/departure_splits_per_episode.csv.gz"))
    parser.add_argument("--plot", type=Path, default=Path("docs/results/departure_splits_mechanism.png"))
    args = parser.parse_args()
    if not args.episodes.is_file():
        print(f"{args.episodes}: not found; run the experiment's report stage first", file=sys.stderr)
        return 2
    df = pd.read_csv(args.episodes)
    missing = {"short_lag_rate", "lag_margin_s", "time_to_clear_s"} - set(df.columns)
    if missing:
        print(f"{args.episodes}: no column {sorted(missing)[0]} (written by an older report)", file=sys.stderr)
        return 2
    lags, clear = lag_table(df), clear_table(df)
    print("## 1. Accepted lags against the ego's own clearing time\n")
    print(markdown(lags))
    print("\n## 2. Loaded V3: time to clear against full throttle (median, successful episodes)\n")
    print(markdown(clear))
    plot(df, clear, args.plot)
    print(f"\nwrote {args.plot}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
