"""Behaviour that the final pass of a mutation audit of ``predictor/recognition.py`` and
``predictor/online.py`` found untested (the 95 mutants the third pass did not reach).

Like ``test_recognition_online_mutation_audit_last.py``: the tests state the documented
behaviour or the science, not the implementation.
"""

import numpy as np
import pytest
from synthetic_reaches import GOALS, dataset, reach

from predictor.recognition import IntentionModel


def test_with_two_tasks_the_margin_is_the_gap_between_their_probabilities():
    """``Recognition.margin`` is the difference between the two largest task probabilities:
    with two tasks it is ``|p_a - p_b| = 2 p_max - 1``, near 0 while the reach has not shown
    its goal yet (before and just after the onset) and near 1 once it has."""
    rng = np.random.default_rng(3)
    demos, times = dataset(rng, n=4)
    model = IntentionModel(n_basis=6, noise=1e-4, n_durations=12).fit(
        {k: demos[k] for k in ("a", "b")}, {k: times[k] for k in ("a", "b")}
    )
    t, y = reach(GOALS["a"], 0.8, onset=0.2, rng=rng)
    margins = []
    for n in (5, 25, 40):
        rec = model.recognise(t[:n], y[:n])
        assert rec.posterior.shape == (2,)
        p_a, p_b = rec.posterior
        assert rec.margin == abs(p_a - p_b)
        assert rec.margin == pytest.approx(2 * rec.confidence - 1, abs=1e-12)
        margins.append(rec.margin)
    assert margins[0] < 0.05 and margins[1] < 0.1 and margins[2] > 0.9
