"""The device in a physics engine (issue 13): MJCF export (:mod:`.mjcf`), MuJoCo helpers for
the closed chain (:mod:`.mujoco_model`: loading, Newton on the engine's own constraint residual,
the constraint Jacobian) and a haptic loop on the simulated device (:mod:`.simulate`) and
its Z-width from the linearised sampled-data loop (:mod:`.theory`).

Layer: above the device layer and the design layer (it imports ``device`` and ``runtime``),
below the report and the CLI; nothing below imports it. ``mujoco`` (the ``sim`` extra) is
imported only when the engine runs, so the export works without it.

References: model.md §11-12; docs/mjcf.md.
"""

from .mjcf import (
    ACTUATOR_NAMES,
    JOINT_NAMES,
    MOTOR_NAMES,
    SENSOR_NAMES,
    MjcfSettings,
    export_mjcf,
    leg_joint_names,
    mjcf_tree,
)
from .theory import ZWidthTheory, plate_damping, plate_mass, zwidth_theory

__all__ = [
    "ACTUATOR_NAMES",
    "JOINT_NAMES",
    "MOTOR_NAMES",
    "SENSOR_NAMES",
    "MjcfSettings",
    "export_mjcf",
    "leg_joint_names",
    "mjcf_tree",
    "ZWidthTheory",
    "plate_damping",
    "plate_mass",
    "zwidth_theory",
]
