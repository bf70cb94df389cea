"""Shared fixtures. The NumPy oracle lives in benches/ (it is also the benchmark's baseline)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benches"))

import parahaptic as ph  # noqa: E402


@pytest.fixture(scope="session")
def paper() -> ph.Device:
    return ph.Device(ph.Design.paper())


@pytest.fixture(scope="session")
def gosselin() -> ph.Device:
    return ph.Device(ph.Design.paper(), lower_motor="horizontal")


def random_poses(n: int, seed: int, scale: float = 1.0) -> np.ndarray:
    """Poses in the box of Table 3 around home: |x|,|y| <= 0.1 m, z in [0.1, 0.2] m,
    |θx|,|θy| <= 45°, |θz| <= 90° (times ``scale``)."""
    rng = np.random.default_rng(seed)
    lo = np.array([-0.1, -0.1, -0.05, -np.pi / 4, -np.pi / 4, -np.pi / 2]) * scale
    u = rng.uniform(lo, -lo, size=(n, 6))
    u[:, 2] += 0.15
    return u
