"""Short GIFs of the maxaccel envs for the README: ``docs/figures/intersection.gif``,
``docs/figures/highway_fast.gif`` and ``docs/figures/departure.gif``.

Each is one seeded episode under realistic limits with a loaded truck as the ego. The highway-env family: a fixed
action (FASTER: the ego asks for all the acceleration its controller may, and gets what a_max(v, grade, load)
allows), drawn by highway-env's renderer at every simulation frame (highway-env's ``set_record_video_wrapper``
hook). The departure env: a gap-acceptance rule (brake until every lane it crosses has a visible lag above the
ego's clearing time + 1 s, then full throttle), at a policy frequency equal to the simulation frequency so that
every frame is rendered (:mod:`envs.departure.render`). Every ``--every``-th frame kept and scaled by ``--scale``.
Headless: rendering is offscreen (``rgb_array``), so ``SDL_VIDEODRIVER=dummy`` works. Run from the repository
root::

    SDL_VIDEODRIVER=dummy .venv/bin/python docs/figures/make_gifs.py
"""

from __future__ import annotations

import argparse
import functools
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import envs  # noqa: F401  (registers the maxaccel ids)

OUT = Path(__file__).resolve().parent
#: the departure GIF: config (every frame a policy step), seed, and the gap-acceptance margin [s] — a seed whose
#: episode has a gap within 10 s at 600 veh/h
DEPARTURE_SCENE: tuple[dict[str, Any], int, float] = (
    {"ego_category": "V3", "ego_load_kg": 24925, "grade_pct": 6.0, "manoeuvre": "straight",
     "traffic_flow_vph": 600.0, "simulation_frequency": 10, "policy_frequency": 10, "duration_s": 30.0}, 4, 1.0)
#: per GIF: env id, config, seed, action (DiscreteMetaAction FASTER: 2 in the intersection, 3 on the highway)
SCENES: dict[str, tuple[str, dict[str, Any], int, int]] = {
    "intersection": ("maxaccel/Intersection-v0",
                     {"ego_category": "V3", "ego_load_kg": 24925, "grade_pct": 6.0, "duration": 13}, 1, 2),
    "highway_fast": ("maxaccel/HighwayFast-v0",
                     {"ego_category": "V3", "ego_load_kg": 20000, "grade_pct": 4.0, "duration": 20}, 0, 3),
}


class FrameCollector:
    """Takes the place of ``RecordVideo`` in highway-env's hook: captures the frames between policy steps."""

    frames_per_sec: float = 0.0  #: set by highway-env's ``set_record_video_wrapper``

    def __init__(self, env: gym.Env[Any, Any]) -> None:
        self.env = env
        self.frames: list[np.ndarray] = []

    def _capture_frame(self) -> None:
        self.frames.append(np.asarray(self.env.render()))


def record(env_id: str, config: dict[str, Any], seed: int, action: int) -> tuple[list[np.ndarray], float]:
    """Every simulation frame of one episode and the simulation frequency [Hz]."""
    env = gym.make(env_id, render_mode="rgb_array", config=config)
    collector = FrameCollector(env)
    inner: Any = env.unwrapped  # highway-env's AbstractEnv
    inner.set_record_video_wrapper(collector)
    env.reset(seed=seed)
    collector._capture_frame()
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(action)
        collector._capture_frame()  # the last frame of the policy step (highway-env captures the others)
        done = terminated or truncated
    hz = float(inner.config["simulation_frequency"])
    env.close()
    return collector.frames, hz


def gap_rule(info: dict[str, Any], margin_s: float) -> np.ndarray:
    """Full throttle once committed or once every lane the ego crosses is free with a visible lag above its clearing
    time + ``margin_s`` [s]; else full braking (a level of the departure env's continuous action)."""
    clear = info["ego_clear_time_s"]
    gap = all(not math.isfinite(c) or (info["lag_visible_s"][k] > c + margin_s and not info["conflict_occupied"][k])
              for k, c in enumerate(clear))
    return np.array([1.0 if info["committed"] or gap else -1.0], dtype=np.float32)


def record_departure(config: dict[str, Any], seed: int, margin_s: float) -> tuple[list[np.ndarray], float]:
    """Every frame of one departure episode under :func:`gap_rule` and the frame rate [Hz]."""
    env = gym.make("maxaccel/IntersectionDeparture-v0", render_mode="rgb_array", config=config)
    _, info = env.reset(seed=seed)
    frames = [np.asarray(env.render())]
    done = False
    while not done:
        _, _, terminated, truncated, info = env.step(gap_rule(info, margin_s))
        frames.append(np.asarray(env.render()))
        done = terminated or truncated
    env.close()
    return frames, float(config["policy_frequency"])


def shrink(frame: np.ndarray, scale: float) -> np.ndarray:
    """``frame`` scaled by ``scale`` (Pillow's Lanczos filter)."""
    from PIL import Image

    image = Image.fromarray(frame)
    size = (max(1, round(image.width * scale)), max(1, round(image.height * scale)))
    return np.asarray(image.resize(size, Image.Resampling.LANCZOS))


def main(argv: list[str] | None = None) -> None:
    import imageio.v3 as iio

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--every", type=int, default=2, help="keep every n-th simulation frame (default 2)")
    parser.add_argument("--scale", type=float, default=0.8, help="scale of the frames (default 0.8)")
    args = parser.parse_args(argv)
    recordings: dict[str, Callable[[], tuple[list[np.ndarray], float]]] = {
        name: functools.partial(record, *scene) for name, scene in SCENES.items()}
    recordings["departure"] = functools.partial(record_departure, *DEPARTURE_SCENE)
    for name, make in recordings.items():
        frames, hz = make()
        kept = [shrink(f, args.scale) for f in frames[::args.every]]
        path = OUT / f"{name}.gif"
        # real time: each kept frame lasts every / simulation frequency; loop forever
        iio.imwrite(path, np.stack(kept), duration=1000.0 * args.every / hz, loop=0)
        print(f"{path.name}: {len(kept)} frames {kept[0].shape[1]}x{kept[0].shape[0]} px, "
              f"{path.stat().st_size / 1e6:.2f} MB")


if __name__ == "__main__":
    main()
