"""The physical data's part of the ``make fuzz`` campaign (issue 24): random ``Physical``
values, none of which may give a NaN flagged valid.

Each case draws every field of ``JointLimits``, ``LinkGeometry``, ``Masses`` and ``Motors``
from a seeded generator: half the cases *plausible* (each field log-uniform over ±1 decade
around the example's), half *wide* (±4 decades, and each field with probability 0.1 an
extreme: 0, ±1, ±1e300, 5e-324, 1e-300, ±inf, NaN, 1e9, 1e10). A case passes when either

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


class Draw:
    """One case's generator: a *plausible* case draws every field near the example's values
    (log-uniform over ±1 decade, valid by construction); a *wide* case spreads over ±4 decades
    and makes each field an extreme with probability 0.1 (so most wide cases are refused and
    the rest probe the ends of the ranges)."""

    def __init__(self, rng: np.random.Generator) -> None:
        self.rng = rng
        self.wide = bool(rng.random() < 0.5)

    def __call__(self, typical: float, decades: float = 1.0) -> float:
        rng = self.rng
        if self.wide and rng.random() < 0.1:
            return float(EXTREMES[rng.integers(len(EXTREMES))])
        spread = 4.0 if self.wide else decades
        return float(typical * 10 ** rng.uniform(-spread, spread))

    def range_(self) -> tuple[float, float]:
        rng = self.rng
        u = rng.random()
        if u < 0.1:
            return (-math.inf, math.inf)
        if self.wide and u < 0.2:
            return (self(1.0), self(1.0))
        lo = rng.uniform(-math.pi, math.pi)
        return (lo, lo + rng.uniform(0.0, 2 * math.pi))

    def cone(self) -> float:
        return self(1.0) if self.wide else float(self.rng.uniform(0.1, math.pi))

    def moments(self, typical: float) -> tuple[float, float, float]:
        a = self(typical)
        return (a, a, a * float(self.rng.uniform(0.0, 2.0)))  # a body's moments


def physical(rng: np.random.Generator) -> tuple[ph.Physical, bool]:
    """One random Physical and whether it was a wide case (ValueError when a validator
    refuses a field)."""
    d = Draw(rng)
    limits = ph.JointLimits(*[d.range_() for _ in range(6)], cone_c=d.cone(), cone_d=d.cone())
    links = ph.LinkGeometry(*[d(0.01) for _ in range(10)])
    masses = ph.Masses(
        plate=d(0.1),
        plate_inertia=d.moments(1e-4),
        handle=d(0.05),
        handle_inertia=d.moments(1e-4),
        **{k: d(0.01) for k in ("l1", "l2", "l5", "l3", "l4")},
    )
    cont = (d(1.0), d(1.0))
    motors = ph.Motors(
        continuous_torque=cont,
        peak_torque=tuple(c * 10 ** rng.uniform(0, 1) for c in cont),
        encoder_counts=(d(2000.0), d(2000.0)),
        gear_ratio=(d(10.0), d(10.0)),
        rotor_inertia=(d(1e-5), d(1e-5)),
        stiffness=(d(1e3), d(1e3)),
    )
    return ph.Physical(limits, links, masses, motors), d.wide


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
            phys, wide = physical(rng)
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
        tally["accepted wide"] += wide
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
        f"{tally['refused']} refused by the validators, {tally['accepted']} accepted "
        f"({tally['accepted wide']} of them wide); "
        f"{tally['poses valid']} feel rows valid, {tally['poses invalid']} invalid; "
        f"{tally['NaN flagged valid']} NaN flagged valid; {len(failures)} failures"
    )
    for f in failures[:10]:
        print("  " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
