"""The exported device inside MuJoCo: loading, the closed chain solved by Newton on MuJoCo's own
constraint residual and Jacobian, and the first-order and static quantities read off the engine.

Symbols: q the engine's ``qpos`` (nq = 25: 18 hinges, the plate's free joint as position and
quaternion), v its velocity (nv = 24; the plate's linear velocity in {B}, its angular velocity
in {T}); r(q) the 18 equality residuals ``efc_pos`` (the connects at C and D), J = ∂r/∂v
``efc_J``; q_A the six motor angles (eq 26-27), u̇ = (v, ω) the plate's twist with ω in {B}
(model.md §1).

References: model.md §4-6, §9, §11; MuJoCo's ``mj_forward``, ``efc_pos``, ``efc_J``,
``mj_integratePos``, ``mj_mulM``, ``qfrc_bias``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._core import rotation as _rotation
from ..device import Device
from .mjcf import JOINT_NAMES, MOTOR_NAMES, SENSOR_NAMES, MjcfSettings, export_mjcf

__all__ = ["EngineModel", "ClosureResult", "load", "euler_xyz"]


def _mujoco() -> Any:
    try:
        import mujoco
    except ImportError:  # pragma: no cover - depends on the environment
        raise ImportError(
            "the MuJoCo engine needs the 'mujoco' package: pip install 'parahaptic[sim]'"
        ) from None
    return mujoco


def rot_xyz(theta: ArrayLike) -> NDArray[np.float64]:
    """R = Rot(x, θx) Rot(y, θy) Rot(z, θz) (eq 2): the core's (``Pose::rotation``)."""
    tx, ty, tz = (float(v) for v in np.asarray(theta, dtype=float).reshape(3))
    return _rotation((tx, ty, tz))


def euler_xyz(r: NDArray[np.float64]) -> NDArray[np.float64]:
    """(θx, θy, θz) of R = Rot(x)Rot(y)Rot(z) (eq 2), θy ∈ [−π/2, π/2]."""
    ty = np.arcsin(np.clip(r[0, 2], -1.0, 1.0))
    tx = np.arctan2(-r[1, 2], r[2, 2])
    tz = np.arctan2(-r[0, 1], r[0, 0])
    return np.array([tx, ty, tz])


@dataclass(frozen=True)
class ClosureResult:
    """Newton on the engine's closure residual: ``converged``, ``iterations``, ``residual`` (m,
    max |efc_pos| of the connects)."""

    converged: bool
    iterations: int
    residual: float


