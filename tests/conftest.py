"""Shared fixtures: smooth test loops as periodic samples."""

from __future__ import annotations

import numpy as np


def ellipse_samples(c1, c2, r1, r2, n=256, tilt=0.0):
    """theta(t) = c + R(tilt) (r1 cos 2 pi t, r2 sin 2 pi t), t = k/n."""
    t = np.arange(n) / n
    local = np.stack([r1 * np.cos(2 * np.pi * t), r2 * np.sin(2 * np.pi * t)], axis=-1)
    rot = np.array([[np.cos(tilt), -np.sin(tilt)], [np.sin(tilt), np.cos(tilt)]])
    return np.array([c1, c2]) + local @ rot.T


def figure_eight(centre=(0.5, 0.3), amp=(0.8, 0.5), n=512):
    t = np.arange(n) / n
    return np.array(centre) + np.stack(
        [amp[0] * np.sin(2 * np.pi * t), amp[1] * np.sin(4 * np.pi * t)], axis=-1
    )
