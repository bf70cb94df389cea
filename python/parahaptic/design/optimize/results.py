"""Results of an optimisation run: scored designs, the non-dominated set and the run's record."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

from ..._core import Design
from ..constraints import MEASURES, Constraint
from ..kcdi import VARIABLES, IndexBounds, RawIndices, design_rows, kcdi_from_indices

#: The objectives of the default front: (max V, max Σ_i, min Σ_F).
DEFAULT_FRONT = ("volume", "global_isotropy", "global_force_ratio")


@dataclass(frozen=True)
class DesignScore:
    """One design, its raw indices and KCDI (SI); ``figures``: the worst case of each feel
    measure the run evaluated (SI); ``violation``: the sum of the positive G of the run's
    constraints (0: all met)."""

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
    figures: dict[str, float] = field(default_factory=dict)
    violation: float = 0.0

    @property
    def meets_constraints(self) -> bool:
        """Feasible (a dexterous workspace) and every constraint met."""
        return self.reason is None and self.violation <= 0.0

    def value(self, name: str) -> float:
        """The measure ``name`` of this design (SI)."""
        return float(self.figures[name]) if name in self.figures else float(getattr(self, name))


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
    def feasible(self) -> bool:
        """The best design has a dexterous workspace, meets every constraint, has a finite
        value of every objective and, for the GA, a positive KCDI: false means no feasible
        design was found."""
        ok = self.best.meets_constraints and not self.non_finite_objectives
        return ok and (self.best.kcdi > 0 if self.objective == "kcdi" else True)

    @property
    def non_finite_objectives(self) -> tuple[str, ...]:
        """The objectives whose value is not finite for the best design (NaN or ±inf: no
        value; such a design is never a best, so non-empty means none had finite values)."""
        from ..constraints import parse_objective

        names = ("kcdi",) if self.objective == "kcdi" else parse_objective(self.objective)
        if self.best.reason is not None:
            return ()
        return tuple(n for n in names if not np.isfinite(self.best.value(n)))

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
            "feasible": self.feasible,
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


def scores(
    rows: ArrayLike,
    raw: RawIndices,
    bounds: IndexBounds,
    constraints: tuple[Constraint, ...] = (),
) -> list[DesignScore]:
    """Each design row with its raw indices, KCDI under ``bounds``, feel figures and the
    violation of ``constraints``."""
    from .evaluation import constraint_g

    k, vt, st, ft = kcdi_from_indices(
        raw.volume, raw.global_isotropy, raw.global_force_ratio, bounds, raw.feasible
    )
    viol = np.clip(constraint_g(raw, constraints), 0.0, None).sum(axis=1)
    feel_names: tuple[str, ...] = getattr(raw, "feel_names", ())
    feel = getattr(raw, "feel", None)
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
                figures={n: float(feel[j, i]) for i, n in enumerate(feel_names)}
                if feel is not None
                else {},
                violation=float(viol[j]),
            )
        )
    return out


def _signed(values: list[float], names: tuple[str, ...]) -> list[float]:
    return [-v if MEASURES[n].larger_is_better else v for v, n in zip(values, names, strict=True)]


def non_dominated(
    raw: RawIndices,
    names: tuple[str, ...] = DEFAULT_FRONT,
    constraints: tuple[Constraint, ...] = (),
) -> NDArray[np.intp]:
    """Indices of the feasible designs meeting ``constraints`` not dominated in the measures
    ``names`` (default: max V, max Σ_i, min Σ_F)."""
    from .evaluation import Evaluated, constraint_g

    ev = raw if isinstance(raw, Evaluated) else Evaluated(*_raw_fields(raw))
    values = np.column_stack([ev.value(n) for n in names])
    ok = raw.feasible & (np.clip(constraint_g(raw, constraints), 0.0, None).sum(axis=1) <= 0)
    ok &= np.all(np.isfinite(values), axis=1)  # a non-finite measure is no value (evaluation)
    feas = np.flatnonzero(ok)
    if len(feas) == 0:
        return feas
    F = values[feas] * np.array([-1.0 if MEASURES[n].larger_is_better else 1.0 for n in names])
    front = NonDominatedSorting().do(F, only_non_dominated_front=True)
    return np.asarray(feas[np.sort(front)], dtype=np.intp)


def _raw_fields(raw: RawIndices) -> tuple[Any, ...]:
    return (
        raw.volume,
        raw.global_isotropy,
        raw.global_force_ratio,
        raw.dexterous_nodes,
        raw.reasons,
    )


def dominating(
    front: list[DesignScore], d: DesignScore, names: tuple[str, ...] = DEFAULT_FRONT
) -> int:
    """How many front designs dominate ``d`` in the measures ``names`` (default: max V, max
    Σ_i, min Σ_F); −1 if infeasible."""
    if d.reason is not None:
        return -1
    x = np.array(_signed([d.value(n) for n in names], names))
    F = np.array([_signed([p.value(n) for n in names], names) for p in front])
    if len(F) == 0:
        return 0
    return int((np.all(F <= x, axis=1) & np.any(F < x, axis=1)).sum())
