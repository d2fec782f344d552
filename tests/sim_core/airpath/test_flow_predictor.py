"""sim_core.airpath.flow_predictor: the manifolds' share of the block coupling."""
import numpy as np
import pytest

from sim_core.airpath.flow_predictor import EXHAUST_MASS, INTAKE_MASS, NCOL, CycleFlowPredictor, split, stack
from sim_core.cycle_predictor import MAX_PREDICTED_BLOCK_DEG, predicted


def _feed(pred, flows_by_block, K):
    """Feed block k the flows of block k-1 (zeros for the first); return the applied flows per block."""
    applied = []
    prev = np.zeros((K, NCOL))
    for k, flows in enumerate(flows_by_block):
        applied.append(pred.applied(k * K, prev))
        prev = flows
    return applied


@pytest.mark.parametrize("K", [1, 10, MAX_PREDICTED_BLOCK_DEG])
def test_periodic_flows_are_applied_in_their_own_block_after_one_cycle(K):
    """Flows that repeat every engine cycle: from the second cycle on, block k takes block k's own flows
    (without the prediction it would take block k-1's)."""
    rng = np.random.default_rng(K)
    cycle = [rng.normal(size=(K, NCOL)) for _ in range(720 // K)]
    flows = cycle * 3
    applied = _feed(CycleFlowPredictor(), flows, K)
    n = 720 // K
    for k in range(n + 1, 3 * n):
        np.testing.assert_array_equal(applied[k], flows[k])
    assert not predicted(720 - K, K) and predicted(720, K)


@pytest.mark.parametrize("K", [60, 720])
def test_a_block_longer_than_the_predicted_limit_takes_the_flows_one_block_late(K):
    """Above MAX_PREDICTED_BLOCK_DEG the prediction would lag its own correction too far (at K = 720 it
    extrapolates 2 A(k-1) - A(k-2) and the manifolds diverge): such blocks take the previous block's flows."""
    rng = np.random.default_rng(K)
    flows = [rng.normal(size=(K, NCOL)) for _ in range(3 * 720 // K)]
    pred = CycleFlowPredictor()
    applied = _feed(pred, flows, K)
    for k in range(1, len(flows)):
        np.testing.assert_array_equal(applied[k], flows[k - 1])
    assert pred.ahead is None and pred.ahead_kg() == (0.0, 0.0) and not predicted(720, K)


@pytest.mark.parametrize("K", [1, 7, 10])
def test_every_flow_is_applied_once(K):
    """Random flows (the predictions are wrong): what was applied equals what was delivered plus the last
    block's prediction, which the plant counts as ahead (ahead_kg)."""
    rng = np.random.default_rng(3 + K)
    flows = [rng.normal(size=(K, NCOL)) for _ in range(3 * 720 // K)]
    pred = CycleFlowPredictor()
    applied = _feed(pred, flows, K)
    delivered = sum(f.sum(axis=0) for f in flows[:-1])
    total = sum(a.sum(axis=0) for a in applied)
    np.testing.assert_allclose(total, delivered + pred.ahead.sum(axis=0), rtol=0, atol=1e-10)
    assert pred.ahead_kg() == pytest.approx((pred.ahead[:, INTAKE_MASS].sum(), pred.ahead[:, EXHAUST_MASS].sum()),
                                            abs=1e-15)
    np.testing.assert_array_equal(stack(*split(pred.ahead)), pred.ahead)


def test_a_prediction_without_the_cycle_before_is_refused():
    """An air path that did not see the cycle before a predicted block says so (it must run from theta = 0 or
    be resumed from a snapshot, which carries the history)."""
    with pytest.raises(ValueError, match="theta = 1440 deg"):
        CycleFlowPredictor().applied(1440, np.zeros((10, NCOL)))
