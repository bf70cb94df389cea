"""A pose given in mm (issue 24 item 7): every pose of the call far beyond the device's reach
gives a PoseUnitsWarning naming the units; a call with one pose in reach does not."""

from __future__ import annotations

import pickle
import warnings

import numpy as np
import pytest

import parahaptic as ph
from parahaptic.device import PoseUnitsWarning


@pytest.fixture(scope="module")
def dev() -> ph.Device:
    return ph.Device(ph.Design.paper())


@pytest.mark.parametrize(
    "call",
    [
        lambda d, p: d.ik(p),
        lambda d, p: d.evaluate(p),
        lambda d, p: d.jacobian(p),
        lambda d, p: d.indices(p),
        lambda d, p: d.torques(p, np.zeros(6)),
        lambda d, p: d.feel(p),
    ],
)
def test_a_pose_in_mm_warns_and_names_the_units(dev: ph.Device, call) -> None:
    with pytest.warns(PoseUnitsWarning, match=r"poses are in m and rad.*divide by 1000") as rec:
        out = call(dev, [0, 0, 150, 0, 0, 0])
    assert rec[0].filename == __file__  # points at the caller, not at the library
    del out


def test_a_batch_in_mm_warns_once_and_still_returns_nan(dev: ph.Device) -> None:
    poses = np.array([[0, 0, 150, 0, 0, 0], [20, -10, 160, 0.1, 0, 0]], dtype=float)
    with pytest.warns(PoseUnitsWarning) as rec:
        ik = dev.ik(poses)
    assert len(rec) == 1
    assert not ik.reachable.any() and np.isnan(ik.q_a).all()  # the batch contract is unchanged


def test_poses_in_m_and_mixed_batches_do_not_warn(dev: ph.Device) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error", PoseUnitsWarning)
        dev.ik([0, 0, 0.15, 0, 0, 0])
        dev.ik([0, 0, 1.0, 0, 0, 0])  # unreachable, but not orders of magnitude away
        dev.ik([[0, 0, 150, 0, 0, 0], [0, 0, 0.15, 0, 0, 0]])  # one pose in reach
        dev.ik([[np.nan] * 6])  # NaN poses are not "far"
        dev.ik(np.zeros((0, 6)))
        pickle.loads(pickle.dumps(dev)).ik([0, 0, 0.15, 0, 0, 0])
    with pytest.warns(PoseUnitsWarning):  # the unpickled device keeps the check
        pickle.loads(pickle.dumps(dev)).ik([0, 0, 150, 0, 0, 0])
