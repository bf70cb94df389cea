"""The linearised Z-width (issue 20): Colgate & Schenkel's closed form, and the exact stability
boundary against independent checks (Jury's criterion worked by hand for the second-order loop,
a time-domain simulation of the continuous plant under the sampled wall)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import parahaptic as ph
from parahaptic.engine import plate_damping, plate_mass, zwidth_theory


@pytest.fixture(scope="module")
def dev() -> ph.Device:
    return ph.Device(ph.Design.paper(), physical=ph.Physical.example())


@pytest.mark.parametrize("rate", [1000.0, 10000.0])
@pytest.mark.parametrize("wall_b", [0.0, 2.0, -2.0, 5.0])
@pytest.mark.parametrize("b", [0.0, 5.0, 20.0])
def test_k_passive_is_colgate_schenkel(
    dev: ph.Device, rate: float, wall_b: float, b: float
) -> None:
    th = zwidth_theory(dev, rate, wall_b, b, grid=3)
    assert th.k_passive == pytest.approx(max(2 * (b - abs(wall_b)) * rate, 0.0), rel=1e-15)
    assert th.passive_exact


def test_no_physical_damping_no_passive_wall(dev: ph.Device) -> None:
    assert zwidth_theory(dev, 1000.0, 0.0, 0.0, grid=3).k_passive == 0.0
    assert zwidth_theory(dev, 1000.0, 3.0, 3.0, grid=3).k_passive == 0.0
    # no damping anywhere: the ZOH spring on a mass is unstable for every K > 0
    assert zwidth_theory(dev, 1000.0, 0.0, 0.0).k_stable == 0.0


def _jury_second_order(m: float, b: float, period: float) -> float:
    """The largest K of the loop m ẍ + b ẋ = −K x_k (ZOH, B = 0), from Jury's conditions on
    z² − tr z + det worked by hand: Φ, Γ of the mass-damper in closed form,
    A = Φ − Γ [K, 0], |det| < 1, 1 − tr + det > 0, 1 + tr + det > 0, each linear in K."""
    a = math.exp(-b * period / m)
    g1 = period / b - m * (1 - a) / b**2
    g2 = (1 - a) / b
    p12 = m * (1 - a) / b
    # tr = 1 + a − K g1; det = a − K (a g1 − g2 p12)
    c = a * g1 - g2 * p12  # det = a − K c, c < 0 so det grows with K
    bounds = []
    # det < 1: a − K c < 1
    if c < 0:
        bounds.append((1 - a) / -c)
    # 1 + tr + det > 0: 2 + 2a − K (g1 + c) > 0
    if g1 + c > 0:
        bounds.append((2 + 2 * a) / (g1 + c))
    return min(bounds)


@pytest.mark.parametrize("rate", [1000.0, 10000.0])
@pytest.mark.parametrize("b", [1.0, 10.0, 40.0])
def test_k_stable_against_jury_by_hand(dev: ph.Device, rate: float, b: float) -> None:
    th = zwidth_theory(dev, rate, 0.0, b)
    k_jury = _jury_second_order(plate_mass(dev), b, 1.0 / rate)
    assert th.k_stable == pytest.approx(k_jury, rel=1e-6)
    # close to Colgate's passivity line (b ≫ 0, m/T ≫ b), never below it
    assert th.k_stable >= th.k_passive * (1 - 1e-9)


def _grows(m: float, b: float, k: float, wall_b: float, period: float, alpha: float) -> float:
    """Amplitude ratio over 400 periods of the continuous plant m ẍ + b ẋ = F (RK4, 64 steps a
    period) under the sampled wall F_k = −K x_k − B v_k held over the period."""
    x, v = 1e-3, 0.0
    prev, vel = x, 0.0
    h = period / 64
    amps = []
    for k_step in range(400):
        raw = (x - prev) / period if k_step else 0.0
        vel += alpha * (raw - vel)
        prev = x
        f = -k * x - wall_b * vel

        def acc(vv: float, f: float = f) -> float:
            return (f - b * vv) / m

        for _ in range(64):
            k1x, k1v = v, acc(v)
            k2x, k2v = v + h / 2 * k1v, acc(v + h / 2 * k1v)
            k3x, k3v = v + h / 2 * k2v, acc(v + h / 2 * k2v)
            k4x, k4v = v + h * k3v, acc(v + h * k3v)
            x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
            v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        amps.append(abs(x))
    return max(amps[-100:]) / max(amps[100:200])


@pytest.mark.parametrize(
    ("rate", "b", "wall_b", "cutoff"),
    [(1000.0, 10.0, 2.0, None), (1000.0, 5.0, 5.0, 200.0), (10000.0, 10.0, 5.0, None)],
)
def test_k_stable_against_time_domain(
    dev: ph.Device, rate: float, b: float, wall_b: float, cutoff: float | None
) -> None:
    th = zwidth_theory(dev, rate, wall_b, b, velocity_cutoff=cutoff)
    assert 0 < th.k_stable < math.inf
    alpha = 1.0 if cutoff is None else 1 - math.exp(-2 * math.pi * cutoff / rate)
    m = plate_mass(dev)
    assert _grows(m, b, 0.9 * th.k_stable, wall_b, 1 / rate, alpha) < 1.0
    assert _grows(m, b, 1.1 * th.k_stable, wall_b, 1 / rate, alpha) > 1.0


def test_velocity_filter_and_delay_change_the_boundary(dev: ph.Device) -> None:
    plain = zwidth_theory(dev, 1000.0, 5.0, 5.0)
    filt = zwidth_theory(dev, 1000.0, 5.0, 5.0, velocity_cutoff=200.0)
    late = zwidth_theory(dev, 1000.0, 5.0, 5.0, delay=1)
    assert not filt.passive_exact and not late.passive_exact
    assert late.k_stable < plain.k_stable
    assert filt.k_stable != pytest.approx(plain.k_stable, rel=1e-3)


def test_plate_damping_reflects_joint_damping(dev: ph.Device) -> None:
    assert plate_damping(dev, (0.0, 0.0)) == 0.0
    b1 = plate_damping(dev, (0.01, 0.0))
    b2 = plate_damping(dev, (0.02, 0.0))
    assert b1 > 0 and b2 == pytest.approx(2 * b1, rel=1e-12)
    th = zwidth_theory(dev, 1000.0, 0.0, None, joint_damping=(0.01, 0.01), grid=3)
    assert th.physical_damping == pytest.approx(plate_damping(dev, (0.01, 0.01)), rel=1e-12)
    with pytest.raises(ValueError, match="joint_damping upper"):
        plate_damping(dev, (-1.0, 0.0))
    with pytest.raises(ValueError, match="rate"):
        zwidth_theory(dev, 0.0, 0.0, 1.0)
    assert np.isfinite(plate_mass(dev))
