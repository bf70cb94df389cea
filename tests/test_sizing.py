"""Actuator sizing (eq 48-51, Table 4) against a brute-force search over wrench directions."""

from __future__ import annotations

import numpy as np
import pytest

import parahaptic as ph
from parahaptic.sizing import PAPER_TABLE_4, actuator_torques, size_actuators

F, M = 20.0, 1.0
W_INV = {
    "force": np.array([F**2] * 3 + [0.0] * 3),
    "moment": np.array([0.0] * 3 + [M**2] * 3),
    "both": np.array([F**2] * 3 + [M**2] * 3),
}


@pytest.fixture(scope="module")
def workspace(paper):
    return ph.dexterous_workspace(paper)


def _sample_poses(ws, n, seed):
    rng = np.random.default_rng(seed)
    pts = ws.points[rng.choice(len(ws.points), n, replace=False)]
    angles = rng.uniform(-0.3, 0.3, size=(n, 3))
    angles[: n // 2] = 0.0
    return np.column_stack([pts, angles])


def _brute_force(g_a_u: np.ndarray, w_inv: np.ndarray, n_dirs: int, rng) -> np.ndarray:
    """max over sampled wrenches on the ellipsoid T_uᵀ W T_u = 1 of |T_A| = |G_A^uᵀ T_u|."""
    active = w_inv > 0
    y = rng.normal(size=(n_dirs, int(active.sum())))
    y /= np.linalg.norm(y, axis=1, keepdims=True)
    t_u = np.zeros((n_dirs, 6))
    t_u[:, active] = y * np.sqrt(w_inv[active])
    t_a = t_u @ g_a_u  # row k: (G_A^uᵀ T_u)ᵀ
    return np.abs(t_a).max(axis=0)


@pytest.mark.parametrize("case", ["force", "moment", "both"])
def test_eq50_equals_brute_force_over_wrench_directions(paper, workspace, case):
    poses = _sample_poses(workspace, 8, seed=11)
    k = ("force", "moment", "both").index(case)
    ext = actuator_torques(paper, poses).external[:, k, :]
    g_a_u = np.linalg.inv(paper.jacobian(poses))
    rng = np.random.default_rng(1)
    n_dirs = 200_000 if case == "both" else 50_000
    for i in range(len(poses)):
        brute = _brute_force(g_a_u[i], W_INV[case], n_dirs, rng)
        assert np.all(brute <= ext[i] * (1 + 1e-9)), (brute, ext[i])
        # 3-D cases: sampled directions come within 0.5 %; 6-D within 7 %
        rtol = 0.07 if case == "both" else 0.005
        np.testing.assert_allclose(brute, ext[i], rtol=rtol)


def test_motor_index_convention_is_the_column_of_g_a_u(paper, workspace):
    # A wrench along the worst direction of motor n produces exactly (T_An)_ext on motor n.
    pose = _sample_poses(workspace, 2, seed=4)[1]
    g_a_u = np.linalg.inv(paper.jacobian(pose))
    ext = actuator_torques(paper, pose).external[2]  # "both"
    w_inv = W_INV["both"]
    for n in range(6):
        col = g_a_u[:, n]
        t_u = w_inv * col / np.sqrt(col @ (w_inv * col))  # on the ellipsoid: T_uᵀ W T_u = 1
        assert t_u @ (t_u / np.where(w_inv > 0, w_inv, 1)) == pytest.approx(1.0)
        t_a = np.linalg.solve(paper.jacobian(pose).T, t_u)  # T_u = G_u^Aᵀ T_A (eq 34)
        assert t_a[n] == pytest.approx(ext[n], rel=1e-9)


def test_size_actuators_is_the_max_over_the_workspace(paper, workspace):
    s = size_actuators(paper, workspace)
    poses = np.column_stack([workspace.points, np.zeros((len(workspace.points), 3))])
    req = actuator_torques(paper, poses).required
    for k, c in enumerate(s.cases()):
        assert c.upper.torque == pytest.approx(req[:, k, 0::2].max(), rel=1e-12)
        assert c.lower.torque == pytest.approx(req[:, k, 1::2].max(), rel=1e-12)
        # the reported pose and leg reproduce the value
        at = actuator_torques(paper, np.array(c.upper.pose)).required[k]
        assert at[2 * (c.upper.leg - 1)] == pytest.approx(c.upper.torque, rel=1e-12)
        at = actuator_torques(paper, np.array(c.lower.pose)).required[k]
        assert at[2 * (c.lower.leg - 1) + 1] == pytest.approx(c.lower.torque, rel=1e-12)
    assert s.poses == len(workspace.points) and s.skipped == 0


def test_paper_design_sizing_pins_the_current_numbers(paper, workspace):
    t = size_actuators(paper, workspace).table()
    expected = {"force": (7.939, 13.463), "moment": (11.578, 16.163), "both": (14.039, 21.036)}
    for case, (up, lo) in expected.items():
        assert t[case] == pytest.approx((up, lo), abs=2e-3)
        # same order as Table 4, within a factor of 4
        assert 0.25 < t[case][1] / PAPER_TABLE_4[case][1] < 4


def test_both_lies_between_the_single_cases_and_their_rss(paper, workspace):
    t = size_actuators(paper, workspace).table()
    for m in (0, 1):
        f, mo, b = t["force"][m], t["moment"][m], t["both"][m]
        assert max(f, mo) <= b <= np.hypot(f, mo) + 1e-12


def test_over_all_orientations_dominates_nominal(paper, workspace):
    nominal = size_actuators(paper, workspace).table()
    every = size_actuators(paper, workspace, over="all")
    assert every.poses == 45 * len(workspace.points)
    for case, (up, lo) in every.table().items():
        assert up >= nominal[case][0] and lo >= nominal[case][1]


def test_gravity_adds_to_the_external_torque(paper, workspace):
    masses = ph.MassModel(plate=0.3, l1=0.05, l2=0.08, l3=0.06, l4=0.03, l5=0.04)
    poses = _sample_poses(workspace, 6, seed=2)
    t = actuator_torques(paper, poses, masses=masses)
    assert np.abs(t.gravity).max() > 1e-3
    np.testing.assert_allclose(t.required, np.abs(t.gravity)[:, None, :] + t.external, rtol=1e-12)
    loaded = size_actuators(paper, workspace, masses=masses).table()
    free = size_actuators(paper, workspace).table()
    assert all(loaded[c][m] >= free[c][m] for c in free for m in (0, 1))


def test_bad_options_are_named(paper, workspace):
    with pytest.raises(ValueError, match="over"):
        size_actuators(paper, workspace, over="sometimes")
    with pytest.raises(ValueError, match="force"):
        size_actuators(paper, workspace, force=-1.0)
    with pytest.raises(ValueError, match="plate"):
        size_actuators(paper, workspace, masses=ph.MassModel(plate=-1.0))


def _assert_brute_force_maximum(paper, got, poses, masses):
    """Each case's upper and lower maximum in `got` is the maximum over the eq (51) torques of
    every pose, taken here in NumPy, at the pose and leg it names."""
    req = actuator_torques(paper, poses, masses=masses).required  # (N, 3, 6)
    ok = np.isfinite(req).all(axis=(1, 2))
    assert got.poses == len(poses) and got.skipped == int((~ok).sum())
    for c, case in enumerate(got.cases()):
        for group, motors in ((case.upper, [0, 2, 4]), (case.lower, [1, 3, 5])):
            r = req[ok][:, c][:, motors]
            assert group.torque == pytest.approx(r.max(), rel=1e-12)
            k, m = np.unravel_index(np.argmax(r), r.shape)
            np.testing.assert_allclose(group.pose, poses[ok][k], atol=1e-15)
            assert group.leg == m + 1


def test_size_actuators_at_is_the_brute_force_maximum_of_actuator_torques(paper, workspace):
    """size_actuators_at (the core's maximisation) and size_actuators(over="all") (the core's
    on the workspace handle) against the maximum over the eq (51) torques of every pose, taken
    here in NumPy."""
    from parahaptic.sizing import SizingSettings, size_actuators_at

    masses = ph.MassModel(plate=0.2, l1=0.05)
    settings = SizingSettings(mass=masses)
    pts = workspace.points[::7]
    ori = ph.OrientationBox(0.3, 0.5, 2, 3).samples()
    got = size_actuators_at(paper, pts, ori, settings)
    _assert_brute_force_maximum(paper, got, np.array([[*p, *a] for p in pts for a in ori]), masses)
    assert got.masses == masses and got.over == "nominal"
    every = size_actuators(paper, workspace, masses=masses, over="all")
    samples = workspace.orientations.samples()
    poses = np.array([[*p, *a] for p in workspace.points for a in samples])
    _assert_brute_force_maximum(paper, every, poses, masses)
    assert every.over == "all"
