"""Synthetic minimum-jerk reaches shared by the predictor tests."""

import numpy as np


def reach(goal, duration, onset=0.0, dt=0.01, rng=None):
    """Minimum-jerk reach from the origin to ``goal`` after a wait of ``onset`` s."""
    t = np.arange(0.0, onset + duration + 1e-9, dt)
    s = np.clip((t - onset) / duration, 0, 1)
    prof = 10 * s**3 - 15 * s**4 + 6 * s**5
    y = prof[:, None] * np.asarray(goal)[None, :]
    if rng is not None:
        y = y + 2e-4 * rng.standard_normal(y.shape)
    return t, y


GOALS = {"a": [0.1, 0.0, 0.15], "b": [0.1, 0.1, 0.0], "c": [-0.05, 0.0, 0.2]}


def dataset(rng, n=8, onset=0.2):
    demos, times = {}, {}
    for k, g in GOALS.items():
        demos[k], times[k] = [], []
        for _ in range(n):
            dur = np.exp(rng.normal(np.log(0.8), 0.2))
            goal = np.asarray(g) * (1 + 0.05 * rng.standard_normal(3))
            t, y = reach(goal, dur, onset * (1 + 0.2 * rng.standard_normal()), rng=rng)
            demos[k].append(y)
            times[k].append(t)
    return demos, times


def farther_when_longer(rng, n=6):
    """Reaches lasting 0.6-1.4 s whose distance grows as the duration to the 4th power: one
    that travels farther in its first samples lasts longer, so the ``model`` estimator's
    regression of 1 / T on the displacement has a negative slope. No wait before them."""
    demos, times = {}, {}
    for k, g in GOALS.items():
        pairs = [
            reach(np.asarray(g) * (d / 0.8) ** 4, d, rng=rng) for d in np.linspace(0.6, 1.4, n)
        ]
        times[k], demos[k] = [p[0] for p in pairs], [p[1] for p in pairs]
    return demos, times


def append_jump(demos, times, rng, n_samples, jump_at, task="a"):
    """Append to ``task`` a demonstration of ``n_samples`` at 100 Hz that rests at the origin,
    jumps to ``GOALS[task]`` at sample ``jump_at`` and stays there (noise 1e-5 m)."""
    y = np.zeros((n_samples, 3))
    y[jump_at:] = GOALS[task]
    demos[task].append(y + 1e-5 * rng.standard_normal(y.shape))
    times[task].append(np.arange(n_samples) * 0.01)
