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

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _core
from .device import Device, MassModel, MotorFk, MotorFkSettings, as_mass, as_rows, as_vector

__all__ = [
    "MotorFk",
    "MotorFkSettings",
    "ServoSettings",
    "ServoStep",
    "ServoLoop",
    "fk_motors",
    "torques",
    "gravity_torques",
    "STATUS_NAMES",
    "FLAG_WRENCH_LIMITED",
    "FLAG_TORQUE_LIMITED",
    "FLAG_NEAR_SINGULAR",
    "FLAG_COLD_START",
    "FLAG_PEAK_TORQUE",
]

#: Bits of :attr:`ServoStep.flags` (``parahaptic::StepFlags``; ``PH_FLAG_*`` in the C header).
FLAG_WRENCH_LIMITED: int = _core.FLAG_WRENCH_LIMITED
FLAG_TORQUE_LIMITED: int = _core.FLAG_TORQUE_LIMITED
FLAG_NEAR_SINGULAR: int = _core.FLAG_NEAR_SINGULAR
FLAG_COLD_START: int = _core.FLAG_COLD_START
FLAG_PEAK_TORQUE: int = _core.FLAG_PEAK_TORQUE

#: The status names, indexed by the status codes of :meth:`ServoLoop.run`.
STATUS_NAMES: tuple[str, ...] = _core.STATUS_NAMES

#: Settings of the servo step (``parahaptic::ServoSettings``), frozen, defaults from the core.
ServoSettings = _core.ServoSettings

#: One servo step's outputs (``parahaptic::StepOutput``): ``status`` is ``"ok"`` or a fault
#: (``"non_finite_input"``, ``"sensor_inconsistent"``, ``"motor_fk_not_converged"``,
#: ``"singular"``, ``"pose_lost"``, ``"not_sensed"``: :meth:`ServoLoop.actuate` with no
#: sense since creation, :meth:`ServoLoop.reset` or :meth:`ServoLoop.set_pose`); on a fault
#: ``torques`` are zero; ``ok``; ``flags`` (``FLAG_*`` bits); ``torques``,
#: ``gravity_torques``, ``wrench``, ``pose`` (6,); ``isotropy``, ``wrench_scale``,
#: ``torque_scale``, ``fit_residual``, ``disagreement_position``, ``disagreement_angle``,
#: ``fk_iterations``.
ServoStep = _core.ServoStep


def fk_motors(
    device: Device,
    q_a: ArrayLike,
    guess: ArrayLike | None = None,
    *,
    max_iterations: int | None = None,
    tolerance: float | None = None,
    settings: MotorFkSettings | None = None,
) -> MotorFk:
    """Pose from the motor angles ``q_a`` (N, 6) or (6,), warm-started from ``guess`` (same
    shape, or one pose for all; default: the home pose). The closure equations have up to 16
    solutions: the one connected to the guess is found, and ``converged`` says whether one was.
    ``settings`` (:class:`MotorFkSettings`, defaults from the core) with ``max_iterations`` and
    ``tolerance`` overriding its fields when given. Same as :meth:`Device.fk_motors`.
    """
    st = settings or MotorFkSettings()
    changes: dict[str, float | int] = {}
    if max_iterations is not None:
        changes["max_iterations"] = max_iterations
    if tolerance is not None:
        changes["tolerance"] = tolerance
    return device.fk_motors(q_a, guess, st.replace(**changes) if changes else st)


def torques(device: Device, poses: ArrayLike, wrenches: ArrayLike) -> NDArray[np.float64]:
    """Motor torques T_A = (G_A^u)ᵀ T_u (eq 34) of wrenches (N, 6) at poses (N, 6) → (N, 6)
    (or (6,) for single inputs; one pose or one wrench is repeated for the other's rows). Rows
    where the pose is unreachable or singular are NaN. Same as :meth:`Device.torques`.
    """
    return device.torques(poses, wrenches)


def gravity_torques(
    device: Device, poses: ArrayLike, mass: MassModel | _core.Masses | ArrayLike
) -> NDArray[np.float64]:
    """Motor torques T^G that hold the device static against gravity (model.md §9, by virtual
    work) at poses (N, 6) or (6,), for a :class:`parahaptic.MassModel` or
    ``(plate, l1, l2, l3, l4, l5)`` kg. NaN rows where unreachable or singular. Same as
    :meth:`Device.gravity_torques`."""
    return device.gravity_torques(poses, mass)


