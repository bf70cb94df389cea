"""The runtime bindings: motor-only FK against the FK with sensors, torques against eq (34),
gravity torques against finite differences of the potential energy, and the servo step's faults."""

from __future__ import annotations

import numpy as np
import pytest

import parahaptic as ph
from parahaptic import runtime

DEG = np.pi / 180


@pytest.fixture(scope="module")
def dev() -> ph.Device:
    return ph.Device(ph.Design.paper())


def random_poses(dev: ph.Device, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    a = 20 * DEG
    lo = np.array([-0.05, -0.05, 0.12, -a, -a, -a])
    hi = np.array([0.05, 0.05, 0.18, a, a, a])
    p = rng.uniform(lo, hi, size=(4 * n, 6))
    ok = dev.ik(p).reachable
    iso = dev.indices(p[ok]).isotropy
    return p[ok][iso > 0.01][:n]


def angle_error(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a[..., 3:] - b[..., 3:])))


def test_fk_motors_agrees_with_fk_with_sensors(dev: ph.Device) -> None:
    poses = random_poses(dev, 200, 1)
    ik = dev.ik(poses)
    guess = poses + np.array([0.003, -0.002, 0.002, 2 * DEG, -1 * DEG, 2 * DEG])
    sol = runtime.fk_motors(dev, ik.q_a, guess)
    assert np.all(sol.converged)
    assert np.all(sol.iterations >= 1)
    fk = dev.fk(ik.q_a, ik.passive[:, :, 2])
    np.testing.assert_allclose(sol.pose[:, :3], fk.pose[:, :3], atol=1e-9)
    assert angle_error(sol.pose, fk.pose) < 1e-9
    np.testing.assert_allclose(sol.pose, poses, atol=1e-9)


def test_fk_motors_single_and_no_convergence(dev: ph.Device) -> None:
    home = np.array([0, 0, 0.15, 0, 0, 0.0])
    q = dev.ik(home).q_a
    one = runtime.fk_motors(dev, q)
    assert one.converged is True and one.iterations == 0 and one.pose.shape == (6,)
    bad = q.copy()
    bad[0] = 2.5
    miss = runtime.fk_motors(dev, bad, home)
    assert miss.converged is False and miss.residual > 0.1


def test_torques_match_eq_34(dev: ph.Device) -> None:
    poses = random_poses(dev, 50, 2)
    rng = np.random.default_rng(3)
    w = rng.normal(size=(len(poses), 6))
    t = runtime.torques(dev, poses, w)
    assert t.shape == (len(poses), 6)
    # eq (34): the torques render the wrench, T_u = (G_u^A)ᵀ T_A.
    back = dev.statics(poses, t)
    np.testing.assert_allclose(back, w, atol=1e-9)
    unreachable = runtime.torques(dev, [0, 0, 1.0, 0, 0, 0], [0, 0, 1.0, 0, 0, 0])
    assert np.all(np.isnan(unreachable))


def test_gravity_torques_match_energy_differences(dev: ph.Device) -> None:
    mass = ph.MassModel(plate=0.2, l1=0.05, l2=0.08, l3=0.06, l4=0.03, l5=0.04)
    pose = random_poses(dev, 1, 4)[0]
    tg = runtime.gravity_torques(dev, pose, mass)
    # A plate mass alone needs its weight upward: (G_u^A)ᵀ T^G = (0, 0, m g, 0, 0, 0).
    plate = runtime.gravity_torques(dev, pose, (0.5, 0, 0, 0, 0, 0))
    np.testing.assert_allclose(dev.statics(pose, plate), [0, 0, 0.5 * 9.81, 0, 0, 0], atol=1e-9)
    # T^G = ∂U/∂q_A: perturb a motor, solve the motor-only FK, difference the plate height
    # (plate mass only, so U = m g z).
    q0 = dev.ik(pose).q_a
    h = 1e-6
    for j in range(6):
        dq = np.zeros(6)
        dq[j] = h
        zp = runtime.fk_motors(dev, q0 + dq, pose).pose[2]
        zm = runtime.fk_motors(dev, q0 - dq, pose).pose[2]
        fd = 0.5 * 9.81 * (zp - zm) / (2 * h)
        assert abs(fd - plate[j]) < 1e-6 * max(1.0, abs(plate[j]))
    assert np.all(np.isfinite(tg)) and np.max(np.abs(tg)) > 1e-3


def test_servo_step_nominal_and_faults(dev: ph.Device) -> None:
    servo = runtime.ServoLoop(dev)
    pose = np.array([0.02, -0.01, 0.16, 10 * DEG, -5 * DEG, 20 * DEG])
    ik = dev.ik(pose)
    q, t5 = ik.q_a, ik.passive[:, 2]
    w = np.array([1.0, -2.0, 5.0, 0.1, 0.05, -0.2])
    out = servo.step(q, t5, w)
    assert out.ok and out.flags & runtime.FLAG_COLD_START
    np.testing.assert_allclose(out.torques, runtime.torques(dev, pose, w), atol=1e-9)
    np.testing.assert_allclose(out.pose, pose, atol=1e-9)
    # NaN encoder: fault, zero torque.
    bad = q.copy()
    bad[1] = np.nan
    f = servo.step(bad, t5, w)
    assert f.status == "non_finite_input" and np.all(f.torques == 0)
    # Offset θ5 sensor (2°): sensor fault within one step.
    servo.step(q, t5, w)
    off = t5.copy()
    off[2] += 2 * DEG
    f = servo.step(q, off, w)
    assert f.status == "sensor_inconsistent" and np.all(f.torques == 0)
    # A wrench beyond the limits: scaled, flagged, within the torque limits.
    big = servo.step(q, t5, [0, 0, 500.0, 0, 0, 0])
    assert big.ok and big.flags & runtime.FLAG_WRENCH_LIMITED
    assert np.linalg.norm(big.wrench[:3]) <= 20.0 + 1e-9
    assert np.all(np.abs(big.torques) <= servo.torque_limits)


