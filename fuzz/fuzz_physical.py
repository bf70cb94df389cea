"""The physical data's part of the ``make fuzz`` campaign (issue 24): random ``Physical``
values, none of which may give a NaN flagged valid.

Each case draws every field of ``JointLimits``, ``LinkGeometry``, ``Masses`` and ``Motors``
from a seeded generator: most fields a plausible value (log-uniform over several decades
around the example's), some an extreme one (0, ±1e300, 5e-324, ±inf, NaN, negative, the
ends of the documented ranges and just beyond). A case passes when either

- building the ``Physical`` raises ``ValueError`` with one line naming the field (the
  validators refuse it), or
- it is accepted, and on Table 2's design (vertical lower motors) the feel measures
  (``Device.feel``) and the apparent mass (``Device.apparent_mass``) at home and three
  other poses have no NaN in a row flagged ``valid`` / ``ok``.

Run: ``python fuzz/fuzz_physical.py [--cases N] [--seed S]``; prints the tallies ("FUZZ
physical ...") and exits non-zero when a case fails.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections import Counter

import numpy as np

import parahaptic as ph

EXTREMES = (0.0, -1.0, 1e300, -1e300, 5e-324, math.inf, -math.inf, math.nan, 1e-300, 1e9, 1e10)
POSES = np.array(
    [
        ph.HOME,
        [0.02, -0.01, 0.16, 0.1, -0.05, 0.2],
        [-0.03, 0.02, 0.13, 0.0, 0.15, -0.1],
        [0.0, 0.04, 0.17, -0.1, 0.0, 0.3],
    ]
)


def draw(rng: np.random.Generator, typical: float, decades: float = 3.0) -> float:
    """A plausible value near ``typical`` (log-uniform over ±``decades``), or an extreme."""
    if rng.random() < 0.15:
        return float(EXTREMES[rng.integers(len(EXTREMES))])
    return float(typical * 10 ** rng.uniform(-decades, decades))


def draw_range(rng: np.random.Generator) -> tuple[float, float]:
    u = rng.random()
    if u < 0.1:
        return (-math.inf, math.inf)
    if u < 0.2:
        return (draw(rng, 1.0, 4), draw(rng, 1.0, 4))
    lo = rng.uniform(-math.pi, math.pi)
    return (lo, lo + rng.uniform(0.0, 2 * math.pi))


def physical(rng: np.random.Generator) -> ph.Physical:
    """One random Physical (ValueError when a validator refuses a field)."""
    limits = ph.JointLimits(
        *[draw_range(rng) for _ in range(6)],
        cone_c=draw(rng, 1.0, 1),
        cone_d=draw(rng, 1.0, 1),
    )
    links = ph.LinkGeometry(*[draw(rng, 0.01, 2) for _ in range(10)])
    masses = ph.Masses(
        plate=draw(rng, 0.1),
        plate_inertia=tuple(draw(rng, 1e-4) for _ in range(3)),
        handle=draw(rng, 0.05),
        handle_inertia=tuple(draw(rng, 1e-4) for _ in range(3)),
        **{k: draw(rng, 0.01) for k in ("l1", "l2", "l5", "l3", "l4")},
    )
    pair = lambda typical, decades=3.0: (draw(rng, typical, decades), draw(rng, typical, decades))  # noqa: E731
    cont = pair(1.0)
    motors = ph.Motors(
        continuous_torque=cont,
        peak_torque=tuple(c * 10 ** rng.uniform(0, 1) for c in cont),
        encoder_counts=pair(2000.0),
        gear_ratio=pair(10.0, 4),
        rotor_inertia=pair(1e-5, 4),
        stiffness=pair(1e3, 5),
    )
    return ph.Physical(limits, links, masses, motors)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=10_000)
    ap.add_argument("--seed", type=int, default=24)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    design = ph.Design.paper()
    tally: Counter[str] = Counter()
    failures: list[str] = []
    t0 = time.perf_counter()
    for case in range(args.cases):
        try:
            phys = physical(rng)
            dev = ph.Device(design, physical=phys)
        except ValueError as e:
            msg = str(e)
            tally["refused"] += 1
            if "\n" in msg or not any(
                p in msg for p in ("limits.", "links.", "masses.", "motors.")
            ):
                failures.append(f"case {case}: refusal not one line naming the field: {msg!r}")
            continue
        tally["accepted"] += 1
        feel = dev.feel(POSES)
        values = np.column_stack(
            [np.asarray(getattr(feel, k), float) for k in ph.FEEL_NAMES]  # type: ignore[attr-defined]
        )
        nan_valid = np.isnan(values[feel.valid]).any(axis=1)
        am = dev.apparent_mass(POSES)
        am_values = np.column_stack(
            [np.asarray(getattr(am, k), float) for k in ph.APPARENT_MASS_NAMES]  # type: ignore[attr-defined]
        )
        am_nan_valid = np.isnan(am_values[am.ok]).any(axis=1)
        tally["poses valid"] += int(feel.valid.sum())
        tally["poses invalid"] += int((~feel.valid).sum())
        if nan_valid.any() or am_nan_valid.any():
            tally["NaN flagged valid"] += 1
            failures.append(f"case {case}: NaN flagged valid: {phys!r}")
    seconds = time.perf_counter() - t0
    print(
        f"FUZZ physical: {args.cases} random Physical (seed {args.seed}) in {seconds:.1f} s: "
        f"{tally['refused']} refused by the validators, {tally['accepted']} accepted; "
        f"{tally['poses valid']} feel rows valid, {tally['poses invalid']} invalid; "
        f"{tally['NaN flagged valid']} NaN flagged valid; {len(failures)} failures"
    )
    for f in failures[:10]:
        print("  " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
