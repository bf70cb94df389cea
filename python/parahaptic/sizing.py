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

import numpy as np
from numpy.typing import ArrayLike

from . import _core
from .device import Device, MassModel, as_rows
from .workspace import DexterousWorkspace

CASES = ("force", "moment", "both")

#: Table 4 of the paper, N·m: case -> (upper motor T_A1, lower motor T_A2).
PAPER_TABLE_4 = {"force": (2.88, 12.03), "moment": (3.79, 6.79), "both": (4.53, 13.82)}

#: The sizing's payload (F N, M N·m), mass model and orientations (``parahaptic::SizingSettings``),
#: frozen, defaults from the core (Table 3's payload, no mass).
SizingSettings = _core.SizingSettings
_DEFAULT = SizingSettings()

__all__ = [
    "CASES",
    "PAPER_TABLE_4",
    "ActuatorSizing",
    "ActuatorTorques",
    "CaseSizing",
    "MassModel",
    "MotorSizing",
    "SizingSettings",
    "actuator_torques",
    "size_actuators",
    "size_actuators_at",
]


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


def actuator_torques(
    device: Device,
    poses: ArrayLike,
    force: float = _DEFAULT.force,
    moment: float = _DEFAULT.moment,
    masses: MassModel | None = None,
) -> ActuatorTorques:
    """eq (50)-(51) at every pose (N, 6) of a batch, for the three payload cases."""
    settings = SizingSettings(float(force), float(moment), masses or MassModel())
    arr, single = as_rows(poses, 6, "poses")
    req, ext, grav = _core.actuator_torques(device._inner, arr, settings)
    if single:
        req, ext, grav = req[0], ext[0], grav[0]
    return ActuatorTorques(req, ext, grav)


def size_actuators_at(
    device: Device,
    positions: ArrayLike,
    orientations: ArrayLike,
    settings: SizingSettings | None = None,
) -> ActuatorSizing:
    """The largest T^M (eq 51) of the upper and lower motors over every pose (position (K, 3) m,
    orientation (M, 3) rad), for the payload cases of ``settings`` (default
    :class:`SizingSettings`; its ``over`` is recorded, the orientations are these).
    Raises ``ValueError`` when no pose is reachable and non-singular.
    """
    settings = settings or SizingSettings()
    pos, _ = as_rows(positions, 3, "positions")
    ori, _ = as_rows(orientations, 3, "orientations")
    return _sizing(_core.size_actuators_at(device._inner, pos, ori, settings), settings)


def _sizing(raw: _core.Sizing, settings: SizingSettings) -> ActuatorSizing:
    """The :class:`ActuatorSizing` of the core's result ``raw`` under ``settings``."""
    cases = {
        payload: CaseSizing(
            payload=payload,
            upper=MotorSizing(*upper),
            lower=MotorSizing(*lower),
        )
        for payload, upper, lower in raw.cases
    }
    return ActuatorSizing(
        force=cases["force"],
        moment=cases["moment"],
        both=cases["both"],
        poses=raw.poses,
        skipped=raw.skipped,
        over=settings.over,
        force_limit=settings.force,
        moment_limit=settings.moment,
        masses=settings.mass,
    )


def size_actuators(
    device: Device,
    workspace: DexterousWorkspace,
    force: float = _DEFAULT.force,
    moment: float = _DEFAULT.moment,
    masses: MassModel | None = None,
    over: str = _DEFAULT.over,
) -> ActuatorSizing:
    """Table 4 for ``device``: the largest T^M (eq 51) of the upper and lower motors over the
    dexterous ``workspace``, for the payloads force only (``force`` N), moment only (``moment``
    N·m) and both.

    ``over="nominal"`` evaluates the workspace nodes at θ = (0, 0, 0); ``over="all"`` at every
    orientation sample of the workspace's box. ``masses`` gives T^G (default: none).
    Raises ``ValueError`` for an empty workspace or a bad option (naming it).
    """
    settings = SizingSettings(float(force), float(moment), masses or MassModel(), over)
    if len(workspace.points) == 0:
        raise ValueError("the dexterous workspace is empty: nothing to size over")
    if workspace.handle is None:
        orientations = np.zeros((1, 3)) if over == "nominal" else workspace.orientations.samples()
        return size_actuators_at(device, workspace.points, orientations, settings)
    return _sizing(_core.size_actuators(device._inner, workspace.handle, settings), settings)
