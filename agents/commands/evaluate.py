"""``maxaccel evaluate``: success, collisions, time to clear, imposed deceleration, jerk, bound share.

The summary is :func:`agents.evaluate.evaluate_policy`; the metrics are defined in :mod:`agents.evaluate`.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

HELP = "evaluate a trained or shipped policy, or a baseline, on seeded episodes (table, or JSON with --json)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--model", required=True, help="shipped:NAME, a run folder, a model .zip or baseline:NAME")
    parser.add_argument("--env-config", type=Path, default=None,
                        help="YAML with env_kwargs (and optionally env_id); default: the policy's training ones "
                        "(a baseline's: the departure env's defaults)")
    parser.add_argument("--episodes", type=int, default=100, help="episodes per evaluation seed")
    parser.add_argument("--seeds", type=int, nargs="+", default=[1000], help="evaluation seeds (s → s, s+1, …)")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    parser.add_argument("--per-episode", action="store_true", help="include every episode in the JSON")


def read_env_config(path: Path) -> tuple[str | None, dict[str, Any]]:
    """``env_id`` and ``env_kwargs`` from an env-config YAML (a bare ``config:`` mapping works too)."""
    import yaml

    from dynamics.errors import ConfigError

    if not path.is_file():
        raise ConfigError("--env-config", f"no such file {str(path)!r}")
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError:
        raise ConfigError(str(path), "invalid YAML") from None
    if not isinstance(data, dict):
        raise ConfigError(str(path), "must be a YAML mapping")
    unknown = set(data) - {"env_id", "env_kwargs", "config"}
    if unknown:
        raise ConfigError(f"{path}: {sorted(unknown)[0]}", "unknown key; allowed: env_id, env_kwargs, config")
    kwargs = dict(data.get("env_kwargs") or {})
    if "config" in data:
        kwargs["config"] = data["config"]
    return data.get("env_id"), kwargs


def run(args: argparse.Namespace) -> int:
    from agents.evaluate import evaluate_policy, format_table, to_json
    from dynamics.errors import ConfigError

    if args.episodes < 1:
        raise ConfigError("--episodes", "must be positive")
    env_id, kwargs = (None, None) if args.env_config is None else read_env_config(args.env_config)
    summary = evaluate_policy(args.model, env_id, kwargs, seeds=args.seeds, episodes=args.episodes,
                              progress=not args.json, per_episode=args.per_episode)
    if args.json:
        print(to_json(summary))
    else:
        print(f"policy {args.model} on {summary['env_id']}, seeds {args.seeds} × {args.episodes} episodes")
        print(format_table(summary))
    return 0
