"""The reading study: how the sampling of eq (36)'s orientation box and σ_min change Tables 3-4.

The paper does not say how its orientation box (eq 36) is sampled nor which σ_min it used. Two
readings are compared over σ_min: ``grid`` (every combination of ±45°, ±45°, ±90°, this
library's default) and ``axes`` (each angle alone, the others 0). :func:`study` computes, for
the design reported, the Table 3 figures and the Table 4 torques of each (scheme, σ_min) and
marks the row closest to the paper (:func:`distance_to_paper`).

The GA under the paper-matching reading costs minutes, so it is run once by
``python -m parahaptic.report.reading`` (``make reading-ga``) into ``data/reading_ga.json``:
the normalisation bounds, the optimum found and a seeded sample of random feasible designs. The
report then places the design reported among them with one KCDI evaluation
(:func:`place_design`).

References: eq (36), (43)-(46), (48)-(51); the paper's Tables 2-4; model.md §7-§9.
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import asdict, dataclass
from importlib import resources
from typing import Any

import numpy as np

from .._core import Design
from ..design.kcdi import IndexBounds, estimate_bounds, kcdi, raw_indices
from ..device import Device
from ..sizing import PAPER_TABLE_4, size_actuators
from ..workspace import OrientationBox, WorkspaceSettings, dexterous_workspace

#: σ_min values of the study.
MIN_ISOTROPIES = (1e-3, 2e-3, 4e-3, 5e-3, 1e-2)
#: Orientation sampling schemes of the study.
SCHEMES = ("grid", "axes")
#: The reading that matches Tables 3-4 best for Table 2's design (the study's marked row).
PAPER_READING: dict[str, Any] = {"scheme": "axes", "min_isotropy": 5e-3}
#: Where the GA study is kept (package data).
GA_FILE = "reading_ga.json"
#: Random feasible designs in the GA study's ranking sample.
RANK_SAMPLE = 200


@dataclass(frozen=True)
class ReadingRow:
    """One (scheme, σ_min): Table 3's figures (mm, m³), the global indices, Table 4 (N·m,
    (upper, lower) per payload case, maximised over the nodes at θ = 0)."""

    scheme: str
    min_isotropy: float
    samples: int
    nodes: int
    max_width_mm: float
    max_height_mm: float
    z_mm: tuple[float, float]
    volume_m3: float
    global_isotropy: float
    global_force_ratio_m: float
    table4_Nm: dict[str, tuple[float, float]] | None
    distance: float


def distance_to_paper(
    width_mm: float, height_mm: float, z_mm: tuple[float, float], t4: dict[str, Any] | None
) -> float:
    """How far a row is from Tables 3-4: the sum of the relative errors of max width (200 mm),
    max height (100 mm), the z centre (150 mm, relative to the height) and of the three upper
    torques of Table 4 (the lower ones are about 2× off in every reading, so they are shown but
    not scored); infinite for an empty workspace."""
    if t4 is None or not math.isfinite(width_mm):
        return math.inf
    d = abs(width_mm / 200 - 1) + abs(height_mm / 100 - 1) + abs(sum(z_mm) / 2 - 150) / 100
    return d + sum(abs(t4[c][0] / PAPER_TABLE_4[c][0] - 1) for c in PAPER_TABLE_4)


def study(device: Device, step: float = 0.01) -> list[ReadingRow]:
    """The reading table of ``device``: every scheme × σ_min of :data:`MIN_ISOTROPIES`."""
    rows = []
    for scheme in SCHEMES:
        box = OrientationBox(scheme=scheme)
        for s in MIN_ISOTROPIES:
            ws = dexterous_workspace(device, step=step, orientations=box, min_isotropy=s)
            e, g = ws.extent, ws.global_indices
            t4 = None
            if len(ws.points):
                sz = size_actuators(device, ws, over="nominal")
                t4 = {c.payload: (c.upper.torque, c.lower.torque) for c in sz.cases()}
            w, h = e.max_width * 1e3, e.max_height * 1e3
            z = (e.z[0] * 1e3, e.z[1] * 1e3)
            rows.append(
                ReadingRow(
                    scheme=scheme,
                    min_isotropy=s,
                    samples=len(box.samples()),
                    nodes=len(ws.points),
                    max_width_mm=w,
                    max_height_mm=h,
                    z_mm=z,
                    volume_m3=ws.volume,
                    global_isotropy=float(g.isotropy),
                    global_force_ratio_m=float(g.force_ratio),
                    table4_Nm=t4,
                    distance=distance_to_paper(w, h, z, t4),
                )
            )
    return rows


def paper_reading_settings(step: float = 0.01) -> WorkspaceSettings:
    """The optimiser's workspace settings under :data:`PAPER_READING`."""
    return WorkspaceSettings(
        step=step,
        orientations=OrientationBox(scheme=PAPER_READING["scheme"]),
        min_isotropy=float(PAPER_READING["min_isotropy"]),
    )


def load_ga_study() -> dict[str, Any] | None:
    """The stored GA study (``data/reading_ga.json``), or None if it was never run."""
    f = resources.files("parahaptic.report") / "data" / GA_FILE
    if not f.is_file():
        return None
    d: dict[str, Any] = json.loads(f.read_text(encoding="utf-8"))
    return d