class ServoLoop:
    """The servo loop of a device: pose from the encoders (motor-only FK warm-started from the
    previous pose, cross-checked against the θ5 sensors), torques for the wanted wrench plus
    gravity compensation, and the safety limits.

    By default the loop runs on the device's own physical data (``device.physical``, the core's
    ``Servo::for_device``): gravity compensation from ``device.physical.masses`` and the limits
    of ``device.physical.servo_settings()`` (the core's ``ServoSettings::for_physical``): the
    motors' continuous torques at the joint as ``torque_limits`` and their peak torques as
    ``peak_torque_limits``, used for at most ``peak_steps`` steps (0 by default: continuous
    only); Table 4's 5 / 15 N·m for a motor without a rating (the paper's idealisation).

    ``mass`` a :class:`parahaptic.MassModel`, a :class:`parahaptic.Masses` or
    ``(plate, l1, l2, l3, l4, l5)`` kg instead of the device's masses; ``settings`` a
    :class:`ServoSettings` instead of the device's. The keywords override the settings' fields
    of the same names: ``torque_limits`` (6,) N·m; ``peak_torque_limits`` (6,) N·m (an entry
    below its ``torque_limits`` entry counts as that entry); ``peak_steps`` steps; ``max_force`` N;
    ``max_moment`` N·m; ``isotropy_stop`` / ``isotropy_full`` the singularity scaling band;
    ``use_theta5`` whether the θ5 sensors are fitted; and the others of :class:`ServoSettings`.

    Guarantee: a step is never ``"ok"`` at a pose other than the one continuously connected to
    the trusted start. Without θ5 sensors that start is the homing pose (at creation and after
    :meth:`reset`) or the pose given to :meth:`set_pose`; an assembly-mode change, a pose jump
    beyond ``max_pose_step_position`` / ``max_pose_step_angle`` or a lost motor-only FK is
    ``"pose_lost"`` with zero torque until re-seeded (README, "Assembly-mode guarantee").
    """

    def __init__(
        self,
        device: Device,
        mass: MassModel | _core.Masses | ArrayLike | None = None,
        *,
        settings: ServoSettings | None = None,
        use_theta5: bool | None = None,
        torque_limits: ArrayLike | None = None,
        peak_torque_limits: ArrayLike | None = None,
        peak_steps: int | None = None,
        max_force: float | None = None,
        max_moment: float | None = None,
        isotropy_stop: float | None = None,
        isotropy_full: float | None = None,
        isotropy_exact: bool | None = None,
        gravity_compensation: bool | None = None,
        max_fit_residual: float | None = None,
        max_disagreement_position: float | None = None,
        max_disagreement_angle: float | None = None,
    ) -> None:
        changes: dict[str, object] = {
            "use_theta5": use_theta5,
            "peak_steps": peak_steps,
            "max_force": max_force,
            "max_moment": max_moment,
            "isotropy_stop": isotropy_stop,
            "isotropy_full": isotropy_full,
            "isotropy_exact": isotropy_exact,
            "gravity_compensation": gravity_compensation,
            "max_fit_residual": max_fit_residual,
            "max_disagreement_position": max_disagreement_position,
            "max_disagreement_angle": max_disagreement_angle,
        }
        if not isinstance(device, Device):
            raise TypeError(f"device must be a parahaptic.Device, got {type(device).__name__}")
        base = settings or device.physical.servo_settings()
        if torque_limits is not None:
            limits = as_vector(torque_limits, 6, "torque_limits")
            changes["torque_limits"] = tuple(float(v) for v in limits)
        if peak_torque_limits is not None:
            peak = as_vector(peak_torque_limits, 6, "peak_torque_limits")
            changes["peak_torque_limits"] = tuple(float(v) for v in peak)
        st = base.replace(**{k: v for k, v in changes.items() if v is not None})
        m = device.physical.masses.mass_model() if mass is None else as_mass(mass)
        self._inner = _core.ServoLoop(device._inner, m, st)

    @property
    def settings(self) -> _core.ServoSettings:
        return self._inner.settings

    @property
    def mass(self) -> _core.MassModel:
        return self._inner.mass

    @property
    def torque_limits(self) -> NDArray[np.float64]:
        return np.asarray(self._inner.torque_limits)

    def step(self, q_a: ArrayLike, theta5: ArrayLike, wrench: ArrayLike) -> _core.ServoStep:
        """One step from encoders ``q_a`` (6,), θ5 readings ``theta5`` (3,) and the wanted plate
        wrench ``wrench`` (6,)."""
        return self._inner.step(
            as_vector(q_a, 6, "q_a"), as_vector(theta5, 3, "theta5"), as_vector(wrench, 6, "wrench")
        )

    def sense(self, q_a: ArrayLike, theta5: ArrayLike) -> _core.ServoStep:
        """First half of a step (the C ABI's ``ph_servo_sense``): the pose from encoders
        ``q_a`` (6,) and θ5 readings ``theta5`` (3,), zero torques. A renderer computes its
        wrench from the returned ``pose`` and then calls :meth:`actuate`."""
        return self._inner.sense(as_vector(q_a, 6, "q_a"), as_vector(theta5, 3, "theta5"))

    def actuate(self, wrench: ArrayLike) -> _core.ServoStep:
        """Second half of a step (``ph_servo_actuate``): torques for ``wrench`` (6,) at the
        pose of the last :meth:`sense`; zero torques with that sense's status if it failed."""
        return self._inner.actuate(as_vector(wrench, 6, "wrench"))

    def run(
        self, q_a: ArrayLike, theta5: ArrayLike, wrenches: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], list[str], NDArray[np.uint32]]:
        """Steps over a recorded trajectory (GIL released): q_a (N, 6), theta5 (N, 3), wrenches
        (N, 6) → (torques (N, 6), poses (N, 6), statuses (N,), flags (N,))."""
        q, _ = as_rows(q_a, 6, "q_a")
        t5, _ = as_rows(theta5, 3, "theta5")
        w, _ = as_rows(wrenches, 6, "wrenches")

        t, p, codes, flags = self._inner.run(q, t5, w)
        return t, p, [STATUS_NAMES[int(c)] for c in codes], flags

    def reset(self) -> None:
        """Forget the warm start: the next step starts from the sensor FK, or without θ5
        sensors from the homing pose (call it with the device there). Clears a latched
        ``"pose_lost"``."""
        self._inner.reset()

    def set_pose(self, pose: ArrayLike) -> None:
        """Re-seed at a known pose (6,) (m, rad): the trusted start of the next steps without
        θ5 sensors. Clears a latched ``"pose_lost"`` and forgets the last sense (``actuate``
        answers ``"not_sensed"`` until the next ``sense``). ``ValueError`` naming why for a
        non-finite, unreachable or singular pose (the loop unchanged)."""
        self._inner.set_pose(as_vector(pose, 6, "pose"))
