"""The device runtime for prototyping: motor-only forward kinematics, wrench → torques, gravity
torques and the servo step.

The real-time path is the Rust core (``parahaptic::runtime``) and its C ABI
(``include/parahaptic.h``); these wrappers call the same code. SI units: poses
``(x, y, z, θx, θy, θz)`` in m and rad, motor angles in the paper's order
``(θ1¹, θ4¹, θ1², θ4², θ1³, θ4³)``, wrenches ``(f, m)`` in N and N·m about the plate centre in
the base frame, torques in N·m.

References: model.md §5-6, §9; the paper's eq (3)-(7), (32)-(34).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _core
from .device import _squeeze, as_rows

if TYPE_CHECKING:
    from .device import Device
    from .sizing import MassModel

__all__ = [
    "MotorFk",
    "ServoStep",
    "ServoLoop",
    "fk_motors",
    "torques",
    "gravity_torques",
    "FLAG_WRENCH_LIMITED",
    "FLAG_TORQUE_LIMITED",
    "FLAG_NEAR_SINGULAR",
    "FLAG_COLD_START",
]

#: Bits of :attr:`ServoStep.flags` (the same values as ``PH_FLAG_*`` in the C header).
FLAG_WRENCH_LIMITED = 1
FLAG_TORQUE_LIMITED = 2
FLAG_NEAR_SINGULAR = 4
FLAG_COLD_START = 8


@dataclass(frozen=True)
class MotorFk:
    """Forward kinematics from the six motor angles alone (Newton-Raphson on the closure
    equations, Jacobian G_u^A of eq 32).

    ===========  ========  ==========================================================
    field        shape     meaning
    ===========  ========  ==========================================================
    pose         (N, 6)    last iterate (the solution where ``converged``)
    converged    (N,)      max |q_A^ik(pose) - q_A| <= tolerance
    iterations   (N,)      Newton updates applied
    residual     (N,)      max |q_A^ik(pose) - q_A|, rad (inf: guess unreachable)
    ===========  ========  ==========================================================

    A single input of shape (6,) gives fields without the batch axis.
    """

    pose: NDArray[np.float64]
    converged: NDArray[np.bool_] | bool
    iterations: NDArray[np.uint32] | int
    residual: NDArray[np.float64] | float


def fk_motors(
    device: Device,
    q_a: ArrayLike,
    guess: ArrayLike | None = None,
    *,
    max_iterations: int | None = None,
    tolerance: float | None = None,
) -> MotorFk:
    """Pose from the motor angles ``q_a`` (N, 6) or (6,), warm-started from ``guess`` (same
    shape; default: the home pose). The closure equations have up to 16 solutions: the one
    connected to the guess is found, and ``converged`` says whether one was.
    """
    q, single = as_rows(q_a, 6, "q_a")
    g = None
    if guess is not None:
        g, _ = as_rows(guess, 6, "guess")
        if g.shape[0] == 1 and q.shape[0] > 1:
            g = np.repeat(g, q.shape[0], axis=0)
    out = _core.fk_motors(device._inner, q, g, max_iterations, tolerance)
    pose, conv, iters, res = _squeeze(single, *out)
    if single:
        return MotorFk(pose, bool(conv), int(iters), float(res))
    return MotorFk(pose, conv, iters, res)


def torques(device: Device, poses: ArrayLike, wrenches: ArrayLike) -> NDArray[np.float64]:
    """Motor torques T_A = (G_A^u)ᵀ T_u (eq 34) of wrenches (N, 6) at poses (N, 6) → (N, 6)
    (or (6,) for single inputs). Rows where the pose is unreachable or singular are NaN.
    """
    p, single = as_rows(poses, 6, "poses")
    w, single_w = as_rows(wrenches, 6, "wrenches")
    if p.shape[0] != w.shape[0]:
        if w.shape[0] == 1:
            w = np.repeat(w, p.shape[0], axis=0)
        elif p.shape[0] == 1:
            p = np.repeat(p, w.shape[0], axis=0)
    t, _ok = _core.torques(device._inner, p, w)
    return t[0] if (single and single_w) else t


def _mass_array(mass: MassModel | ArrayLike | None) -> NDArray[np.float64] | None:
    if mass is None:
        return None
    as_tuple = getattr(mass, "as_tuple", None)
    values = as_tuple() if callable(as_tuple) else mass
    arr = np.asarray(values, dtype=np.float64).reshape(-1)
    if arr.shape != (6,):
        raise ValueError(f"mass must be (plate, l1, l2, l3, l4, l5) kg, got shape {arr.shape}")
    return arr


def gravity_torques(
    device: Device, poses: ArrayLike, mass: MassModel | ArrayLike
) -> NDArray[np.float64]:
    """Motor torques T^G that hold the device static against gravity (model.md §9, by virtual
    work) at poses (N, 6) or (6,), for a :class:`parahaptic.MassModel` or
    ``(plate, l1, l2, l3, l4, l5)`` kg. NaN rows where unreachable or singular."""
    p, single = as_rows(poses, 6, "poses")
    m = _mass_array(mass)
    assert m is not None
    t, _ok = _core.gravity_torques(device._inner, p, m)
    return t[0] if single else t


@dataclass(frozen=True)
class ServoStep:
    """One servo step's outputs (``parahaptic::StepOutput``).

    ``status`` is ``"ok"`` or a fault (``"non_finite_input"``, ``"sensor_inconsistent"``,
    ``"motor_fk_not_converged"``, ``"singular"``); on a fault ``torques`` are zero. ``torques``
    are always finite and within the limits. ``flags`` holds ``FLAG_*`` bits.
    """

    status: str
    flags: int
    torques: NDArray[np.float64]
    gravity_torques: NDArray[np.float64]
    wrench: NDArray[np.float64]
    pose: NDArray[np.float64]
    isotropy: float
    wrench_scale: float
    torque_scale: float
    fit_residual: float
    disagreement_position: float
    disagreement_angle: float
    fk_iterations: int

    @property
    def ok(self) -> bool:
        return self.status == "ok"


class ServoLoop:
    """The servo loop of a device: pose from the encoders (motor-only FK warm-started from the
    previous pose, cross-checked against the θ5 sensors), torques for the wanted wrench plus
    gravity compensation, and the safety limits.

    Parameters mirror ``parahaptic::ServoSettings`` (defaults there): ``mass`` a
    :class:`parahaptic.MassModel` or ``(plate, l1, l2, l3, l4, l5)`` kg; ``torque_limits`` (6,)
    N·m; ``max_force`` N; ``max_moment`` N·m; ``isotropy_stop`` / ``isotropy_full`` the
    singularity scaling band; ``use_theta5`` whether the θ5 sensors are fitted.
    """

    def __init__(
        self,
        device: Device,
        mass: MassModel | ArrayLike | None = None,
        *,
        use_theta5: bool = True,
        torque_limits: ArrayLike | None = None,
        max_force: float = 20.0,
        max_moment: float = 1.0,
        isotropy_stop: float | None = None,
        isotropy_full: float | None = None,
        isotropy_exact: bool = False,
        gravity_compensation: bool = True,
        max_fit_residual: float | None = None,
        max_disagreement_position: float | None = None,
        max_disagreement_angle: float | None = None,
    ) -> None:
        limits = None
        if torque_limits is not None:
            limits = np.ascontiguousarray(torque_limits, dtype=np.float64).reshape(-1)
        self._inner = _core.ServoLoop(
            device._inner,
            _mass_array(mass),
            use_theta5=use_theta5,
            torque_limits=limits,
            max_force=float(max_force),
            max_moment=float(max_moment),
            isotropy_stop=isotropy_stop,
            isotropy_full=isotropy_full,
            isotropy_exact=isotropy_exact,
            gravity_compensation=gravity_compensation,
            max_fit_residual=max_fit_residual,
            max_disagreement_position=max_disagreement_position,
            max_disagreement_angle=max_disagreement_angle,
        )

    @property
    def torque_limits(self) -> NDArray[np.float64]:
        return np.asarray(self._inner.torque_limits)

    def step(self, q_a: ArrayLike, theta5: ArrayLike, wrench: ArrayLike) -> ServoStep:
        """One step from encoders ``q_a`` (6,), θ5 readings ``theta5`` (3,) and the wanted plate
        wrench ``wrench`` (6,)."""
        d = self._inner.step(
            np.ascontiguousarray(q_a, dtype=np.float64).reshape(-1),
            np.ascontiguousarray(theta5, dtype=np.float64).reshape(-1),
            np.ascontiguousarray(wrench, dtype=np.float64).reshape(-1),
        )
        return ServoStep(**d)

    def run(
        self, q_a: ArrayLike, theta5: ArrayLike, wrenches: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], list[str], NDArray[np.uint32]]:
        """Steps over a recorded trajectory (GIL released): q_a (N, 6), theta5 (N, 3), wrenches
        (N, 6) → (torques (N, 6), poses (N, 6), statuses (N,), flags (N,))."""
        q, _ = as_rows(q_a, 6, "q_a")
        t5, _ = as_rows(theta5, 3, "theta5")
        w, _ = as_rows(wrenches, 6, "wrenches")
        t, p, codes, flags = self._inner.run(q, t5, w)
        names = _core.ServoLoop.status_names()
        return t, p, [names[int(c)] for c in codes], flags

    def reset(self) -> None:
        """Forget the warm start (the next step starts from the sensor FK, or home)."""
        self._inner.reset()