class EngineModel:
    """An exported device loaded in MuJoCo (``model``, ``data``), with the index maps of the
    model's names: ``motor_dofs`` (6, order of q_A), ``passive_dofs`` (9: θ2, θ3, θ5, θ6 …),
    ``plate_dofs`` (6), the qpos addresses of each hinge, ``sensor_adr`` (9)."""

    def __init__(self, device: Device, settings: MjcfSettings | None = None) -> None:
        mj = _mujoco()
        self.mj = mj
        self.device = device
        self.settings = settings or MjcfSettings()
        self.xml = export_mjcf(device, settings=self.settings)
        self.model = mj.MjModel.from_xml_string(self.xml)
        self.data = mj.MjData(self.model)
        m = self.model
        jid = {n: mj.mj_name2id(m, mj.mjtObj.mjOBJ_JOINT, n) for n in JOINT_NAMES}
        self.qpos_adr = {n: int(m.jnt_qposadr[j]) for n, j in jid.items()}
        self.dof_adr = {n: int(m.jnt_dofadr[j]) for n, j in jid.items()}
        self.motor_dofs = np.array([self.dof_adr[n] for n in MOTOR_NAMES])
        passive = [n for n in JOINT_NAMES if n not in MOTOR_NAMES]
        self.passive_names = tuple(passive)
        self.passive_dofs = np.array([self.dof_adr[n] for n in passive])
        pj = mj.mj_name2id(m, mj.mjtObj.mjOBJ_JOINT, "plate")
        self.plate_qpos = int(m.jnt_qposadr[pj])
        self.plate_dofs = np.arange(int(m.jnt_dofadr[pj]), int(m.jnt_dofadr[pj]) + 6)
        self.plate_body = mj.mj_name2id(m, mj.mjtObj.mjOBJ_BODY, "plate")
        self.sensor_adr = np.array(
            [m.sensor_adr[mj.mj_name2id(m, mj.mjtObj.mjOBJ_SENSOR, n)] for n in SENSOR_NAMES]
        )

    # --- state ---------------------------------------------------------------------------

    def set_joints(self, q_a: ArrayLike, passive: ArrayLike | None = None) -> None:
        """Motor angles q_A (6,) and, when given, the passive angles (3, 4) (θ2, θ3, θ5, θ6 per
        leg, as :attr:`IkResult.passive`) into ``qpos``."""
        qp = self.data.qpos
        for n, v in zip(MOTOR_NAMES, np.asarray(q_a, dtype=float), strict=True):
            qp[self.qpos_adr[n]] = v
        if passive is not None:
            p = np.asarray(passive, dtype=float).reshape(3, 4)
            for m in range(3):
                for k, name in zip((2, 3, 5, 6), p[m], strict=True):
                    qp[self.qpos_adr[f"theta{k}_{m + 1}"]] = name

    def set_pose(self, pose: ArrayLike) -> None:
        """The plate's free joint at pose u = (x, y, z, θx, θy, θz) (m, rad)."""
        mj = self.mj
        u = np.asarray(pose, dtype=float)
        quat = np.zeros(4)
        mj.mju_mat2Quat(quat, rot_xyz(u[3:]).reshape(-1))
        self.data.qpos[self.plate_qpos : self.plate_qpos + 3] = u[:3]
        self.data.qpos[self.plate_qpos + 3 : self.plate_qpos + 7] = quat

    def set_state(self, pose: ArrayLike) -> None:
        """Every joint from the device's closed-form IK at ``pose`` and the plate there."""
        ik = self.device.ik(pose)
        if not bool(ik.reachable):
            raise ValueError(f"pose {np.asarray(pose).tolist()} (m, rad): not reachable")
        self.set_joints(ik.q_a, ik.passive)
        self.set_pose(pose)
        self.data.qvel[:] = 0.0

    def pose(self) -> NDArray[np.float64]:
        """The plate's pose u (m, rad) from ``qpos``."""
        mj = self.mj
        mat = np.zeros(9)
        mj.mju_quat2Mat(mat, self.data.qpos[self.plate_qpos + 3 : self.plate_qpos + 7])
        p = self.data.qpos[self.plate_qpos : self.plate_qpos + 3]
        return np.concatenate([p, euler_xyz(mat.reshape(3, 3))])

    def rotation(self) -> NDArray[np.float64]:
        mat = np.zeros(9)
        self.mj.mju_quat2Mat(mat, self.data.qpos[self.plate_qpos + 3 : self.plate_qpos + 7])
        return mat.reshape(3, 3)

    def q_a(self) -> NDArray[np.float64]:
        return np.array([self.data.qpos[self.qpos_adr[n]] for n in MOTOR_NAMES])

    def passive(self) -> NDArray[np.float64]:
        """θ2, θ3, θ5, θ6 per leg (3, 4) from ``qpos``."""
        return np.array(
            [
                [self.data.qpos[self.qpos_adr[f"theta{k}_{m}"]] for k in (2, 3, 5, 6)]
                for m in (1, 2, 3)
            ]
        )

    def sensors(self) -> NDArray[np.float64]:
        """The nine joint-position sensors (q_A order, then θ5 of legs 1-3), after a forward."""
        return np.array(self.data.sensordata[self.sensor_adr])

    # --- constraints ---------------------------------------------------------------------

    def closure(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The equality residual r (18,) and its Jacobian J (18, nv) at the current qpos, read
        from the engine after ``mj_forward`` (rows of type mjCNSTR_EQUALITY)."""
        mj = self.mj
        mj.mj_forward(self.model, self.data)
        d = self.data
        rows = np.flatnonzero(d.efc_type[: d.nefc] == mj.mjtConstraint.mjCNSTR_EQUALITY)
        jac = np.array(d.efc_J).reshape(-1)[: d.nefc * self.model.nv].reshape(d.nefc, -1)
        return np.array(d.efc_pos[rows]), jac[rows]

    def solve_closure(
        self, free_dofs: NDArray[np.intp] | None = None, tol: float = 1e-14, max_iter: int = 50
    ) -> ClosureResult:
        """Newton on the engine's closure residual: the dofs ``free_dofs`` (default: every dof
        but the motors) move by least-squares steps −J⁺ r until max |r| ≤ ``tol`` m."""
        mj = self.mj
        free = (
            np.concatenate([self.passive_dofs, self.plate_dofs]) if free_dofs is None else free_dofs
        )
        res = np.inf
        for it in range(max_iter + 1):
            r, jac = self.closure()
            res = float(np.max(np.abs(r)))
            if res <= tol:
                return ClosureResult(True, it, res)
            if it == max_iter:
                break
            step = np.zeros(self.model.nv)
            step[free] = -np.linalg.lstsq(jac[:, free], r, rcond=None)[0]
            mj.mj_integratePos(self.model, self.data.qpos, step, 1.0)
        return ClosureResult(False, max_iter, res)

    def twist_map(self) -> NDArray[np.float64]:
        """T (nv, 6): the joint velocities of the closed chain for a plate twist u̇ = (v, ω),
        ω in {B} (the motors and passive joints from J v = 0)."""
        _, jac = self.closure()
        nv = self.model.nv
        joints = np.concatenate([self.motor_dofs, self.passive_dofs])
        r = self.rotation()
        to_mj = np.zeros((6, 6))  # MuJoCo's free-joint velocity (v in {B}, ω in {T})
        to_mj[:3, :3] = np.eye(3)
        to_mj[3:, 3:] = r.T
        j_u = jac[:, self.plate_dofs] @ to_mj
        t = np.zeros((nv, 6))
        t[joints] = -np.linalg.solve(jac[:, joints], j_u)
        t[self.plate_dofs] = to_mj
        return t

    def g_u_a(self) -> NDArray[np.float64]:
        """G_u^A (6, 6) from the engine's constraint Jacobian: q̇_A = G_u^A u̇ (eq 32)."""
        return self.twist_map()[self.motor_dofs]

    def static_torques(self, wrench: ArrayLike) -> NDArray[np.float64]:
        """The motor torques (q_A order, N·m at the joints) holding the plate in equilibrium
        while it exerts ``wrench`` (f, m) about its centre in {B} on its surroundings: the
        surroundings push back with −wrench (``mj_applyFT`` at the plate centre), and
        τ_A + qfrc_ext + Jᵀλ = 0 is solved with the engine's J, passive joints torque-free."""
        mj = self.mj
        _, jac = self.closure()
        w = np.asarray(wrench, dtype=float)
        qfrc = np.zeros(self.model.nv)
        point = np.array(self.data.xpos[self.plate_body])
        mj.mj_applyFT(self.model, self.data, -w[:3], -w[3:], point, self.plate_body, qfrc)
        return self._balance(jac, qfrc)

    def gravity_torques(self) -> NDArray[np.float64]:
        """The motor torques (N·m at the joints) holding the device at rest against gravity:
        τ_A + Jᵀλ = qfrc_bias (qvel = 0), with the engine's J."""
        self.data.qvel[:] = 0.0
        _, jac = self.closure()
        return self._balance(jac, -np.array(self.data.qfrc_bias))

    def _balance(self, jac: NDArray[np.float64], qfrc: NDArray[np.float64]) -> NDArray[np.float64]:
        nv = self.model.nv
        a = np.zeros((nv, 6 + jac.shape[0]))
        a[self.motor_dofs, np.arange(6)] = 1.0
        a[:, 6:] = jac.T
        sol = np.asarray(np.linalg.solve(a, -qfrc), dtype=np.float64)
        return sol[:6]

    def apparent_mass(self) -> NDArray[np.float64]:
        """Λ (6, 6): the engine's joint-space mass matrix (``mj_mulM``, armature included)
        projected onto the plate's twist, Λ = Tᵀ M T (model.md §11)."""
        mj = self.mj
        t = self.twist_map()
        nv = self.model.nv
        mt = np.zeros((nv, 6))  # M T, column by column with mj_mulM (same in MuJoCo 3 and 4)
        col = np.zeros(nv)
        for k in range(6):
            mj.mj_mulM(self.model, self.data, col, np.ascontiguousarray(t[:, k]))
            mt[:, k] = col
        return t.T @ mt


def load(device: Device, settings: MjcfSettings | None = None) -> EngineModel:
    """The device exported and loaded in MuJoCo (needs the ``sim`` extra)."""
    return EngineModel(device, settings)
