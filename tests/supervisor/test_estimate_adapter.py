"""EstimateAdapter: the features reach the supervisor only with a consistent estimate."""

import numpy as np
import pytest

from systems.inertial.consistency import EstimateStatus
from systems.supervisor.estimate_adapter import EstimateAdapter

FEATURES = np.array([0.389, 8e-5, 8.5e-4, 9.7e-4, 1e-6, 1e-8, 1e-8, 1e-8])  # f_o, var


def _info(status, J=3.0, switch=1.0):
    adapter = EstimateAdapter()
    ctx = adapter.CreateDefaultContext()
    adapter.J_port.FixValue(ctx, [J])
    adapter.switch_port.FixValue(ctx, [switch])
    adapter.status_port.FixValue(ctx, [float(status)])
    adapter.features_port.FixValue(ctx, FEATURES)
    return adapter.estimate_port.Eval(ctx)


def test_a_consistent_estimate_carries_its_features():
    info = _info(EstimateStatus.CONSISTENT)
    assert info.consistent and info.switch and info.J_KL == 3.0
    np.testing.assert_allclose(info.features, FEATURES[:4])
    np.testing.assert_allclose(info.features_std, np.sqrt(FEATURES[4:]))


@pytest.mark.parametrize("status", [EstimateStatus.NOT_STARTED, EstimateStatus.UNOBSERVABLE,
                                    EstimateStatus.INCONSISTENT])
def test_features_left_on_the_port_are_not_passed_on_without_a_consistent_estimate(status):
    """The SKLD port still holds an earlier attempt's features: they are not this
    estimate's, and neither is the switch."""
    info = _info(status, J=float("inf"))
    assert not info.consistent and not info.switch and info.J_KL == float("inf")
    assert info.features == () and info.features_std == ()