def place_design(design: Design, ga: dict[str, Any]) -> dict[str, Any]:
    """KCDI of ``design`` under the stored study's bounds and settings, its rank among the
    study's random feasible designs (1 = best) and its distance to the optimum found."""
    bounds = IndexBounds.from_dict(ga["bounds"])
    r = kcdi(design, bounds)
    k = float(r.kcdi[0])
    sample = np.asarray(ga["random_kcdi"], dtype=float)
    best = ga["best"]
    row = np.array([getattr(design, n) for n in best["design"]], dtype=float)
    opt = np.array(list(best["design"].values()), dtype=float)
    return {
        "kcdi": k,
        "volume_m3": float(r.raw.volume[0]),
        "global_isotropy": float(r.raw.global_isotropy[0]),
        "global_force_ratio_m": float(r.raw.global_force_ratio[0]),
        "rank": int(np.sum(sample > k)) + 1,
        "sample": int(len(sample)),
        "best_kcdi": float(best["kcdi"]),
        "distance_to_best_mm": float(np.linalg.norm(row - opt) * 1e3),
        "max_difference_mm": float(np.max(np.abs(row - opt)) * 1e3),
    }


def run_ga_study(path: str, seed: int = 1, rank_seed: int = 7) -> dict[str, Any]:
    """Run the GA (20 × 100, the paper's budget) under :data:`PAPER_READING` and a seeded sample
    of :data:`RANK_SAMPLE` random feasible designs; write them to ``path`` (JSON, SI)."""
    from ..design.kcdi import VARIABLES, table1_bounds
    from ..design.optimize import GaSettings, optimize

    t0 = time.perf_counter()
    ws = paper_reading_settings()
    bounds = estimate_bounds(40, 0, ws)
    res = optimize(GaSettings(seed=seed, workspace=ws), bounds=bounds, progress=True)
    rng = np.random.default_rng(rank_seed)
    lo, hi = table1_bounds()
    ks: list[float] = []
    draws = 0
    while len(ks) < RANK_SAMPLE:
        x = lo + rng.random((64, len(VARIABLES))) * (hi - lo)
        draws += 64
        r = kcdi(x, bounds)
        ks.extend(float(v) for v, why in zip(r.kcdi, r.reasons, strict=True) if why is None)
    raw = raw_indices(np.array([[getattr(Design.paper(), n) for n in VARIABLES]]), ws)
    out = {
        "reading": PAPER_READING,
        "ga": {"population": 20, "generations": 100, "seed": seed},
        "bounds": bounds.to_dict(),
        "best": asdict(res.best),
        "paper": asdict(res.paper),
        "paper_nodes": int(raw.dexterous_nodes[0]),
        "random_kcdi": ks[:RANK_SAMPLE],
        "random_draws": draws,
        "rank_seed": rank_seed,
        "seconds": time.perf_counter() - t0,
        "command": "python -m parahaptic.report.reading (make reading-ga)",
    }
    with open(path, "w", encoding="utf-8") as f:
        json.dump(out, f, indent=1)
    return out


if __name__ == "__main__":
    target = (
        sys.argv[1]
        if len(sys.argv) > 1
        else str(resources.files("parahaptic.report") / "data" / GA_FILE)
    )
    d = run_ga_study(target)
    print(f"best KCDI {d['best']['kcdi']:.4f}, Table 2 {d['paper']['kcdi']:.4f}; wrote {target}")


def lower_motor_candidates(device: Device, step: float = 0.01) -> dict[str, Any]:
    """What might explain Table 4's lower-motor force row (12.03 N·m, about 2× ours): Table 4
    under the paper-matching reading with each candidate change, (upper, lower) N·m per case.

    ``nominal``: as the report (θ = 0, zero masses, the Euclidean ball of eq 50 as W);
    ``all_samples``: maximised over the box's samples too; ``mass_*``: eq (51)'s gravity term
    with a plate (and handle) of that mass and each link 1/10 of it; ``force_box``: the force
    bounded per component (|F_x|, |F_y|, |F_z| ≤ 20 N, an L∞ box instead of the ball of eq 48-50),
    computed from T_A = G_A^uᵀ T_u (eq 34) with unit wrenches; ``bevel_x2``: a 2:1 bevel stage
    (Fig 5) on the lower motors, i.e. the nominal lower torques doubled."""
    from .._core import MassModel

    box = OrientationBox(scheme=PAPER_READING["scheme"])
    ws = dexterous_workspace(
        device, step=step, orientations=box, min_isotropy=float(PAPER_READING["min_isotropy"])
    )
    if not len(ws.points):
        return {}

    def t4(**kw: Any) -> dict[str, tuple[float, float]]:
        s = size_actuators(device, ws, **kw)
        return {c.payload: (c.upper.torque, c.lower.torque) for c in s.cases()}

    out: dict[str, Any] = {"nominal": t4(), "all_samples": t4(over="all")}
    for plate in (0.3, 1.0, 2.0):
        m = MassModel(plate, *([plate / 10] * 5))
        out[f"mass_{plate:g}kg"] = t4(masses=m)
    poses = np.column_stack([ws.points, np.zeros((len(ws.points), 3))])
    g = np.stack([device.torques(poses, np.tile(e, (len(poses), 1))) for e in np.eye(6)], axis=-1)
    f_box = 20.0 * np.sum(np.abs(g[:, :, :3]), axis=2)
    out["force_box"] = {
        "force": (float(np.nanmax(f_box[:, 0::2])), float(np.nanmax(f_box[:, 1::2])))
    }
    n = out["nominal"]
    out["bevel_x2"] = {c: (n[c][0], 2 * n[c][1]) for c in n}
    return out
