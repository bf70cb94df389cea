"""Actuator sizing (§V, eq 48-51, model.md §9, Table 4).

For a payload ``‖T_u‖_W = (T_uᵀ W T_u)^½ ≤ (T_u)_max`` (eq 48) the torque motor n can be asked
for is ``(T_An)_ext = (T_u)_max √(([G_A^u]ᵀ W⁻¹ [G_A^u])_nn)`` (eq 50): the n-th *column* of the
forward Jacobian G_A^u (eq 33) maps the wrench to motor n's torque (T_A = G_A^uᵀ T_u, eq 34).
With the gravity torque T^G of a mass model, ``T_An^M = max(|T^G + T_ext|, |T^G − T_ext|)``
(eq 51). The three cases of Table 4, all with (T_u)_max = 1:

=========  =====================================================
case       W⁻¹
=========  =====================================================
force      diag(F², F², F², 0, 0, 0)   (F = 20 N: force only)
moment     diag(0, 0, 0, M², M², M²)   (M = 1 N·m: moment only)
both       diag(F², F², F², M², M², M²)
=========  =====================================================

The maximum is taken over the dexterous workspace's nodes at the nominal orientation
(``over="nominal"``) or at every orientation sample of its box (``over="all"``); upper motors (θ1,
rows 0, 2, 4 of q_A) and lower motors (θ4, rows 1, 3, 5) are reported separately, as in Table 4.

References: the paper's eq (48)-(51) and Table 4; model.md §9. Rust: ``parahaptic::sizing``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from . import _core
from .device import Device, as_rows
from .workspace import DexterousWorkspace

CASES = ("force", "moment", "both")

#: Table 4 of the paper, N·m: case -> (upper motor T_A1, lower motor T_A2).
PAPER_TABLE_4 = {"force": (2.88, 12.03), "moment": (3.79, 6.79), "both": (4.53, 13.82)}


@dataclass(frozen=True)
class MassModel:
    """Lumped masses in kg (model.md §9): ``plate`` (plate and handle, at the plate centre) and
    each link at its middle, the same on every leg. All zero means no gravity load."""

    plate: float = 0.0
    l1: float = 0.0
    l2: float = 0.0
    l3: float = 0.0
    l4: float = 0.0
    l5: float = 0.0

    def as_tuple(self) -> tuple[float, float, float, float, float, float]:
        return (
            float(self.plate),
            float(self.l1),
            float(self.l2),
            float(self.l3),
            float(self.l4),
            float(self.l5),
        )


@dataclass(frozen=True)
class MotorSizing:
    """The largest T^M of one motor group: ``torque`` N·m, at ``pose`` (x, y, z m; θx, θy, θz
    rad), on leg ``leg`` (1..3)."""

    torque: float
    pose: tuple[float, float, float, float, float, float]
    leg: int


@dataclass(frozen=True)
class CaseSizing:
    """One payload case: ``upper`` (θ1 motors) and ``lower`` (θ4 motors)."""

    payload: str
    upper: MotorSizing
    lower: MotorSizing


@dataclass(frozen=True)
class ActuatorSizing:
    """Result of :func:`size_actuators`: ``force``, ``moment`` and ``both`` cases (Table 4),
    ``poses`` evaluated and ``skipped`` (unreachable or singular, 0 on a dexterous workspace)."""

    force: CaseSizing
    moment: CaseSizing
    both: CaseSizing
    poses: int
    skipped: int
    over: str
    force_limit: float
    moment_limit: float
    masses: MassModel

    def cases(self) -> tuple[CaseSizing, CaseSizing, CaseSizing]:
        return (self.force, self.moment, self.both)

    def table(self) -> dict[str, tuple[float, float]]:
        """case -> (upper, lower) torque in N·m, in the layout of :data:`PAPER_TABLE_4`."""
        return {c.payload: (c.upper.torque, c.lower.torque) for c in self.cases()}


@dataclass(frozen=True)
class ActuatorTorques:
    """eq (50)-(51) at a batch of poses, N·m. ``required`` and ``external`` are (N, 3, 6): the
    middle axis is the case (force, moment, both), the last the motor in q_A order;
    ``gravity`` (N, 6) is T^G. NaN rows where a pose is unreachable or singular."""

    required: np.ndarray
    external: np.ndarray
    gravity: np.ndarray


def _check_limits(force: float, moment: float) -> None:
    for name, v, unit in (("force", force, "N"), ("moment", moment, "N·m")):
        if not (np.isfinite(v) and v >= 0):
            raise ValueError(f"{name} must be a finite value >= 0 {unit}, got {v}")


def actuator_torques(
    device: Device,
    poses: ArrayLike,
    force: float = 20.0,
    moment: float = 1.0,
    masses: MassModel | None = None,
) -> ActuatorTorques:
    """eq (50)-(51) at every pose (N, 6) of a batch, for the three payload cases."""
    _check_limits(force, moment)
    arr, single = as_rows(poses, 6, "poses")
    m = (masses or MassModel()).as_tuple()
    req, ext, grav = _core.actuator_torques(device._inner, arr, float(force), float(moment), m)
    if single:
        req, ext, grav = req[0], ext[0], grav[0]
    return ActuatorTorques(req, ext, grav)


def size_actuators(
    device: Device,
    workspace: DexterousWorkspace,
    force: float = 20.0,
    moment: float = 1.0,
    masses: MassModel | None = None,
    over: Literal["nominal", "all"] = "nominal",
) -> ActuatorSizing:
    """Table 4 for ``device``: the largest T^M (eq 51) of the upper and lower motors over the
    dexterous ``workspace``, for the payloads force only (``force`` N), moment only (``moment``
    N·m) and both.

    ``over="nominal"`` evaluates the workspace nodes at θ = (0, 0, 0); ``over="all"`` at every
    orientation sample of the workspace's box. ``masses`` gives T^G (default: none).
    Raises ``ValueError`` for an empty workspace or a bad option (naming it).
    """
    _check_limits(force, moment)
    if over == "nominal":
        orientations = np.zeros((1, 3))
    elif over == "all":
        orientations = workspace.orientations.samples()
    else:
        raise ValueError(f"over must be 'nominal' or 'all', got {over!r}")
    if len(workspace.points) == 0:
        raise ValueError("the dexterous workspace is empty: nothing to size over")
    masses = masses or MassModel()
    raw = _core.size_actuators(
        device._inner,
        np.ascontiguousarray(workspace.points, dtype=float),
        np.ascontiguousarray(orientations, dtype=float),
        float(force),
        float(moment),
        masses.as_tuple(),
    )
    cases = {}
    for c in raw["cases"]:
        cases[c["payload"]] = CaseSizing(
            payload=c["payload"],
            upper=MotorSizing(float(c["upper"]), tuple(c["upper_pose"]), int(c["upper_leg"])),
            lower=MotorSizing(float(c["lower"]), tuple(c["lower_pose"]), int(c["lower_leg"])),
        )
    return ActuatorSizing(
        force=cases["force"],
        moment=cases["moment"],
        both=cases["both"],
        poses=int(raw["poses"]),
        skipped=int(raw["skipped"]),
        over=over,
        force_limit=float(force),
        moment_limit=float(moment),
        masses=masses,
    )
