"""model.md §10 test vectors through the Python API."""

import numpy as np
import pytest

import parahaptic as ph

HOME = np.array(ph.HOME)
GENERAL = np.array([0.020, -0.010, 0.160, *np.radians([10.0, -5.0, 20.0])])


def test_home_joint_angles(paper):
    ik = paper.ik(HOME)
    assert ik.reachable
    np.testing.assert_allclose(np.degrees(ik.q_a[0::2]), 14.977153, atol=1e-6)
    np.testing.assert_allclose(np.degrees(ik.q_a[1::2]), 0.0, atol=1e-9)
    expected = np.radians([112.855443, 0.0, -23.775686, 87.716547])
    np.testing.assert_allclose(ik.passive, np.tile(expected, (3, 1)), atol=1e-8)


def test_home_jacobian_and_indices(paper):
    ev = paper.evaluate(HOME)
    assert ev.det == pytest.approx(23.1256, abs=1e-4)
    ix = ev.indices
    assert ix.isotropy == pytest.approx(0.084144, abs=1e-6)
    assert ix.isotropy_t == pytest.approx(0.306936, abs=1e-6)
    assert ix.isotropy_r == pytest.approx(0.794796, abs=1e-6)
    assert ix.force_ratio == pytest.approx(0.714885, abs=1e-6)
    assert ix.force_ratio_t == pytest.approx(0.195980, abs=1e-6)


def test_general_pose(paper):
    ik = paper.ik(GENERAL)
    np.testing.assert_allclose(
        ik.q_a, [0.295482, -0.009817, 0.527458, -0.001874, 0.366741, -0.146495], atol=1e-6
    )
    th2, th3, th5, th6 = np.degrees(ik.passive[2])
    assert th3 == pytest.approx(12.544862, abs=1e-6)
    assert th5 == pytest.approx(-18.913748, abs=1e-6)
    assert th6 == pytest.approx(88.153784, abs=1e-6)
    ix = paper.indices(GENERAL)
    assert ix.isotropy == pytest.approx(0.066132, abs=1e-6)
    assert ix.isotropy_t == pytest.approx(0.368062, abs=1e-6)
    assert ix.isotropy_r == pytest.approx(0.606454, abs=1e-6)


def test_paper_design_and_bounds():
    d = ph.Design.paper()
    assert d.l2 == pytest.approx(0.1607)
    b = ph.Design.bounds()
    assert list(b) == ["l1", "l3", "l4", "l5", "r_t", "r_b2", "h_b"]
    assert b["l1"] == pytest.approx((0.030, 0.220))
    for name, (lo, hi) in b.items():
        assert lo <= getattr(d, name) <= hi
