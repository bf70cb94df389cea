"""Results of an optimisation run: scored designs, the non-dominated set and the run's record."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

from ..._core import Design
from ..kcdi import VARIABLES, IndexBounds, RawIndices, design_rows, kcdi_from_indices


@dataclass(frozen=True)
class DesignScore:
    """One design, its raw indices and KCDI (SI)."""

    design: dict[str, float]
    kcdi: float
    v_tilde: float
    si_tilde: float
    sf_tilde: float
    volume: float
    global_isotropy: float
    global_force_ratio: float
    dexterous_nodes: int
    reason: str | None


@dataclass(frozen=True)
class OptimizeResult:
    """Result of :func:`optimize`: the best design, Table 2's design under the same bounds and
    workspace settings, the bounds, per-generation history, the non-dominated set (V, Σ_i, Σ_F)
    of every design evaluated, how many front designs dominate Table 2's design and the best
    (``placement``), and timings (``seconds_per_design``: Rust evaluation time per distinct
    design evaluated)."""

    objective: str
    seed: int
    generations: int
    settings: dict[str, Any]
    bounds: IndexBounds
    best: DesignScore
    paper: DesignScore
    history: list[dict[str, Any]]
    pareto_front: list[DesignScore]
    placement: dict[str, int]
    timing: dict[str, float]

    @property
    def best_kcdi(self) -> float:
        return self.best.kcdi

    @property
    def paper_kcdi(self) -> float:
        return self.paper.kcdi

    def best_design(self) -> Design:
        return Design(**self.best.design)

    def to_dict(self) -> dict[str, Any]:
        return {
            "objective": self.objective,
            "seed": self.seed,
            "generations": self.generations,
            "best_kcdi": self.best.kcdi,
            "paper_kcdi": self.paper.kcdi,
            "best_design": self.best.design,
            "best": asdict(self.best),
            "paper": asdict(self.paper),
            "bounds": self.bounds.to_dict(),
            "settings": self.settings,
            "history": self.history,
            "pareto_front": [asdict(p) for p in self.pareto_front],
            "placement": self.placement,
            "timing": self.timing,
            "units": "SI: m, m³; Σ_F in m (torque per unit wrench)",
        }


def scores(rows: ArrayLike, raw: RawIndices, bounds: IndexBounds) -> list[DesignScore]:
    """Each design row with its raw indices and KCDI under ``bounds``."""
    k, vt, st, ft = kcdi_from_indices(
        raw.volume, raw.global_isotropy, raw.global_force_ratio, bounds, raw.feasible
    )
    names = (*VARIABLES, "r_b1", "l12")
    out = []
    for j, r in enumerate(design_rows(rows)):
        out.append(
            DesignScore(
                design={n: float(v) for n, v in zip(names, r, strict=True)},
                kcdi=float(k[j]),
                v_tilde=float(vt[j]),
                si_tilde=float(st[j]),
                sf_tilde=float(ft[j]),
                volume=float(raw.volume[j]),
                global_isotropy=float(raw.global_isotropy[j]),
                global_force_ratio=float(raw.global_force_ratio[j]),
                dexterous_nodes=int(raw.dexterous_nodes[j]),
                reason=raw.reasons[j],
            )
        )
    return out


def non_dominated(raw: RawIndices) -> NDArray[np.intp]:
    """Indices of the feasible designs not dominated in (max V, max Σ_i, min Σ_F)."""
    feas = np.flatnonzero(raw.feasible)
    if len(feas) == 0:
        return feas
    F = np.column_stack(
        [-raw.volume[feas], -raw.global_isotropy[feas], raw.global_force_ratio[feas]]
    )
    front = NonDominatedSorting().do(F, only_non_dominated_front=True)
    return np.asarray(feas[np.sort(front)], dtype=np.intp)


def dominating(front: list[DesignScore], d: DesignScore) -> int:
    """How many front designs dominate ``d`` in (max V, max Σ_i, min Σ_F); −1 if infeasible."""
    if d.reason is not None:
        return -1
    x = np.array([-d.volume, -d.global_isotropy, d.global_force_ratio])
    F = np.array([[-p.volume, -p.global_isotropy, p.global_force_ratio] for p in front])
    if len(F) == 0:
        return 0
    return int((np.all(F <= x, axis=1) & np.any(F < x, axis=1)).sum())
