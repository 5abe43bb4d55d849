"""Re-implementation of the 2017 pipeline (the baseline the project is measured against).

As the 2017 Matlab code does it: one ProMP per task with M = 5 basis functions (centres
(i-1)/M, width h = 1/M^2), the weights of each demonstration by least squares; the time
modulation is chosen among the training durations of each task by least squares between the
observed block and the mean trajectory after aligning their start points; the task is the
one whose mean trajectory (at its chosen duration, start-aligned) has the smallest mean
absolute distance to the observations; the prediction conditions that task's ProMP on the
observations with an observation noise of 1e-5.

References
----------
.. [1] O. Dermy et al., "Prediction of intention during interaction with iCub with
   Probabilistic Movement Primitives", Frontiers in Robotics and AI 4:45, 2017; software
   inria-larsen/icubLearningTrajectories (MatlabProgram).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .duration import DurationEstimate
from .promp import NotFittedError, ProMP, _as_2d_finite, _check_block_times, check_trajectories
from .recognition import Prediction, Recognition, _check_n_points

__all__ = ["Baseline2017"]


class Baseline2017:
    """The 2017 recognition and prediction pipeline.

    Parameters
    ----------
    n_basis : int
        Number of basis functions (5 in 2017).
    noise : float
        Observation noise variance used for conditioning (1e-5 in 2017).

    Attributes
    ----------
    tasks_ : tuple of str
    promps_ : dict of str to ProMP
    """

    def __init__(self, n_basis: int = 5, noise: float = 1e-5) -> None:
        self.n_basis = n_basis
        self.noise = noise

    def fit(
        self,
        demos: Mapping[str, Sequence[ArrayLike]],
        times: Mapping[str, Sequence[ArrayLike]] | None = None,
        dt: float | None = None,
    ) -> Baseline2017:
        """Learn one ProMP per task.

        Parameters
        ----------
        demos : mapping of str to sequence of array-like, each shape (n_i, D)
            Demonstrations per task.
        times : mapping of str to sequence of array-like, each shape (n_i,), optional
            Time stamps (s).
        dt : float, optional
            Sampling period when ``times`` is None.

        Returns
        -------
        self : Baseline2017
        """
        tasks, promps = tuple(demos), {}
        for task in tasks:
            ys, ts = check_trajectories(demos[task], None if times is None else times[task], dt)
            promps[task] = ProMP(
                n_basis=self.n_basis, layout="2017", ridge=1e-9, noise=self.noise
            ).fit(ys, ts)
        # assigned together once every task is fitted (a failed fit changes nothing)
        self.tasks_, self.promps_, self.n_dims_ = tasks, promps, promps[tasks[0]].n_dims_
        return self

    def predict(self, t: ArrayLike, y: ArrayLike, n_points: int = 50) -> Prediction:
        """Recognise the task, choose the duration and predict the rest.

        Parameters
        ----------
        t : array-like, shape (n,)
            Time stamps (s) of the observed samples.
        y : array-like, shape (n, D)
            Observed samples.
        n_points : int
            Number of predicted time steps.

        Returns
        -------
        prediction : Prediction

        Raises
        ------
        ValueError
            As :meth:`IntentionModel.predict`: ``n_points`` not an integer >= 2, observations
            not finite or with the wrong number of dims, an empty block, or times that are not
            one per observation, finite and strictly increasing.
        """
        if not hasattr(self, "promps_"):
            raise NotFittedError("this Baseline2017 is not fitted yet; call fit first")
        _check_n_points(n_points)
        yy = _as_2d_finite(y, "observations", self.n_dims_)
        t_raw = _check_block_times(t, yy.shape[0])
        tt = t_raw - t_raw[0]
        dist_list, durs = [], {}
        for task in self.tasks_:
            pm = self.promps_[task]
            best: tuple[float, float | None, NDArray[np.float64] | None] = (np.inf, None, None)
            for dur in np.unique(pm.durations_):
                mean = pm.mean_trajectory(np.clip(tt / dur, 0.0, 1.0))
                aligned = mean - mean[0] + yy[0]
                sq = float(((aligned - yy) ** 2).sum())
                if sq < best[0]:
                    best = (sq, float(dur), aligned)
            best_dur, best_mean = best[1], best[2]
            if best_dur is None or best_mean is None:
                raise ValueError(
                    f"every squared distance to the mean of task {task!r} overflowed: expected "
                    f"observations of a reach (metres), got values up to {np.abs(yy).max():.3g}"
                )
            dist_list.append(float(np.abs(best_mean - yy).mean()))
            grid = np.unique(pm.durations_)
            # a point choice: all the mass on the chosen training duration, shape (J,) as the grid
            point = np.where(grid == best_dur, 0.0, -np.inf)
            durs[task] = DurationEstimate("2017", best_dur, best_dur, 0.0, grid, point)
        dists = np.asarray(dist_list)
        post = np.zeros(len(self.tasks_))
        post[int(np.argmin(dists))] = 1.0
        rec = Recognition(self.tasks_, post, -dists, durs)
        task = rec.map_task
        pm = self.promps_[task]
        dur = durs[task].duration
        posterior = pm.condition(np.clip(tt / dur, 0, 1), yy, noise=self.noise)
        t_end = max(dur, tt[-1])
        times = np.linspace(tt[-1], t_end, n_points)
        z = np.clip(times / dur, 0, 1)
        t0 = float(t_raw[0])
        return Prediction(
            task,
            times + t0,
            posterior.mean_trajectory(z),
            posterior.cov_trajectory(z),
            t_end + t0,
            t0,
            posterior.mean_trajectory([1.0])[0],
            posterior.cov_trajectory([1.0])[0],
            rec,
        )
