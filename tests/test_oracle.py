"""The Rust core against the independent NumPy implementation (benches/numpy_model.py) and
against its own properties: FK∘IK, finite differences, the 120° symmetry, Gosselin's planes."""

import numpy as np
import pytest

import parahaptic as ph

import numpy_model as npm
from conftest import random_poses


@pytest.mark.parametrize("lower_motor", ["vertical", "horizontal"])
def test_ik_jacobian_indices_match_numpy_oracle(lower_motor):
    dev = ph.Device(ph.Design.paper(), lower_motor=lower_motor)
    nd = npm.NpDesign()
    poses = random_poses(5000, seed=11)
    ik = dev.ik(poses)
    ref = npm.ik(nd, poses, lower_motor)
    np.testing.assert_array_equal(ik.reachable, ref.reachable)
    assert ik.reachable.mean() > 0.2
    ok = ik.reachable
    np.testing.assert_allclose(ik.q_a[ok], ref.q_a[ok], atol=1e-10)
    np.testing.assert_allclose(ik.passive[ok], ref.passive[ok], atol=1e-9)
    G = dev.jacobian(poses)
    Gref = npm.jacobian(nd, poses, lower_motor)
    assert np.isnan(G[~ok]).all()
    np.testing.assert_allclose(G[ok], Gref[ok], rtol=1e-8, atol=1e-8)
    if lower_motor == "vertical":
        ix = dev.indices(poses)
        ixr = npm.indices(Gref)
        for name in ph.INDEX_NAMES:
            part = {"t": ixr.isotropy_t, "r": ixr.isotropy_r}.get(name[-1], ixr.isotropy)
            _close_to_svd(getattr(ix, name)[ok], getattr(ixr, name)[ok], part[ok])


def _close_to_svd(actual, svd, isotropy):
    """The core takes singular values from Gram matrices: relative accuracy ~ ε / σ_i²."""
    rtol = 1e-9 + 1e-13 / isotropy**2
    assert (np.abs(actual - svd) <= rtol * np.abs(svd)).all()


def test_fk_of_ik_round_trip_both_variants(paper, gosselin):
    for dev in (paper, gosselin):
        poses = random_poses(20000, seed=12)
        ik = dev.ik(poses)
        ok = ik.reachable
        assert ok.sum() >= 10_000
        fk = dev.fk(ik.q_a[ok], ik.theta5[ok])
        assert fk.valid.all()
        assert np.abs(fk.pose[:, :3] - poses[ok, :3]).max() < 1e-9
        R1 = npm.rotation(fk.pose[:, 3:])
        R0 = npm.rotation(poses[ok, 3:])
        assert np.abs(R1 - R0).max() < 1e-9
        assert fk.residual.max() < 1e-9


def test_jacobian_matches_central_differences(paper):
    poses = random_poses(300, seed=13, scale=0.8)
    poses = poses[paper.ik(poses).reachable]
    G = paper.jacobian(poses)
    h = 1e-6
    fd = np.empty_like(G)
    for j in range(6):
        du = np.zeros(6)
        du[j] = h
        plus, minus = _perturb(poses, du), _perturb(poses, -du)
        fd[:, :, j] = (paper.ik(plus).q_a - paper.ik(minus).q_a) / (2 * h)
    scale = np.maximum(np.abs(G).max(axis=(1, 2)), 1.0)
    assert (np.abs(G - fd).max(axis=(1, 2)) / scale).max() < 1e-6


def _perturb(poses: np.ndarray, du: np.ndarray) -> np.ndarray:
    """Poses moved by a twist du = (v, ω) in {B}: R' = exp([ω]x) R."""
    out = poses.copy()
    out[:, :3] += du[:3]
    w = du[3:]
    th = np.linalg.norm(w)
    if th > 0:
        k = w / th
        K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        E = np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K
        R = E @ npm.rotation(poses[:, 3:])
        out[:, 4] = np.arcsin(np.clip(R[:, 0, 2], -1, 1))
        out[:, 3] = np.arctan2(-R[:, 1, 2], R[:, 2, 2])
        out[:, 5] = np.arctan2(-R[:, 0, 1], R[:, 0, 0])
    return out


def test_120_degree_rotation_permutes_legs(paper):
    poses = random_poses(2000, seed=14, scale=0.7)
    poses = poses[paper.ik(poses).reachable]
    a = np.radians(120.0)
    Rz = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    rot = poses.copy()
    rot[:, :3] = poses[:, :3] @ Rz.T
    R = Rz @ npm.rotation(poses[:, 3:]) @ Rz.T
    rot[:, 4] = np.arcsin(np.clip(R[:, 0, 2], -1, 1))
    rot[:, 3] = np.arctan2(-R[:, 1, 2], R[:, 2, 2])
    rot[:, 5] = np.arctan2(-R[:, 0, 1], R[:, 0, 0])
    q0 = paper.ik(poses).q_a.reshape(-1, 3, 2)
    q1 = paper.ik(rot).q_a.reshape(-1, 3, 2)
    np.testing.assert_allclose(q1, np.roll(q0, 1, axis=1), atol=1e-9)
    iso = paper.indices(poses).isotropy
    _close_to_svd(paper.indices(rot).isotropy, iso, iso)


def test_gosselin_isotropy_vanishes_on_planes_through_r_m(paper, gosselin):
    s = np.linspace(-0.08, 0.08, 9)
    for m in range(3):
        phi = np.radians(120.0 * m)
        poses = np.zeros((s.size, 6))
        poses[:, 0] = s * np.cos(phi)
        poses[:, 1] = s * np.sin(phi)
        poses[:, 2] = 0.15
        assert np.nanmax(gosselin.indices(poses).isotropy) < 1e-6
        assert gosselin.singularities(poses).parallel.all()
        assert paper.indices(poses).isotropy.min() > 1e-2
        assert not paper.singularities(poses).parallel.any()
    # Off the planes the variant is regular (if poor): isotropy grows away from the planes.
    off = np.array([[0.02, 0.03, 0.15, 0, 0, 0], [0.0, 0.05, 0.15, 0, 0, 0]])
    iso = gosselin.indices(off).isotropy
    assert (iso > 1e-4).all() and iso[1] > iso[0]
