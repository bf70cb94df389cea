"""Issue 23 item 5: the CSV recorder keeps every step's readings, command and status through a
preallocated ring buffer flushed outside the loop, and says when steps were overwritten."""

from __future__ import annotations

import numpy as np
import pytest

import parahaptic as ph
from parahaptic.runtime import RECORD_COLUMNS, STATUS_NAMES, Recorder, ServoLoop


def test_recorder_writes_every_step_and_replays(tmp_path) -> None:  # type: ignore[no-untyped-def]
    dev = ph.Device(ph.Design.paper(), physical=ph.Physical.example())
    loop = ServoLoop(dev)
    n = 600
    z = 0.15 + 0.01 * np.sin(np.linspace(0, 2 * np.pi, n))
    poses = np.zeros((n, 6))
    poses[:, 2] = z
    ik = dev.ik(poses)
    wrenches = np.zeros((n, 6))
    wrenches[:, 2] = -200.0 * (z - 0.15)  # a spring about home, N
    wrenches[n // 2, 0] = np.nan  # one bad command: a fault row
    path = tmp_path / "run.csv"
    steps = []
    with Recorder(path, capacity=128) as rec:
        buffer = rec.buffer
        for k in range(n):
            s = loop.step(ik.q_a[k], ik.theta5[k], wrenches[k])
            rec.record(s, ik.q_a[k], ik.theta5[k], wrenches[k])
            steps.append(s)
            if k % 100 == 99:  # outside the loop's step, every 100 steps
                rec.flush()
        assert rec.buffer is buffer  # never reallocated
    data = np.genfromtxt(path, delimiter=",", names=True)
    assert data.dtype.names == RECORD_COLUMNS
    assert len(data) == n
    np.testing.assert_array_equal(data["k"], np.arange(n))
    np.testing.assert_allclose(data["t_s"], np.arange(n) * 1e-3, rtol=1e-9)
    torques = np.column_stack([data[f"torque{i}_Nm"] for i in range(6)])
    np.testing.assert_array_equal(torques, [s.torques for s in steps])
    codes = data["status"].astype(int)
    assert [STATUS_NAMES[c] for c in codes] == [s.status for s in steps]
    assert STATUS_NAMES[codes[n // 2]] == "non_finite_input"
    # Replay from the file's readings and commands: the same torques.
    q = np.column_stack([data[f"q_a{i}_rad"] for i in range(6)])
    t5 = np.column_stack([data[f"theta5_{i}_rad"] for i in range(3)])
    w = np.column_stack([data[f"wrench{i}"] for i in range(6)])
    t, _p, statuses, _f = ServoLoop(dev).run(q, t5, w)
    np.testing.assert_array_equal(t, torques)
    assert statuses == [s.status for s in steps]


def test_recorder_counts_overwritten_steps(tmp_path) -> None:  # type: ignore[no-untyped-def]
    dev = ph.Device(ph.Design.paper())
    loop = ServoLoop(dev)
    ik = dev.ik([0, 0, 0.15, 0, 0, 0])
    rec = Recorder(tmp_path / "r.csv", capacity=10)
    for _ in range(25):
        rec.record(loop.step(ik.q_a, ik.theta5, np.zeros(6)), ik.q_a, ik.theta5, np.zeros(6))
    with pytest.warns(RuntimeWarning, match="15 steps overwritten"):
        assert rec.flush() == 10
    rec.close()
    assert rec.dropped == 15
    data = np.genfromtxt(tmp_path / "r.csv", delimiter=",", names=True)
    np.testing.assert_array_equal(data["k"], np.arange(15, 25))
    with pytest.raises(ValueError, match="capacity"):
        Recorder(tmp_path / "x.csv", capacity=0)