def test_servo_run_over_a_trajectory(dev: ph.Device) -> None:
    t = np.arange(500) * 1e-3
    poses = np.zeros((len(t), 6))
    poses[:, 0] = 0.01 * np.sin(2 * np.pi * t)
    poses[:, 2] = 0.15 + 0.01 * np.sin(2 * np.pi * 0.7 * t)
    poses[:, 5] = 0.1 * np.sin(2 * np.pi * 0.3 * t)
    ik = dev.ik(poses)
    w = np.tile([0, 0, 3.0, 0, 0, 0], (len(t), 1))
    servo = runtime.ServoLoop(dev, ph.MassModel(plate=0.2))
    torques, sensed, status, flags = servo.run(ik.q_a, ik.passive[:, :, 2], w)
    assert status == ["ok"] * len(t)
    np.testing.assert_allclose(sensed, poses, atol=1e-9)
    expected = runtime.torques(dev, poses, w) + runtime.gravity_torques(
        dev, poses, (0.2, 0, 0, 0, 0, 0)
    )
    np.testing.assert_allclose(torques, expected, atol=1e-9)
    assert flags[0] & runtime.FLAG_COLD_START and not flags[1] & runtime.FLAG_COLD_START


def test_servo_rejects_bad_settings(dev: ph.Device) -> None:
    with pytest.raises(ValueError):
        runtime.ServoLoop(dev, (0.1, -1.0, 0, 0, 0, 0))
    with pytest.raises(ValueError):
        runtime.ServoLoop(dev, torque_limits=[1, 1, 1, 1, 1, np.nan])
    with pytest.raises(ValueError):
        runtime.fk_motors(dev, np.zeros((3, 5)))


def test_servo_without_theta5_latches_pose_lost_until_reseeded(dev: ph.Device) -> None:
    """Issue 11: a 60 mm jump in one step (another assembly mode, or a glitch) is `pose_lost`
    with zero torque, latched until `set_pose` or `reset` (the guarantee in the README)."""
    loop = runtime.ServoLoop(dev, use_theta5=False)
    a = np.array([0.0, 0.0, 0.15, 0.0, 0.0, 0.0])
    b = np.array([0.06, 0.0, 0.15, 0.0, 0.0, 0.0])
    nan3 = np.full(3, np.nan)
    w = np.array([0.0, 0.0, 2.0, 0.0, 0.0, 0.0])
    assert loop.step(dev.ik(a).q_a, nan3, w).ok
    out = loop.step(dev.ik(b).q_a, nan3, w)
    assert out.status == "pose_lost" and np.all(out.torques == 0)
    assert loop.step(dev.ik(a).q_a, nan3, w).status == "pose_lost"
    loop.set_pose(b)
    out = loop.step(dev.ik(b).q_a, nan3, w)
    assert out.ok and np.allclose(out.pose, b, atol=1e-9)
    assert "pose_lost" in runtime.STATUS_NAMES
    with pytest.raises(ValueError, match="pose"):
        loop.set_pose(np.full(6, np.nan))


def test_a_huge_wanted_wrench_renders_the_payload_limit_along_its_direction(dev: ph.Device) -> None:
    """Issue 24 item 3, reproducer: components of 1e154 and more overflowed the norm and the
    cap 20/inf = 0 rendered no force with status ok. Now 20 N (1 N·m) along the wanted unit
    vectors (the independent reference), scaled only by the torque limits."""
    loop = runtime.ServoLoop(dev)
    ik = dev.ik(np.array(ph.HOME))
    uf, um = np.array([0.6, 0.0, -0.8]), np.array([0.0, 0.8, 0.6])
    for huge in (1e154, 1e300, np.finfo(float).max):
        out = loop.step(ik.q_a, ik.passive[:, 2], np.concatenate([huge * uf, huge * um]))
        assert out.ok and out.flags & runtime.FLAG_WRENCH_LIMITED, out.status
        s = out.torque_scale
        assert s > 0.1
        np.testing.assert_allclose(out.wrench[:3], 20.0 * s * uf, atol=1e-9)
        np.testing.assert_allclose(out.wrench[3:], 1.0 * s * um, atol=1e-9)


def test_set_pose_refuses_an_unreachable_pose_and_actuate_needs_a_sense(dev: ph.Device) -> None:
    """Issue 24 item 6, reproducers: z = 1e6 was accepted; after set_pose the last sense gave
    ok torques for the old pose; actuate before any sense said motor_fk_not_converged."""
    loop = runtime.ServoLoop(dev, use_theta5=False)
    w = np.array([0.0, 0.0, 2.0, 0.0, 0.0, 0.0])
    nan3 = np.full(3, np.nan)
    out = loop.actuate(w)
    assert out.status == "not_sensed" and np.all(out.torques == 0)
    with pytest.raises(ValueError, match="unreachable"):
        loop.set_pose([0.0, 0.0, 1e6, 0.0, 0.0, 0.0])
    a, b = np.array(ph.HOME), np.array([0.02, 0.0, 0.15, 0.0, 0.0, 0.0])
    assert loop.sense(dev.ik(a).q_a, nan3).ok and loop.actuate(w).ok
    loop.set_pose(b)
    out = loop.actuate(w)
    assert out.status == "not_sensed" and np.all(out.torques == 0)
    assert loop.sense(dev.ik(b).q_a, nan3).ok
    out = loop.actuate(w)
    assert out.ok and np.allclose(out.pose, b, atol=1e-9)
    assert runtime.STATUS_NAMES.index("not_sensed") == 6
