"""Bad input gets a clear error; NaN and huge poses are unreachable, never a crash."""

import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import parahaptic as ph

ARGS = dict(l1=0.0893, l3=0.1335, l4=0.0551, l5=0.098, r_t=0.0377, r_b2=0.05, h_b=0.05)


@pytest.mark.parametrize("name", [*ARGS, "r_b1", "l12"])
@pytest.mark.parametrize(
    "value, shown",
    [(0.0, "0 m"), (-0.01, "-0.01 m"), (float("nan"), "NaN m"), (float("inf"), "inf m")],
)
def test_design_error_names_parameter_and_value(name, value, shown):
    with pytest.raises(
        ph.DesignError, match=rf"invalid design: {name} = {shown}, expected a finite"
    ):
        ph.Design(**{**ARGS, name: value})


def test_l2_must_be_positive():
    with pytest.raises(ph.DesignError, match=r"l2 = -0.01.*l2 = l12 - l1 > 0"):
        ph.Design(**{**ARGS, "l1": 0.26})
    assert issubclass(ph.DesignError, ValueError)


def test_lower_motor_is_checked():
    with pytest.raises(ValueError, match="lower_motor must be 'vertical' or 'horizontal'"):
        ph.Device(ph.Design.paper(), lower_motor="diagonal")


@pytest.mark.parametrize(
    "bad, message",
    [
        (np.zeros((3, 5)), r"poses must have shape \(N, 6\) or \(6,\), got \(3, 5\)"),
        (np.zeros((2, 3, 6)), r"got \(2, 3, 6\)"),
        (np.zeros(4), r"got \(4,\)"),
        (np.array([["a"] * 6]), "real numeric array, got dtype <U1"),
    ],
)
def test_wrong_shape_or_dtype(paper, bad, message):
    for call in (paper.ik, paper.jacobian, paper.indices, paper.evaluate, paper.singularities):
        with pytest.raises(ValueError, match=message):
            call(bad)


def test_fk_shapes(paper):
    with pytest.raises(ValueError, match=r"theta5 must have shape \(N, 3\)"):
        paper.fk(np.zeros((2, 6)), np.zeros((2, 4)))
    with pytest.raises(ValueError, match="same number of rows, got 2 and 3"):
        paper.fk(np.zeros((2, 6)), np.zeros((3, 3)))


def test_single_pose_drops_batch_axis(paper):
    assert paper.ik(ph.HOME).q_a.shape == (6,)
    assert paper.ik([ph.HOME]).q_a.shape == (1, 6)
    assert paper.jacobian(ph.HOME).shape == (6, 6)
    assert paper.ik(np.array(ph.HOME, dtype=np.int64) * 0).q_a.shape == (6,)


def test_unreachable_rows_are_nan_with_flags(paper):
    poses = np.array([ph.HOME, [0, 0, 1.0, 0, 0, 0], [np.nan] * 6, [1e300] * 6])
    ik = paper.ik(poses)
    np.testing.assert_array_equal(ik.reachable, [True, False, False, False])
    assert np.isnan(ik.q_a[1:]).all() and np.isfinite(ik.q_a[0]).all()
    assert not ik.chain_reach[1].any()
    ix = paper.indices(poses)
    assert np.isnan(ix.isotropy[1:]).all()


def test_pickle_round_trip(paper):
    again = pickle.loads(pickle.dumps(paper))
    assert again == paper
    np.testing.assert_array_equal(again.ik(ph.HOME).q_a, paper.ik(ph.HOME).q_a)


def test_statics_duality(paper):
    poses = np.array([ph.HOME, [0.02, -0.01, 0.16, 0.1, -0.05, 0.2]])
    G = paper.jacobian(poses)
    t = np.array([[1, 2, 3, 4, 5, 6], [0.1, -0.2, 0.3, -0.4, 0.5, -0.6]], float)
    np.testing.assert_allclose(paper.statics(poses, t), np.einsum("nji,nj->ni", G, t))


@settings(max_examples=200, deadline=None)
@given(hnp.arrays(np.float64, (8, 6), elements=st.floats(allow_nan=True, allow_infinity=True)))
def test_any_pose_batch_is_safe(poses):
    dev = ph.Device(ph.Design.paper())
    ev = dev.evaluate(poses)
    ok = np.isfinite(ev.q_a).all(axis=1)
    assert (ev.indices.isotropy[ok] >= 0).all() and (ev.indices.isotropy[ok] <= 1).all()
    assert np.isnan(ev.indices.isotropy[~ok]).all()
    fk = dev.fk(np.nan_to_num(poses), np.nan_to_num(poses[:, :3]))
    assert np.isfinite(fk.pose[fk.valid]).all()


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=9, max_size=9))
def test_any_design_is_valid_or_a_design_error(values):
    try:
        d = ph.Design(*values)
    except ph.DesignError as e:
        assert "invalid design" in str(e)
    else:
        assert d.l2 > 0 and all(v > 0 for v in d.to_dict().values())


def test_batch_rows_match_one_pose_calls(paper):
    """A batch runs four poses per SIMD lane group (lanes.rs); a single pose runs the one-pose
    reference. Row k of a batch is pose k's result, to rounding, NaN where it is NaN."""
    rng = np.random.default_rng(4)
    lo = np.array([-0.14, -0.14, 0.08, -1.0, -1.0, -2.0])
    poses = rng.uniform(lo, -lo * [1, 1, -2.8, 1, 1, 1], size=(203, 6))
    poses[[5, 77]] = ph.HOME
    poses[9, 2] = np.nan
    batch = paper.evaluate(poses)
    ix = paper.indices(poses)
    ok = np.isfinite(batch.det)
    assert 40 < ok.sum() < len(poses)
    for k in range(len(poses)):
        one = paper.evaluate(poses[k])
        assert np.isnan(one.det) == (not ok[k])
        if not ok[k]:
            assert np.isnan(batch.q_a[k]).all() and np.isnan(ix.isotropy[k])
            continue
        np.testing.assert_allclose(batch.q_a[k], one.q_a, rtol=0, atol=1e-12)
        scale = np.abs(one.g_u_a).max()
        np.testing.assert_allclose(batch.g_u_a[k], one.g_u_a, rtol=0, atol=1e-11 * scale)
        np.testing.assert_allclose(batch.det[k], one.det, rtol=1e-9)
        kappa2 = one.indices.isotropy**-2.0
        for name in (
            "isotropy",
            "isotropy_t",
            "isotropy_r",
            "force_ratio",
            "force_ratio_t",
            "force_ratio_r",
        ):
            b, o = getattr(batch.indices, name)[k], getattr(one.indices, name)
            assert abs(b - o) <= 1e-14 * kappa2 * abs(o), (name, k, b, o)
            assert getattr(ix, name)[k] == b
