"""Settings of the optimiser (§IV.3): a frozen dataclass with the paper's defaults."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any, Literal

from ...workspace import WorkspaceSettings
from ..kcdi import VARIABLES

Objective = Literal["kcdi", "pareto"]


@dataclass(frozen=True)
class GaSettings:
    """The optimiser. Defaults: the paper's population 20 and 100 generations, 10 bits per
    variable; one-point crossover at rate 0.9, bit-flip mutation at ``mutation_rate`` per bit
    (None: 1/(7·bits)); one elite. ``norm_sample`` feasible designs drawn with ``norm_seed`` set
    the normalisation bounds (independent of ``seed`` so runs with different seeds share them)."""

    population: int = 20
    generations: int = 100
    seed: int = 1
    bits: int = 10
    objective: Objective = "kcdi"
    crossover_rate: float = 0.9
    crossover_points: int = 1
    mutation_rate: float | None = None
    n_elite: int = 1
    norm_sample: int = 40
    norm_seed: int = 0
    workspace: WorkspaceSettings = field(default_factory=WorkspaceSettings)

    def __post_init__(self) -> None:
        if self.population < 2:
            raise ValueError(f"population must be at least 2, got {self.population}")
        if self.generations < 1:
            raise ValueError(f"generations must be at least 1, got {self.generations}")
        if not 1 <= self.bits <= 52:
            raise ValueError(f"bits must be in 1..52 (exact in float64), got {self.bits}")
        if self.norm_sample < 2:
            raise ValueError(f"norm_sample must be at least 2, got {self.norm_sample}")
        if not 1 <= self.n_elite <= self.population:
            raise ValueError(f"n_elite must be in 1..population, got {self.n_elite}")
        if self.objective not in ("kcdi", "pareto"):
            raise ValueError(f"objective must be 'kcdi' or 'pareto', got {self.objective!r}")
        if not 0.0 <= self.crossover_rate <= 1.0:
            raise ValueError(f"crossover_rate must be in [0, 1], got {self.crossover_rate}")
        if self.mutation_rate is not None and not 0.0 <= self.mutation_rate <= 1.0:
            raise ValueError(f"mutation_rate must be in [0, 1], got {self.mutation_rate}")
        if self.crossover_points < 0:
            raise ValueError(
                "crossover_points must be ≥ 1, or 0 for uniform crossover, "
                f"got {self.crossover_points}"
            )

    @property
    def n_bits(self) -> int:
        return self.bits * len(VARIABLES)

    @property
    def bit_mutation_rate(self) -> float:
        return self.mutation_rate if self.mutation_rate is not None else 1.0 / self.n_bits

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["workspace"] = self.workspace.to_dict()
        d["bit_mutation_rate"] = self.bit_mutation_rate
        return d
