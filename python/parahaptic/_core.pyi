"""Type stubs of the compiled module ``parahaptic._core`` (private; use ``parahaptic``)."""

import numpy as np
from numpy.typing import NDArray

__version__: str

F64 = NDArray[np.float64]
B = NDArray[np.bool_]

class DesignError(ValueError): ...

class Design:
    def __init__(
        self,
        l1: float,
        l3: float,
        l4: float,
        l5: float,
        r_t: float,
        r_b2: float,
        h_b: float,
        r_b1: float = 0.05,
        l12: float = 0.25,
    ) -> None: ...
    @staticmethod
    def paper() -> Design: ...
    @staticmethod
    def bounds() -> dict[str, tuple[float, float]]: ...
    @property
    def l1(self) -> float: ...
    @property
    def l2(self) -> float: ...
    @property
    def l3(self) -> float: ...
    @property
    def l4(self) -> float: ...
    @property
    def l5(self) -> float: ...
    @property
    def r_t(self) -> float: ...
    @property
    def r_b2(self) -> float: ...
    @property
    def h_b(self) -> float: ...
    @property
    def r_b1(self) -> float: ...
    @property
    def l12(self) -> float: ...
    def to_dict(self) -> dict[str, float]: ...

class Device:
    def __init__(self, design: Design, lower_motor: str = "vertical") -> None: ...
    @property
    def design(self) -> Design: ...
    @property
    def lower_motor(self) -> str: ...
    def ik(self, poses_in: F64) -> tuple[F64, F64, B, B]: ...
    def fk(self, q_a: F64, theta5: F64) -> tuple[F64, F64, B]: ...
    def jacobian(self, poses_in: F64) -> F64: ...
    def indices(self, poses_in: F64, nominal_length: float = 0.15) -> F64: ...
    def evaluate(self, poses_in: F64, nominal_length: float = 0.15) -> F64:
        """(N, 49) per pose: q_a (6), G_u^A row-major (36), det (1), indices (6)."""
    def singularities(
        self,
        poses_in: F64,
        serial_margin: float = 1e-9,
        parallel_isotropy: float = 1e-6,
        nominal_length: float = 0.15,
    ) -> tuple[B, F64, F64, B]: ...
    def statics(self, poses_in: F64, torques: F64) -> F64: ...

Orientations = tuple[float, float, int, int]

def orientation_samples(orientations: Orientations) -> F64: ...
def dexterous_workspace(
    device: Device,
    step: float,
    box_min: tuple[float, float, float],
    box_max: tuple[float, float, float],
    orientations: Orientations,
    min_isotropy: float,
    criterion: str,
    nominal_length: float,
    serial_margin: float,
) -> dict[str, object]: ...
def design_indices(
    designs: F64,
    lower_motor: str,
    step: float,
    box_min: tuple[float, float, float],
    box_max: tuple[float, float, float],
    orientations: Orientations,
    min_isotropy: float,
    criterion: str,
    nominal_length: float,
    serial_margin: float,
) -> tuple[F64, list[str | None]]: ...
def leg_points(device: Device, poses_in: F64) -> tuple[F64, B]: ...
def actuator_torques(
    device: Device,
    poses_in: F64,
    force: float,
    moment: float,
    masses: tuple[float, float, float, float, float, float],
) -> tuple[F64, F64, F64]: ...
def size_actuators(
    device: Device,
    positions: F64,
    orientations: F64,
    force: float,
    moment: float,
    masses: tuple[float, float, float, float, float, float],
) -> dict: ...

# Runtime (crates/parahaptic-py/src/runtime.rs)
def fk_motors(
    device: Device,
    q_a: F64,
    guess: F64 | None = None,
    max_iterations: int | None = None,
    tolerance: float | None = None,
) -> tuple[F64, B, NDArray[np.uint32], F64]: ...
def torques(device: Device, poses_in: F64, wrenches: F64) -> tuple[F64, B]: ...
def gravity_torques(device: Device, poses_in: F64, mass: F64) -> tuple[F64, B]: ...

class ServoLoop:
    def __init__(
        self,
        device: Device,
        mass: F64 | None = None,
        *,
        use_theta5: bool = True,
        torque_limits: F64 | None = None,
        max_force: float = 20.0,
        max_moment: float = 1.0,
        isotropy_stop: float | None = None,
        isotropy_full: float | None = None,
        isotropy_exact: bool = False,
        gravity_compensation: bool = True,
        max_fit_residual: float | None = None,
        max_disagreement_position: float | None = None,
        max_disagreement_angle: float | None = None,
    ) -> None: ...
    def step(self, q_a: F64, theta5: F64, wrench: F64) -> dict[str, object]: ...
    def run(
        self, q_a: F64, theta5: F64, wrenches: F64
    ) -> tuple[F64, F64, NDArray[np.uint32], NDArray[np.uint32]]: ...
    def reset(self) -> None: ...
    @staticmethod
    def status_names() -> list[str]: ...
    @property
    def torque_limits(self) -> list[float]: ...
