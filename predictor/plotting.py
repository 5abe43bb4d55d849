"""Plots for ProMP intention prediction (matplotlib, headless-safe).

Every function draws into a given or new :class:`matplotlib.axes.Axes` and returns the
figure; nothing calls ``plt.show``. With no display, select a non-interactive backend (e.g.
``MPLBACKEND=Agg``) before importing; the functions only use the object-oriented API.
The figures follow the 2017 paper: demonstrations and prior (Fig. 4-5), the prediction after
observing the start of a movement (Fig. 6-7, 10) and accuracy against the observed fraction
(Fig. 17).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .basis import RBFBasis
from .promp import ProMP
from .recognition import Prediction

if TYPE_CHECKING:  # matplotlib is imported when a plot is drawn
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "plot_accuracy",
    "plot_basis",
    "plot_demonstrations",
    "plot_prediction",
    "plot_prior",
]

_DIM_NAMES = ("x", "y", "z")


def _axes(n: int, axes: Any = None, sharex: bool = True) -> tuple[Figure, Any]:
    import matplotlib.pyplot as plt

    if axes is not None:
        axes = np.atleast_1d(axes).ravel()
        if axes.size != n:
            raise ValueError(f"expected {n} axes (one per drawn dimension), got {axes.size}")
        return axes[0].figure, axes
    fig, axes = plt.subplots(n, 1, figsize=(6, 1.8 * n + 0.6), sharex=sharex, squeeze=False)
    return fig, axes[:, 0]


def _check_dims(dims: Sequence[int], n_dims: int, what: str) -> None:
    """Refuse drawn dimensions outside [0, n_dims) of ``what``."""
    bad = [d for d in dims if not 0 <= int(d) < n_dims]
    if bad or len(dims) == 0:
        raise ValueError(f"dims must be indices in [0, {n_dims}) of the {what}, got {list(dims)}")


def _name(d: int, names: Sequence[str] | None) -> str:
    if names is not None:
        return names[d]
    return _DIM_NAMES[d] if d < 3 else f"dim {d}"


def plot_basis(basis: RBFBasis, ax: Axes | None = None, n_points: int = 200) -> Figure:
    """Plot the normalised basis functions over the phase.

    Parameters
    ----------
    basis : RBFBasis
        The basis.
    ax : matplotlib.axes.Axes, optional
    n_points : int
        Phase resolution.

    Returns
    -------
    fig : matplotlib.figure.Figure
    """
    fig, axes = _axes(1, ax)
    z = np.linspace(0, 1, n_points)
    axes[0].plot(z, basis(z))
    axes[0].set_xlabel("phase z")
    axes[0].set_ylabel("phi_i(z)")
    axes[0].set_title(f"{basis.n_basis} normalised Gaussian basis functions")
    return fig


def plot_demonstrations(
    demos: Mapping[str, Sequence[ArrayLike]],
    times: Mapping[str, Sequence[ArrayLike]] | None = None,
    dims: Sequence[int] = (0, 1, 2),
    dim_names: Sequence[str] | None = None,
    axes: Sequence[Axes] | None = None,
) -> Figure:
    """Plot the demonstrations of any number of tasks against time, one panel per dimension.

    Parameters
    ----------
    demos : mapping of str to sequence of array-like, each shape (n_i, D)
    times : mapping of str to sequence of array-like, each shape (n_i,), optional
        Default: sample indices times 0.01 s.
    dims : sequence of int
        Dimensions to draw.
    dim_names : sequence of str, optional
    axes : sequence of Axes, optional

    Returns
    -------
    fig : matplotlib.figure.Figure
    """
    arrays = {task: [np.asarray(y, dtype=float) for y in ys] for task, ys in demos.items()}
    for task, ys in arrays.items():  # before a figure is made
        for i, y in enumerate(ys):
            _check_dims(dims, y.shape[1] if y.ndim == 2 else 0, f"demonstration {task!r}[{i}]")
    fig, axes = _axes(len(dims), axes)
    for c, (task, ys) in enumerate(arrays.items()):
        for i, y in enumerate(ys):
            t = (
                np.asarray(times[task][i], dtype=float)
                if times is not None
                else np.arange(len(y)) * 0.01
            )
            for a, d in zip(axes, dims, strict=True):
                a.plot(t - t[0], y[:, d], color=f"C{c}", alpha=0.4, lw=0.8,
                       label=task if i == 0 else None)  # fmt: skip
    for a, d in zip(axes, dims, strict=True):
        a.set_ylabel(_name(d, dim_names))
    axes[0].legend(loc="best", fontsize="small")
    axes[-1].set_xlabel("time (s)")
    return fig


def plot_prior(
    promps: Mapping[str, ProMP],
    dims: Sequence[int] = (0, 1, 2),
    dim_names: Sequence[str] | None = None,
    n_points: int = 100,
    axes: Sequence[Axes] | None = None,
) -> Figure:
    """Plot each task's prior mean with a +-2 sigma band over the phase.

    Parameters
    ----------
    promps : mapping of str to ProMP
        Fitted ProMPs (e.g. ``IntentionModel.promps_``).
    dims : sequence of int
    dim_names : sequence of str, optional
    n_points : int
    axes : sequence of Axes, optional

    Returns
    -------
    fig : matplotlib.figure.Figure
    """
    for task, pm in promps.items():
        _check_dims(dims, pm.n_dims_, f"ProMP {task!r}")
    fig, axes = _axes(len(dims), axes)
    z = np.linspace(0, 1, n_points)
    for c, (task, pm) in enumerate(promps.items()):
        mean, std = pm.mean_trajectory(z), pm.std_trajectory(z)
        for a, d in zip(axes, dims, strict=True):
            a.plot(z, mean[:, d], color=f"C{c}", label=task)
            a.fill_between(z, mean[:, d] - 2 * std[:, d], mean[:, d] + 2 * std[:, d],
                           color=f"C{c}", alpha=0.2)  # fmt: skip
    for a, d in zip(axes, dims, strict=True):
        a.set_ylabel(_name(d, dim_names))
    axes[0].legend(loc="best", fontsize="small")
    axes[-1].set_xlabel("phase z")
    return fig


def plot_prediction(
    prediction: Prediction,
    t_obs: ArrayLike,
    y_obs: ArrayLike,
    t_true: ArrayLike | None = None,
    y_true: ArrayLike | None = None,
    dims: Sequence[int] = (0, 1, 2),
    dim_names: Sequence[str] | None = None,
    axes: Sequence[Axes] | None = None,
) -> Figure:
    """Plot observations, the predicted continuation with +-2 sigma and the ground truth.

    Parameters
    ----------
    prediction : Prediction
    t_obs : array-like, shape (n,)
    y_obs : array-like, shape (n, D)
        Observed samples (all D dimensions of the prediction, or at least ``dims``).
    t_true : array-like, shape (m,), optional
    y_true : array-like, shape (m, D), optional
        The whole movement, when known.
    dims : sequence of int
    dim_names : sequence of str, optional
    axes : sequence of Axes, optional

    Returns
    -------
    fig : matplotlib.figure.Figure
    """
    _check_dims(dims, prediction.mean.shape[1], "prediction")
    fig, axes = _axes(len(dims), axes)
    t_obs, y_obs = np.asarray(t_obs, float), np.asarray(y_obs, float)
    std = prediction.std
    for a, d in zip(axes, dims, strict=True):
        if t_true is not None and y_true is not None:
            a.plot(np.asarray(t_true), np.asarray(y_true)[:, d], "k--", lw=1, label="truth")
        a.plot(t_obs, y_obs[:, d], "k.", ms=3, label="observed")
        m = prediction.mean[:, d]
        a.plot(prediction.times, m, color="C3", label=f"prediction ({prediction.task})")
        a.fill_between(prediction.times, m - 2 * std[:, d], m + 2 * std[:, d],
                       color="C3", alpha=0.2)  # fmt: skip
        a.axvline(prediction.end_time, color="C3", ls=":", lw=1)
        a.set_ylabel(_name(d, dim_names))
    rec = prediction.recognition
    probs = ", ".join(f"{k} {p:.2f}" for k, p in zip(rec.tasks, rec.posterior, strict=True))
    axes[0].set_title(f"p(task | obs): {probs}", fontsize="small")
    axes[0].legend(loc="best", fontsize="small")
    axes[-1].set_xlabel("time (s)")
    return fig


def plot_accuracy(rows: Sequence[Mapping], dataset: str, protocol: str = "fraction") -> Figure:
    """Recognition rate, duration error and trajectory error against the observed part.

    Parameters
    ----------
    rows : sequence of mapping
        Rows as written by ``scripts/seed_eval.py`` (keys ``dataset, method, protocol,
        observed, recognition_pct, rmse_mm, duration_err_pct``).
    dataset : str
        Dataset to draw.
    protocol : {"fraction", "window"}

    Returns
    -------
    fig : matplotlib.figure.Figure

    Raises
    ------
    ValueError
        For an unknown protocol, or when no row has this dataset and protocol.
    """
    import matplotlib.pyplot as plt

    if protocol not in ("fraction", "window"):
        raise ValueError(f"protocol must be 'fraction' or 'window', got {protocol!r}")
    sel = [r for r in rows if r["dataset"] == dataset and r["protocol"] == protocol]
    if not sel:
        found = sorted({(str(r["dataset"]), str(r["protocol"])) for r in rows})
        raise ValueError(
            f"no row has dataset {dataset!r} and protocol {protocol!r}; the rows have "
            f"(dataset, protocol) {found}"
        )
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.4))
    keys = (("recognition_pct", "recognition (%)"), ("duration_err_pct", "duration error (%)"),
            ("rmse_mm", "remainder RMSE (mm)"))  # fmt: skip
    for method in sorted({r["method"] for r in sel}):
        rs = sorted((r for r in sel if r["method"] == method), key=lambda r: r["observed"])
        x = [r["observed"] for r in rs]
        for a, (k, _) in zip(axes, keys, strict=True):
            a.plot(x, [r[k] for r in rs], marker="o", label=method)
    for a, (_, label) in zip(axes, keys, strict=True):
        a.set_xlabel("observed fraction" if protocol == "fraction" else "observed window (s)")
        a.set_ylabel(label)
        a.grid(alpha=0.3)
    axes[0].legend(fontsize="small")
    fig.suptitle(f"{dataset}: leave-one-out, {protocol} protocol")
    fig.tight_layout()
    return fig
