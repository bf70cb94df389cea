"""Issue 23 item 2: ``ServoLoop(device)`` runs on ``device.physical`` — gravity from its masses,
the motors' continuous torques as limits (peak ones for ``peak_steps`` steps) — and
``Device.gravity_torques`` accepts the physical data's ``Masses``."""

from __future__ import annotations

import numpy as np
import pytest

import parahaptic as ph
from parahaptic.runtime import FLAG_TORQUE_LIMITED, ServoLoop, ServoSettings

HOME = np.array([0.0, 0.0, 0.15, 0.0, 0.0, 0.0])
POSE = np.array([0.02, -0.01, 0.16, 0.1, -0.05, 0.2])


def example_device() -> ph.Device:
    return ph.Device(ph.Design.paper(), physical=ph.Physical.example())


def readings(dev: ph.Device, pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    ik = dev.ik(pose)
    return ik.q_a, ik.theta5


def test_servo_loop_takes_the_example_limits_and_masses() -> None:
    dev = example_device()
    loop = ServoLoop(dev)
    # Physical.example's ratings at the joint, by hand: 0.071 N·m x 10, 0.15 N·m x 20
    # continuous; 0.44 x 10, 1.1 x 20 peak.
    np.testing.assert_allclose(loop.torque_limits, [0.71, 3.0] * 3, rtol=1e-12)
    np.testing.assert_allclose(loop.settings.peak_torque_limits, [4.4, 22.0] * 3, rtol=1e-12)
    assert loop.settings.peak_steps == 0
    assert loop.mass == dev.physical.masses.mass_model()
    for pose in (HOME, POSE):
        loop.reset()
        q, t5 = readings(dev, pose)
        got = loop.sense(q, t5).gravity_torques
        want = dev.gravity_torques(pose, dev.physical.masses.mass_model())
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
        assert np.abs(got).max() > 1e-3


def test_gravity_torques_accept_masses_and_match_an_independent_plate_check() -> None:
    dev = example_device()
    masses = dev.physical.masses
    # The dtype error of issue 23: Masses is accepted, as its mass model.
    np.testing.assert_array_equal(
        dev.gravity_torques(POSE, masses), dev.gravity_torques(POSE, masses.mass_model())
    )
    # Independent: the plate and handle alone are a point mass at the plate centre, held by the
    # wrench (0, 0, m g, 0, 0, 0): its torques by statics, eq (34).
    m = masses.plate + masses.handle
    plate_only = ph.MassModel(m, 0, 0, 0, 0, 0)
    np.testing.assert_allclose(
        dev.gravity_torques(POSE, plate_only),
        dev.torques(POSE, [0, 0, m * 9.81, 0, 0, 0]),
        rtol=1e-12,
        atol=1e-15,
    )


def test_paper_device_keeps_the_defaults_and_overrides_still_apply() -> None:
    loop = ServoLoop(ph.Device(ph.Design.paper()))
    assert loop.settings == ServoSettings()
    np.testing.assert_array_equal(loop.torque_limits, [5.0, 15.0] * 3)
    dev = example_device()
    custom = ServoLoop(dev, torque_limits=[1.0] * 6, peak_steps=10)
    np.testing.assert_array_equal(custom.torque_limits, [1.0] * 6)
    np.testing.assert_allclose(custom.settings.peak_torque_limits, [4.4, 22.0] * 3)
    assert ServoLoop(dev, mass=ph.MassModel()).mass == ph.MassModel()
    with pytest.raises(ValueError, match="peak_torque_limits"):
        ServoLoop(dev, peak_torque_limits=[-0.1] * 6)


def test_peak_torque_lasts_peak_steps() -> None:
    dev = example_device()
    loop = ServoLoop(dev, peak_steps=2, gravity_compensation=False, max_force=200.0)
    q, t5 = readings(dev, HOME)
    wrench = [0, 0, 100.0, 0, 0, 0]  # about 3.5 N·m at the upper motors
    for _ in range(2):
        s = loop.step(q, t5, wrench)
        assert s.ok and np.abs(s.torques[0]) > 0.71 + 1e-9
    s = loop.step(q, t5, wrench)
    assert s.ok and s.flags & FLAG_TORQUE_LIMITED
    assert np.abs(s.torques[0]) <= 0.71 + 1e-12
