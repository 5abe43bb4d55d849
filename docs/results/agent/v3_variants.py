r"""Modelling variants for the heights recognition, on simulated validation demonstrations only.

The figures of docs/agent.md, "v3 envs" ("Looked at on validation" and "More demonstrations").
Training demonstrations: a ``collect_demos.py`` folder (``--train``, e.g. the test model's
``results/v3/demos_heights`` from ``docs/results/agent/v3/reproduce.sh``, or 80 per target with
``--per-task 80``). Validation: full demonstrations of ``--env`` with seeds 50000.. (``--n-val``
per target, disjoint from the test seeds 10000+), recognised offline from the samples up to
dwell + f x duration of the person's plan, f = 0.2 .. 0.6. No test episode is used.

Variants (``--variants``, comma-separated; default all):

- ``base``: the promp.yaml configuration of Heights-v3 (M = 20, noise 3e-6);
- ``noise1e-6``, ``noise3e-5``, ``noise1e-4``, ``ou``, ``prior5``: one setting changed;
- ``kde``: a Gaussian KDE (Scott's factor) over (log onset, log T) as the duration prior;
- ``coupled``: ProMP weights coupled to log T, w | T ~ N(mu + beta (log T - m), S);
- ``pool``, ``pool-cv``: a logarithmic opinion pool with the phase from the recording start;
- ``style-mix``, ``dur2-mix``, ``dur3-mix``: one ProMP per target and person style, or per
  target and duration group (2 or 3 quantile groups of the recording length), posteriors
  summed over a target's components with weights by their counts;
- ``components``: the same as ``dur3-mix`` through ``IntentionModel(n_components=3)``
  (``min_component_demos=25``: 3 components from 75 demonstrations per target, else fewer);
- ``offsets``, ``offsets-wide``: the detected onset marginalised over ``OFFSETS`` (+-0.1 s)
  or ``OFFSETS_WIDE`` (-0.3 to +0.1 s), uniform weights (``onset_offsets``), a time warp
  with a second parameter (seventh session: told the true duration, the heights models do
  worse at 30 %, so the one-parameter scaling, not the duration estimate, looked limiting);
- ``wait``: the evidence of the onset time itself under each target's (wait, duration) prior
  (``onset_evidence``); ``offsets-wait``: both;
- ``arrival``: the duration up to the arrival within 1 cm of the end point, the rest after it
  predicted from the end-dwell ratio (``arrival_threshold``, as FLT-v1's configuration);
- ``survival``: ``log P(T >= elapsed | target)`` kept in the evidence
  (``survival_evidence``); ``survival-wait``: with ``onset_evidence`` as well.

Usage::

    MUJOCO_GL=egl .venv/bin/python docs/results/agent/v3_variants.py \\
        --train results/v3/demos_heights --env icub_collab_env/Heights-v3 --n-val 40
"""

from __future__ import annotations

import argparse
import csv
import json
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np

import icub_collab_env  # noqa: F401  (registers the ids)
import predictor.marginal as M
from predictor.duration import OnsetDurationPrior
from predictor.ensemble import PooledModel
from predictor.recognition import IntentionModel, logsumexp

BASE = dict(
    n_basis=20, noise=3e-6, duration_method="bayes", onset_threshold=0.005, onset_prior=True,
    relative_to_start=True,
)  # fmt: skip
FRACTIONS = (0.2, 0.3, 0.4, 0.5, 0.6)
VARIANTS = (
    "base", "noise1e-6", "noise3e-5", "noise1e-4", "ou", "prior5", "kde", "coupled", "pool",
    "pool-cv", "style-mix", "dur2-mix", "dur3-mix", "components", "offsets", "offsets-wide",
    "wait", "offsets-wait", "arrival", "survival", "survival-wait",
)  # fmt: skip
#: Onset offsets (s) marginalised by the ``offsets`` variants (uniform weights).
OFFSETS = (-0.1, -0.05, 0.0, 0.05, 0.1)
OFFSETS_WIDE = (-0.3, -0.2, -0.1, -0.05, 0.0, 0.05, 0.1)


class _Mixture:
    """Log-normal mixture over T: ``logpdf`` as :class:`predictor.duration.LogNormalPrior`."""

    def __init__(self, means, sds, logw):
        self.means, self.sds, self.logw = means, sds, logw

    def logpdf(self, t):
        lt = np.log(np.asarray(t, float))[..., None]
        z = (lt - self.means) / self.sds
        comp = self.logw - 0.5 * z * z - np.log(self.sds * np.sqrt(2 * np.pi))
        m = comp.max(-1, keepdims=True)
        return m[..., 0] + np.log(np.exp(comp - m).sum(-1)) - lt[..., 0]


