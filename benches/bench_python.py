"""Python benchmark: batch IK + Jacobian + indices on 200 000 poses, parahaptic (Rust, all cores)
against the vectorised NumPy implementation of the same model (benches/numpy_model.py).

Same poses, one timed run each, after one untimed warm-up run of each at full size; prints
both times and the ratio. The warm-up matters: the first use of the ~80 MB of output pages in a
fresh process costs the OS's page faults (0.07-0.46 s seen on a 2-core VM), which is neither
implementation's work; the cold first call of parahaptic is printed too.
Run with ``make bench`` or ``.venv/bin/python benches/bench_python.py [N]``.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import parahaptic as ph  # noqa: E402

import numpy_model as npm  # noqa: E402


def poses_in_box(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    lo = np.array([-0.1, -0.1, 0.10, -np.pi / 4, -np.pi / 4, -np.pi / 2])
    hi = np.array([0.1, 0.1, 0.20, np.pi / 4, np.pi / 4, np.pi / 2])
    return rng.uniform(lo, hi, size=(n, 6))


def main(n: int = 200_000) -> None:
    dev = ph.Device(ph.Design.paper())
    nd = npm.NpDesign()
    poses = poses_in_box(n)
    t0 = time.perf_counter()
    dev.evaluate(poses)
    t_cold = time.perf_counter() - t0
    npm.indices(npm.jacobian(nd, poses))

    t0 = time.perf_counter()
    ev = dev.evaluate(poses)
    t_rust = time.perf_counter() - t0

    t0 = time.perf_counter()
    G = npm.jacobian(nd, poses)
    ix = npm.indices(G)
    t_np = time.perf_counter() - t0

    ok = np.isfinite(ev.indices.isotropy)
    assert np.allclose(ev.indices.isotropy[ok], ix.isotropy[ok], rtol=1e-6)
    # The cores the Rust batch runs on: rayon's pool, RAYON_NUM_THREADS if set.
    cores = int(os.environ.get("RAYON_NUM_THREADS") or 0) or os.cpu_count() or 1
    print(f"poses: {n} ({ok.mean():.1%} reachable), cores: {cores}")
    print(f"parahaptic (Rust) IK + G_u^A + indices: {t_rust * 1e3:9.1f} ms "
          f"({t_rust / n * 1e9 * cores:.0f} ns per pose per core)")
    print(f"  (cold first call in this process: {t_cold * 1e3:.1f} ms)")
    print(f"NumPy baseline    IK + G_u^A + indices: {t_np * 1e3:9.1f} ms")
    print(f"ratio NumPy / parahaptic: {t_np / t_rust:.1f}x")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 200_000)
