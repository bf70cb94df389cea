"""Dexterous workspace (eq 35-36), global indices and the largest orientation box (model.md §7)."""

from __future__ import annotations

import warnings
from math import radians

import numpy as np
import pytest

import parahaptic as ph
from parahaptic.workspace import _dexterous_at

import numpy_model as npm

SMALL_BOX = ((-0.1, 0.1), (-0.1, 0.1), (0.1, 0.2))


def _quiet_ws(dev, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ph.BoxTooSmallWarning)
        return ph.dexterous_workspace(dev, **kw)


@pytest.mark.parametrize(
    "orientations",
    [ph.OrientationBox(0.0, 0.0, 1, 1), ph.OrientationBox(radians(10), 0.0, 3, 1)],
    ids=["nominal", "tilt10"],
)
def test_volume_converges_as_the_step_shrinks(paper, orientations):
    vols = [
        _quiet_ws(paper, step=h, box=SMALL_BOX, orientations=orientations).volume
        for h in (0.02, 0.01, 0.005)
    ]
    d1, d2 = abs(vols[1] - vols[0]), abs(vols[2] - vols[1])
    assert d2 < d1, vols
    # first-order convergence of a node count: each halving of the step halves the change
    assert 1.5 < d1 / d2 < 3.0, vols
    # the Richardson limit is within 10 % of the finest grid
    limit = vols[2] + (vols[2] - vols[1])
    assert abs(vols[2] - limit) < 0.1 * limit


def _rotate_pose_about_z(pose: np.ndarray, angle: float) -> np.ndarray:
    """p' = Rz p, R' = Rz R Rzᵀ with R = Rot(x) Rot(y) Rot(z) (eq 2); angles back from R'."""
    x, y, z, ax, ay, az = pose

    def rot(axis, a):
        c, s = np.cos(a), np.sin(a)
        m = {
            "x": [[1, 0, 0], [0, c, -s], [0, s, c]],
            "y": [[c, 0, s], [0, 1, 0], [-s, 0, c]],
            "z": [[c, -s, 0], [s, c, 0], [0, 0, 1]],
        }[axis]
        return np.array(m)

    r = rot("x", ax) @ rot("y", ay) @ rot("z", az)
    rz = rot("z", angle)
    r2 = rz @ r @ rz.T
    p2 = rz @ np.array([x, y, z])
    ty = np.arcsin(np.clip(r2[0, 2], -1, 1))
    tx = np.arctan2(-r2[1, 2], r2[2, 2])
    tz = np.arctan2(-r2[0, 1], r2[0, 0])
    return np.array([*p2, tx, ty, tz])


def test_local_indices_are_invariant_under_the_120_degree_symmetry(paper):
    ws = ph.dexterous_workspace(paper, step=0.02)
    rng = np.random.default_rng(3)
    pts = ws.points[rng.choice(len(ws.points), 40, replace=False)]
    angles = rng.uniform(-0.4, 0.4, size=(40, 3))
    poses = np.column_stack([pts, angles])
    base = paper.indices(poses)
    for turn in (2 * np.pi / 3, 4 * np.pi / 3):
        rotated = np.array([_rotate_pose_about_z(p, turn) for p in poses])
        ix = paper.indices(rotated)
        for name in ph.INDEX_NAMES:
            np.testing.assert_allclose(getattr(ix, name), getattr(base, name), rtol=1e-8)


def test_dexterity_is_invariant_under_the_120_degree_symmetry(paper):
    # With no tilt the orientation samples (pure twists) map onto themselves under Rz.
    ob = ph.OrientationBox(0.0, radians(60), 1, 5)
    ws = _quiet_ws(paper, step=0.02, orientations=ob)
    assert 50 < len(ws.points)
    rng = np.random.default_rng(5)
    inside = ws.points[rng.choice(len(ws.points), 15, replace=False)]
    outside = np.array([[0.0, 0.0, 0.02], [0.2, 0.0, 0.15], [0.0, 0.0, 0.3], [0.14, 0.1, 0.15]])
    for p, expected in [(q, True) for q in inside] + [(q, False) for q in outside]:
        for turn in (2 * np.pi / 3, 4 * np.pi / 3):
            c, s = np.cos(turn), np.sin(turn)
            q = (c * p[0] - s * p[1], s * p[0] + c * p[1], p[2])
            assert _dexterous_at(paper, q, ob, "paper", 1e-3, 0.15) is expected, (p, turn)