def _kde_prior(base: OnsetDurationPrior, onsets, durations) -> OnsetDurationPrior:
    """Return a Gaussian KDE over (log onset, log T) with the joint prior's interface."""
    x = np.stack([np.log(np.maximum(onsets, 0.01)), np.log(durations)], 1)
    n = len(x)
    h = np.cov(x.T) * n ** (-1.0 / 3.0)  # Scott's factor n^(-1/(d+4)), d = 2, squared

    class KDEPrior(OnsetDurationPrior):
        def conditional(self, onset):
            if onset is None:
                return _Mixture(x[:, 1], np.full(n, np.sqrt(h[1, 1])), np.full(n, -np.log(n)))
            lo = np.log(max(onset, 1e-3))
            lw = -0.5 * (lo - x[:, 0]) ** 2 / h[0, 0]
            lw -= logsumexp(lw)
            mu = x[:, 1] + h[0, 1] / h[0, 0] * (lo - x[:, 0])
            sd = np.sqrt(max(h[1, 1] - h[0, 1] ** 2 / h[0, 0], 1e-6))
            return _Mixture(mu, np.full(n, sd), lw)

    return KDEPrior(base.mean, base.cov)


class _Coupled(IntentionModel):
    """IntentionModel whose weight mean is linear in log T (per task), covariance the residual's."""

    def couple(self) -> _Coupled:
        self.slope_, self.logt_mean_ = {}, {}
        for task in self.tasks_:
            pm = self.promps_[task]
            w, lt = pm.weights_, np.log(pm.durations_)
            dl = lt - lt.mean()
            beta = (w - w.mean(0)).T @ dl / (dl @ dl)
            res = w - w.mean(0) - np.outer(dl, beta)
            scatter = res.T @ res
            n = len(lt)
            d0 = np.diag(scatter) / (n - 1)
            d0 = np.maximum(d0, 1e-6 * d0.max())
            cov = (pm.prior_strength * np.diag(d0) + scatter) / (pm.prior_strength + n)
            pm.weight_cov_ = 0.5 * (cov + cov.T)
            pm.weight_chol_ = np.linalg.cholesky(pm.weight_cov_)
            self.slope_[task], self.logt_mean_[task] = beta, lt.mean()
        self._chol_cache = {}
        return self

    def _eval_pairs(self, st, obs_dims, dims, task_of, cand_of) -> None:
        lls, done = st.__dict__["_ll_cache"][dims]
        cols = [obs_dims.index(d) for d in dims]
        mus, precs, logdets, noise, bounds = self._stacked_prior(dims)
        m = self.promps_[self.tasks_[0]].basis.n_basis
        idx = np.concatenate([np.arange(d * m, (d + 1) * m) for d in dims])
        one = np.zeros(1, int)
        out = np.empty(task_of.size)
        for j, (k, c) in enumerate(zip(task_of, cand_of, strict=True)):
            task = self.tasks_[k]
            mu = mus[k] + self.slope_[task][idx] * (np.log(self.grid_[c]) - self.logt_mean_[task])
            out[j] = M._pair_log_marginal(
                precs[k : k + 1], logdets[k : k + 1], mu[None], st.gram[c : c + 1],
                st.cross[c : c + 1][:, :, cols], st.sumsq[cols], noise[k : k + 1], st.n,
                bounds[k : k + 1], one, one,
            )[0]  # fmt: skip
        lls[task_of, cand_of] = out + st.log_jacobian * len(dims) / st.sumsq.size
        done[task_of, cand_of] = True


def load_train(folder: Path) -> list[tuple[str, str, np.ndarray, np.ndarray]]:
    """(target, style, time, hand) of every demonstration of a ``collect_demos.py`` folder."""
    data = np.load(folder / "demos.npz")
    rows = list(csv.DictReader(open(folder / "index.csv")))
    return [(r["target"], r["style"], data[f"time_{r['i']}"], data[f"hand_{r['i']}"]) for r in rows]


def validation(env_id: str, n_per_target: int, seed0: int = 50000) -> list[tuple]:
    """(target, dwell, duration, time, hand) of full demonstrations, seeds ``seed0``.."""
    env = gym.make(env_id)
    u = env.unwrapped
    out = []
    for i in range(3 * n_per_target):
        _, info = env.reset(seed=seed0 + i, options={"target": i % 3, "full_demo": True})
        p = u.human.plan_
        ts, ys = [0.0], [u.arm.palm_pos]
        while info["time"] < p.end_time + 0.1 - 1e-9:
            _, _, _, _, info = env.step(np.zeros(env.action_space.shape, np.float32))
            ts.append(info["time"])
            ys.append(u.arm.palm_pos)
        out.append((info["target_name"], p.dwell, p.duration, np.array(ts), np.array(ys)))
    return out


