"""The reused output buffers (crates/parahaptic-py/src/buffers.rs): a batch call's results do not
depend on what its buffers held before.

Each call runs first on reachable poses (filling the buffers with finite values), then, on the
same buffers, on a mix with unreachable, non-finite and singular rows; the result must equal the
same call on fresh (zeroed) memory after ``release_buffers()``. A call that left any element
unwritten would show the first call's values there instead of zeros."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

import parahaptic as ph

#: Rows enough for a (N, 6) float64 output to reach the pool's 1 MiB floor.
N = 24_000

DEV = ph.Device.paper()


def _poses(seed: int, mixed: bool) -> np.ndarray:
    rng = np.random.default_rng(seed)
    lo = np.array([-0.03, -0.03, 0.13, -0.2, -0.2, -0.3])
    hi = -lo + np.array([0, 0, 0.30, 0, 0, 0])
    p = rng.uniform(lo, hi, size=(N, 6))
    if mixed:
        p[::7, 2] = 0.6  # out of reach
        p[3::11] = np.nan
        p[5::13] = ph.HOME  # the symmetric home pose (repeated eigenvalues: off the lanes)
    return p


REACHABLE, MIXED = _poses(1, False), _poses(2, True)
assert np.all(DEV.ik(REACHABLE).reachable)


def _arrays(result: object) -> list[np.ndarray]:
    if isinstance(result, np.ndarray):
        return [result]
    if isinstance(result, tuple):
        return [a for r in result for a in _arrays(r)]
    fields = getattr(result, "__dataclass_fields__", {})
    return [a for name in fields for a in _arrays(getattr(result, name))]


def _pooled(a: np.ndarray) -> bool:
    """The array is (a view of) an array on a pooled buffer."""
    base: object = a
    while isinstance(base, np.ndarray):
        base = base.base
    return type(base).__name__ == "Buffer"


def _ik_of(poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    ik = DEV.ik(poses)
    return ik.q_a, ik.theta5


_Q_REACH, _T5_REACH = _ik_of(REACHABLE)
_Q_MIXED, _T5_MIXED = _ik_of(MIXED)
_Q_MIXED = np.where(np.isfinite(_Q_MIXED), _Q_MIXED, 3.0)  # unassemblable motor angles
_T5_MIXED = np.where(np.isfinite(_T5_MIXED), _T5_MIXED, 3.0)
_TORQUES = np.random.default_rng(3).normal(size=(N, 6))
_MASS = ph.MassModel(plate=0.2, l1=0.05, l2=0.08, l3=0.06, l4=0.03, l5=0.04)

CALLS: dict[str, Callable[[bool], object]] = {
    "ik": lambda m: DEV.ik(MIXED if m else REACHABLE),
    "fk": lambda m: DEV.fk(*((_Q_MIXED, _T5_MIXED) if m else (_Q_REACH, _T5_REACH))),
    "fk_motors": lambda m: DEV.fk_motors(_Q_MIXED[:N] if m else _Q_REACH),
    "jacobian": lambda m: DEV.jacobian(MIXED if m else REACHABLE),
    "indices": lambda m: DEV.indices(MIXED if m else REACHABLE),
    "evaluate": lambda m: DEV.evaluate(MIXED if m else REACHABLE),
    "singularities": lambda m: DEV.singularities(MIXED if m else REACHABLE),
    "statics": lambda m: DEV.statics(MIXED if m else REACHABLE, _TORQUES),
    "torques": lambda m: DEV.torques(MIXED if m else REACHABLE, _TORQUES),
    "gravity_torques": lambda m: DEV.gravity_torques(MIXED if m else REACHABLE, _MASS),
    "leg_points": lambda m: DEV.leg_points(MIXED if m else REACHABLE),
    "apparent_mass": lambda m: DEV.apparent_mass(MIXED if m else REACHABLE),
    "mass_matrix": lambda m: DEV.mass_matrix(MIXED if m else REACHABLE),
}


@pytest.mark.parametrize("name", sorted(CALLS))
def test_results_do_not_depend_on_the_buffers_history(name: str) -> None:
    call = CALLS[name]
    ph.release_buffers()
    first = call(False)
    assert any(_pooled(a) for a in _arrays(first)), (
        f"{name}: no output on a pooled buffer (the test would prove nothing)"
    )
    del first  # its buffers, full of finite values, go back to the pool
    reused = call(True)
    held = [a.copy() for a in _arrays(reused)]
    del reused
    assert ph.release_buffers() > 0
    fresh = _arrays(call(True))
    assert len(held) == len(fresh)
    for a, b in zip(held, fresh, strict=True):
        np.testing.assert_array_equal(a, b, err_msg=name)


def test_release_buffers_frees_what_was_kept() -> None:
    ph.release_buffers()
    ev = DEV.evaluate(REACHABLE)
    nbytes = ev.g_u_a.nbytes + ev.q_a.nbytes
    del ev
    kept = ph.release_buffers()
    assert kept >= nbytes
    assert ph.release_buffers() == 0


def test_an_array_keeps_its_buffer_alive() -> None:
    """A view outliving the result still reads the result's values (the buffer is not reused
    while any array on it is alive)."""
    ph.release_buffers()
    g = DEV.jacobian(REACHABLE)
    view = g[10:20]
    expected = view.copy()
    del g
    other = DEV.jacobian(MIXED)  # needs a buffer of the same size: must not take g's
    np.testing.assert_array_equal(view, expected)
    assert not np.shares_memory(other, view)
