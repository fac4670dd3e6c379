"""The first loss of stability of a periodic branch (analysis/periodic/branch.py,
``threshold``) is taken along the branch, in the order of its points: on a branch that
folds back, sorting by speed mixed the sheets of the S-shaped loop."""
import numpy as np

from gfb_casadi.analysis.periodic.branch import threshold
from gfb_casadi.continuation.branch import SpecialPoint


def _sp(kind, index, value):
    return SpecialPoint(kind, index, value, 1.0, np.zeros(2, complex))


def test_the_run_up_loses_stability_at_the_first_fold_it_meets():
    # lower sheet up to the fold at 2200, the unstable middle sheet back to a fold at
    # 2100, then the upper sheet, stable again, on to 2400
    speed = [2000.0, 2100.0, 2200.0, 2150.0, 2100.0, 2250.0, 2400.0]
    stable = [True, True, True, False, True, True, True]
    sps = [_sp("fold", 2, 2200.0), _sp("fold", 4, 2100.0)]
    assert threshold(speed, stable, sps) == (2200.0, "fold")
    # sorted by speed, the first unstable sample (2150, index 3) sat beside the stable
    # point at 2100 of the lower sheet: a loss "located" at the fold of the other end


def test_a_loss_without_a_located_point_is_a_bracket_between_its_samples():
    speed = [2000.0, 2100.0, 2300.0]
    stable = [True, True, False]
    assert threshold(speed, stable, [_sp("fold", 0, 2000.0)]) == (2200.0, "bracket")
    assert threshold(speed, [False, True, True], []) == (2000.0, "unstable_from_start")
    value, kind = threshold(speed, [True] * 3, [])
    assert np.isnan(value) and kind == "none"


def test_a_point_recorded_at_the_unstable_end_of_its_step_counts_as_unlocated():
    """The engine records a detected special point it could not locate at the end of
    its step, which is unstable; a located one sits on the unit circle and counts as
    stable. Only the first is solved again at fixed speed (``branch_job``)."""
    from types import SimpleNamespace
    from gfb_casadi.analysis.periodic.branch import _unlocated
    stable = np.array([True, True, False])
    located = SimpleNamespace(special_points=[_sp("neimark-sacker", 1, 2100.0)],
                              stable=stable)
    at_end = SimpleNamespace(special_points=[_sp("neimark-sacker", 2, 2300.0)],
                             stable=stable)
    assert not _unlocated(located, 2100.0) and _unlocated(at_end, 2300.0)
    assert not _unlocated(at_end, 2100.0)              # no special point there