def _turn(points: np.ndarray, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    x, y = points[:, 0], points[:, 1]
    return np.column_stack([c * x - s * y, s * x + c * y, points[:, 2]])


def test_workspace_point_set_maps_onto_itself_under_the_120_degree_turns_and_the_mirror(paper):
    # With no tilt the orientation samples (pure twists, symmetric in ±θz) map onto themselves
    # under Rz and under the mirror y -> -y, so the dexterous set must too. A turned grid node is
    # not a grid node, so each turned point is tested by itself (brute force, per point).
    ob = ph.OrientationBox(0.0, radians(90), 1, 5)
    ws = _quiet_ws(paper, step=0.02, orientations=ob)
    pts = ws.points
    assert 50 < len(pts) and not ws.touches_box
    # mirror y -> -y (leg 1 on +x is a symmetry plane): a grid node again, compare the sets
    key = {tuple(np.round(p, 6)) for p in pts}
    assert all(tuple(np.round(p, 6)) in key for p in pts * np.array([1, -1, 1]))
    assert pts[:, 1].min() < 0 < pts[:, 1].max()
    # every dexterous node, turned by ±120°, is dexterous ...
    for turn in (2 * np.pi / 3, 4 * np.pi / 3):
        for q in _turn(pts, turn):
            assert _dexterous_at(paper, q, ob, "paper", 1e-3, 0.15), (q, turn)
    # ... and the grid nodes around the set that are not dexterous stay not dexterous
    # (both directions: the set maps onto itself, not into a larger one)
    inside = np.zeros(ws.grid_shape, dtype=bool)
    inside[tuple(ws.nodes.T)] = True
    near = inside.copy()
    for axis in range(3):
        for shift in (-2, -1, 1, 2):
            near |= np.roll(inside, shift, axis=axis)  # the set is far from the box's faces
    idx = np.argwhere(near & ~inside)
    outside = np.array(ws.box)[:, 0] + idx * ws.step
    for q in outside:  # the premise: these grid nodes are not dexterous
        assert not _dexterous_at(paper, q, ob, "paper", 1e-3, 0.15), q
    assert len(outside) > 50
    for turn in (2 * np.pi / 3, 4 * np.pi / 3):
        for q in _turn(outside, turn):
            assert not _dexterous_at(paper, q, ob, "paper", 1e-3, 0.15), (q, turn)


def test_strict_is_a_subset_of_paper(paper):
    ob = ph.OrientationBox(radians(20), radians(40))
    p = ph.dexterous_workspace(paper, step=0.02, orientations=ob)
    s = ph.dexterous_workspace(paper, step=0.02, orientations=ob, criterion="strict")
    assert 0 < len(s.points) < len(p.points)
    keys = {tuple(np.round(q, 9)) for q in p.points}
    assert all(tuple(np.round(q, 9)) in keys for q in s.points)
    assert s.volume < p.volume


def test_strict_full_box_is_empty_as_model_md_says(paper):
    s = ph.dexterous_workspace(paper, step=0.02, criterion="strict")
    assert len(s.points) == 0 and s.volume == 0.0


def _oracle_dexterous(points: np.ndarray, min_isotropy: float = 1e-3) -> tuple[np.ndarray, ...]:
    """Criterion `paper` (model.md §7) by the independent NumPy model: every one of the
    3 × 3 × 5 samples of the box (eq 36, corners included) reaches and has σ_i ≥ σ_min.
    Returns (dexterous per point, mean σ_i per point, mean σ_F per point)."""
    tilt, twist = np.radians(45.0), np.radians(90.0)
    samples = np.array(
        [
            (ax, ay, az)
            for ax in np.linspace(-tilt, tilt, 3)
            for ay in np.linspace(-tilt, tilt, 3)
            for az in np.linspace(-twist, twist, 5)
        ]
    )
    n, m = len(points), len(samples)
    poses = np.column_stack([np.repeat(points, m, axis=0), np.tile(samples, (n, 1))])
    d = npm.NpDesign()
    ik = npm.ik(d, poses)
    ix = npm.indices(npm.jacobian(d, poses))
    iso = np.where(ik.reachable, ix.isotropy, np.nan).reshape(n, m)
    ok = np.all(np.nan_to_num(iso, nan=-1.0) >= min_isotropy, axis=1)
    return ok, iso.mean(axis=1), ix.force_ratio.reshape(n, m).mean(axis=1)


def test_default_workspace_pins_the_current_numbers(paper):
    # Regression pins: the code's own output at the defaults (model.md §7), so a change shows.
    # The independent check is the test below (the NumPy oracle on the set and its boundary).
    ws = ph.dexterous_workspace(paper)
    assert len(ws.points) == 650
    assert ws.volume == pytest.approx(6.5e-4)
    assert ws.extent.max_width == pytest.approx(0.24)
    assert ws.extent.z == pytest.approx((0.11, 0.19))
    assert ws.global_indices.isotropy == pytest.approx(0.0219, abs=5e-5)
    assert ws.global_indices.force_ratio == pytest.approx(4.88, abs=0.01)
    assert not ws.touches_box


def test_default_workspace_agrees_with_the_numpy_oracle_on_the_set_and_its_boundary(paper):
    # Brute force with the NumPy model (benches/numpy_model.py, written from model.md alone):
    # every dexterous node is dexterous for it, every grid node next to the set is not, and the
    # global indices (eq 40, 42) are the means of its local ones.
    ws = ph.dexterous_workspace(paper)
    ok, iso, sf = _oracle_dexterous(ws.points)
    assert ok.all(), ws.points[~ok]
    assert ws.global_indices.isotropy == pytest.approx(iso.mean(), rel=1e-9)
    assert ws.global_indices.force_ratio == pytest.approx(sf.mean(), rel=1e-9)
    assert ws.volume == pytest.approx(len(ws.points) * ws.step**3, rel=1e-12)  # eq 35
    inside = np.zeros(ws.grid_shape, dtype=bool)
    inside[tuple(ws.nodes.T)] = True
    near = inside.copy()
    for axis in range(3):
        for shift in (-1, 1):
            near |= np.roll(inside, shift, axis=axis)  # the set does not touch the box
    shell = np.array(ws.box)[:, 0] + np.argwhere(near & ~inside) * ws.step
    assert len(shell) > 300
    ok_shell, _, _ = _oracle_dexterous(shell)
    assert not ok_shell.any(), shell[ok_shell]


def test_home_position_is_dexterous_for_the_paper_design(paper):
    home = (0.0, 0.0, 0.15)
    # strict, on the largest singularity-free box at home
    limit = ph.largest_orientation_box(paper, home)
    assert _dexterous_at(paper, home, limit.box, "strict", 1e-3, 0.15)
    # paper criterion on the paper's full box once σ_min is below home's worst sample
    assert _dexterous_at(paper, home, ph.OrientationBox(), "paper", 5e-4, 0.15)


def test_home_fails_the_default_threshold_by_a_near_singular_sample(paper):
    # Documented in the report: min σ_i over the 45 samples at home is 7.25e-4 < 1e-3.
    s = ph.OrientationBox().samples()
    poses = np.column_stack([np.zeros((45, 2)), np.full(45, 0.15), s])
    iso = paper.indices(poses).isotropy
    assert iso.min() == pytest.approx(7.2534e-4, rel=1e-3)  # regression pin
    # independent: the NumPy model on the same 45 samples (eq 36 box, corners included)
    ok, _, _ = _oracle_dexterous(np.array([[0.0, 0.0, 0.15]]))
    oracle = npm.indices(npm.jacobian(npm.NpDesign(), poses)).isotropy
    assert oracle.min() == pytest.approx(iso.min(), rel=1e-9) and not ok[0]
    assert not _dexterous_at(paper, (0, 0, 0.15), ph.OrientationBox(), "paper", 1e-3, 0.15)


def test_box_too_small_warns(paper):
    with pytest.warns(ph.BoxTooSmallWarning):
        ws = ph.dexterous_workspace(
            paper,
            step=0.01,
            box=((-0.02, 0.02), (-0.02, 0.02), (0.14, 0.16)),
            orientations=ph.OrientationBox(radians(5), radians(5)),
        )
    assert ws.touches_box and ws.grid_shape == (5, 5, 3) and len(ws.points) == 75
    with warnings.catch_warnings():
        warnings.simplefilter("error", ph.BoxTooSmallWarning)
        assert not ph.dexterous_workspace(paper, step=0.02).touches_box


def test_largest_orientation_box_at_home(paper):
    lim = ph.largest_orientation_box(paper, (0.0, 0.0, 0.15), tolerance=1e-3)
    assert lim.dexterous_at_nominal
    # regression pins (the code's own output); the independent check follows
    assert lim.scale == pytest.approx(0.578, abs=2e-3)
    assert np.degrees(lim.tilt) == pytest.approx(33.8, abs=0.2)
    assert np.degrees(lim.twist) == pytest.approx(80.8, abs=0.2)
    # just above the limit the strict criterion fails
    base = lim.base
    above = ph.OrientationBox((lim.scale + 3e-3) * base.tilt, (lim.scale + 3e-3) * base.twist)
    assert not _dexterous_at(paper, (0, 0, 0.15), above, "strict", 1e-3, 0.15)
    # independent, by the NumPy model: on the box's samples at the scale found every pose
    # reaches with σ_i ≥ 1e-3 and det G_u^A of the home sign; 3e-3 above, some sample fails
    d = npm.NpDesign()
    home_det = np.linalg.det(npm.jacobian(d, np.array([[0, 0, 0.15, 0, 0, 0]])))[0]

    def strict_ok(box: ph.OrientationBox) -> bool:
        s = box.samples()
        poses = np.column_stack([np.zeros((len(s), 2)), np.full(len(s), 0.15), s])
        g = npm.jacobian(d, poses)
        iso = npm.indices(g).isotropy
        det = np.linalg.det(g)
        reach = npm.ik(d, poses).reachable
        return bool(np.all(reach & (iso >= 1e-3) & (np.sign(det) == np.sign(home_det))))

    assert strict_ok(lim.box)
    assert not strict_ok(above)


def test_largest_orientation_box_outside_reach_is_zero(paper):
    lim = ph.largest_orientation_box(paper, (0.0, 0.0, 0.4))
    assert not lim.dexterous_at_nominal and lim.scale == 0.0


def test_orientation_schemes_axes_explicit_and_grid_inclusion() -> None:
    """The axes scheme is each angle alone (checked against the grid's samples with at most one
    non-zero angle); explicit samples equal to it give the same workspace; every axes sample is
    a grid sample, so the grid workspace lies inside the axes workspace."""
    grid, axes = ph.OrientationBox(), ph.OrientationBox(scheme="axes")
    g = grid.samples()
    want = {tuple(np.round(r, 12)) for r in g if np.count_nonzero(r) <= 1}
    assert {tuple(np.round(r, 12)) for r in axes.samples()} == want
    assert len(axes.samples()) == 9 and axes.scheme == "axes" and grid.scheme == "grid"
    explicit = ph.OrientationBox(samples=axes.samples())
    assert explicit.scheme == "explicit" and explicit == ph.OrientationBox(**explicit.to_dict())
    paper = ph.Device(ph.Design.paper())
    wg = ph.dexterous_workspace(paper, step=0.02, orientations=grid)
    wa = ph.dexterous_workspace(paper, step=0.02, orientations=axes)
    we = ph.dexterous_workspace(paper, step=0.02, orientations=explicit)
    assert len(wa.points) > len(wg.points) > 0
    assert {tuple(n) for n in wg.nodes} <= {tuple(n) for n in wa.nodes}
    np.testing.assert_array_equal(we.nodes, wa.nodes)
    for bad, word in [
        (lambda: ph.OrientationBox(scheme="diagonal"), "scheme"),
        (lambda: ph.OrientationBox(scheme="axes", samples=[[0, 0, 0]]), "scheme"),
        (lambda: ph.OrientationBox(scheme="explicit"), "samples"),
        (lambda: ph.OrientationBox(samples=[[np.nan, 0, 0]]), "samples"),
    ]:
        with pytest.raises(ValueError, match=word):
            bad()