def fit(variant: str, train: list):
    """Fit the model of a variant (mixtures: one internal task per target component)."""
    label = lambda tgt, sty, t: tgt  # noqa: E731
    if variant == "style-mix":
        label = lambda tgt, sty, t: f"{tgt}|{sty}"  # noqa: E731
    elif variant in ("dur2-mix", "dur3-mix"):
        k = int(variant[3])
        bounds = {}
        for tgt in {r[0] for r in train}:
            ld = np.sort([np.log(t[-1]) for g, _, t, _ in train if g == tgt])
            bounds[tgt] = np.quantile(ld, np.linspace(0, 1, k + 1)[1:-1])
        label = lambda tgt, sty, t: f"{tgt}|{int(np.searchsorted(bounds[tgt], np.log(t[-1])))}"  # noqa: E731
    demos, times = {}, {}
    for tgt, sty, t, y in train:
        demos.setdefault(label(tgt, sty, t), []).append(y)
        times.setdefault(label(tgt, sty, t), []).append(t)
    cfg = dict(BASE)
    changed = {"noise1e-6": {"noise": 1e-6}, "noise3e-5": {"noise": 3e-5},
               "noise1e-4": {"noise": 1e-4}, "ou": {"noise_time_constant": 0.05},
               "prior5": {"prior_strength": 5.0}, "components": {"n_components": 3},
               "offsets": {"onset_offsets": OFFSETS},
               "offsets-wide": {"onset_offsets": OFFSETS_WIDE},
               "wait": {"onset_evidence": True},
               "offsets-wait": {"onset_offsets": OFFSETS, "onset_evidence": True},
               "arrival": {"arrival_threshold": 0.01},
               "survival": {"survival_evidence": True},
               "survival-wait": {"survival_evidence": True, "onset_evidence": True}}  # fmt: skip
    cfg.update(changed.get(variant, {}))
    if variant in ("pool", "pool-cv"):
        members = [cfg, dict(cfg, onset_threshold=None)]
        return PooledModel(members, weights="cv" if variant == "pool-cv" else None).fit(
            demos, times=times
        )
    if variant == "coupled":
        return _Coupled(**cfg).fit(demos, times=times).couple()
    model = IntentionModel(**cfg).fit(demos, times=times)
    if variant == "kde":
        for task in model.tasks_:
            pm = model.promps_[task]
            model.duration_priors_[task] = _kde_prior(
                model.duration_priors_[task], pm.onsets_, pm.durations_
            )
    return model


def recognised_target(model, t, y, counts) -> str:
    """Return the target whose components have the largest summed evidence."""
    rec = model.recognise(t, y)
    if not any("|" in task for task in rec.tasks):
        return rec.map_task
    groups: dict[str, list[float]] = {}
    for task, ev in zip(rec.tasks, rec.log_evidence, strict=True):
        weight = np.log(counts[task]) if "|" in task else 0.0
        groups.setdefault(task.split("|")[0], []).append(ev + weight)
    return max(groups, key=lambda g: logsumexp(np.array(groups[g])))


def main(argv: list[str] | None = None) -> None:
    """Command line."""
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--train", type=Path, required=True, help="collect_demos.py folder")
    ap.add_argument("--env", default="icub_collab_env/Heights-v3")
    ap.add_argument("--n-val", type=int, default=40, help="validation demonstrations per target")
    ap.add_argument("--variants", default=",".join(VARIANTS))
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore", DeprecationWarning)
    train = load_train(args.train)
    val = validation(args.env, args.n_val)
    out = {}
    for variant in args.variants.split(","):
        model = fit(variant, train)
        inner = model.models_[0] if isinstance(model, PooledModel) else model
        counts = {k: len(inner.train_[k][0]) for k in inner.components_}
        row = []
        for f in FRACTIONS:
            ok = 0
            for target, dwell, duration, ts, ys in val:
                n = int(np.searchsorted(ts, dwell + f * duration + 1e-9))
                ok += recognised_target(model, ts[:n], ys[:n], counts) == target
            row.append(round(100 * ok / len(val), 1))
        out[variant] = row
        print(variant, " / ".join(f"{v:.1f}" for v in row), "% at", FRACTIONS, flush=True)
    if args.json:
        meta = {"env": args.env, "train": str(args.train), "n_val_per_target": args.n_val,
                "validation_seeds": "50000..", "fractions": FRACTIONS}  # fmt: skip
        args.json.write_text(json.dumps({"meta": meta, "recognition_pct": out}, indent=1) + "\n")


if __name__ == "__main__":
    main()
