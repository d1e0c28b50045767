"""Random admissible elliptical strokes for the benchmarks (deterministic)."""

from __future__ import annotations

import numpy as np


def random_ellipses(count: int, n: int = 256, seed: int = 0) -> np.ndarray:
    """``count`` ellipses ``(count, n, 2)`` inside the diamond ``|theta1| + |theta2| <= pi``."""
    rng = np.random.default_rng(seed)
    c = rng.uniform(-0.9, 0.9, (count, 2))
    r = rng.uniform(0.1, 0.7, (count, 2)) * rng.choice([-1, 1], (count, 2))
    tilt = rng.uniform(0, np.pi, count)
    t = 2 * np.pi * np.arange(n) / n
    local = np.stack([r[:, :1] * np.cos(t), r[:, 1:] * np.sin(t)], axis=-1)
    ct, st = np.cos(tilt)[:, None], np.sin(tilt)[:, None]
    x = ct * local[..., 0] - st * local[..., 1]
    y = st * local[..., 0] + ct * local[..., 1]
    return c[:, None, :] + np.stack([x, y], axis=-1)
