"""Issue 23 item 3: counts to angles and torques to currents (``Physical.encoder_map()``,
``parahaptic::EncoderMap``), the ``[encoders]`` design-file section, and bad input refused with
a message naming the field and the channel."""

from __future__ import annotations

import math

import numpy as np
import pytest

import parahaptic as ph
from parahaptic.design.file import DesignFileError, load_design_file, save_design

TAU = 2 * math.pi


def physical() -> ph.Physical:
    enc = ph.Encoders(
        sign=[1, -1, 1, -1, 1, -1, 1, 1, -1],
        zero_offset=[0.1, 0, 0, 0, 0, 0, 0, 0, -0.2],
        theta5_counts=4096,
        torque_constant=(0.02, 0.05),
    )
    return ph.Physical.example().replace(encoders=enc)


def test_counts_to_angles_by_hand_and_back() -> None:
    m = physical().encoder_map()
    # The example's motor encoders: 2000 counts per motor turn, 10:1 upper, 20:1 lower.
    assert m.counts_per_turn == [2000.0] * 6 + [4096.0] * 3
    assert m.gear_ratio == [10.0, 20.0] * 3 + [1.0] * 3
    counts = [5000, 10000, -20000, 40000, 1, -1, 1024, 2048, 512]
    q, t5 = m.counts_to_angles(counts)
    want_q = [
        5000 / 20000 * TAU + 0.1,
        -10000 / 40000 * TAU,
        -20000 / 20000 * TAU,
        -40000 / 40000 * TAU,
        1 / 20000 * TAU,
        1 / 40000 * TAU,
    ]
    want_t5 = [TAU / 4, TAU / 2, -512 / 4096 * TAU - 0.2]
    np.testing.assert_allclose(q, want_q, rtol=0, atol=1e-15)
    np.testing.assert_allclose(t5, want_t5, rtol=0, atol=1e-15)
    np.testing.assert_allclose(m.angles_to_counts(q, t5), counts, rtol=0, atol=1e-9)
    # 0.5 N·m at an upper joint: 0.5 / (10 · 0.02 N·m/A) = 2.5 A; 1 N·m lower: 1 / (20 · 0.05).
    np.testing.assert_allclose(
        m.torques_to_currents([0.5, 1.0, 0, 0, 0, -2.0]), [2.5, 1.0, 0, 0, 0, -2.0], rtol=1e-15
    )


def test_bad_maps_raise_naming_field_and_channel() -> None:
    incomplete = ph.Physical.example().encoder_map()  # θ5 resolution not given
    with pytest.raises(ValueError, match=r"counts_per_turn.*theta5_1"):
        incomplete.counts_to_angles([0] * 9)
    with pytest.raises(ValueError, match=r"torque_constant"):
        incomplete.torques_to_currents([0.0] * 6)
    with pytest.raises(ValueError, match=r"encoders\.sign = 0\.5 \(theta4_1\)"):
        ph.Encoders(sign=[1, 0.5, 1, 1, 1, 1, 1, 1, 1])
    with pytest.raises(ValueError, match=r"torque_constant = -0\.1"):
        ph.Encoders(torque_constant=(-0.1, 0.1))
    m = physical().encoder_map()
    bad = ph.EncoderMap(m.counts_per_turn, m.gear_ratio, [1] * 8 + [2], m.zero_offset, [1] * 6)
    with pytest.raises(ValueError, match=r"sign = 2 \(theta5_3\)"):
        bad.counts_to_angles([0] * 9)


def test_design_file_encoders_round_trip(tmp_path) -> None:  # type: ignore[no-untyped-def]
    p = physical()
    path = tmp_path / "dev.toml"
    save_design(path, ph.Design.paper(), physical=p)
    text = path.read_text()
    assert "[encoders]" in text and "N·m/A" in text
    # Written in degrees to 10 significant digits (as the joint limits are).
    got = load_design_file(path).physical.encoders
    assert got.sign == p.encoders.sign
    np.testing.assert_allclose(got.zero_offset, p.encoders.zero_offset, rtol=1e-9, atol=0)
    assert (got.theta5_counts, got.theta5_gear_ratio) == (4096.0, 1.0)
    assert got.torque_constant == p.encoders.torque_constant
    bad = text.replace("sign = [1, -1, 1, -1, 1, -1, 1, 1, -1]", "sign = [1, -1, 1]")
    path.write_text(bad)
    with pytest.raises(DesignFileError, match=r"\[encoders\] sign.*nine values"):
        load_design_file(path)
    path.write_text(text.replace("theta5_counts = 4096", "theta5_counts = 0"))
    with pytest.raises(DesignFileError, match=r"theta5_counts"):
        load_design_file(path)
