"""Optimum design (§IV.3): the paper's binary GA on KCDI, and NSGA-II on (V, Σ_i, Σ_F), on pymoo.

The pieces, each in its module:

============== ==================================================================================
encoding       eq (47): the binary chromosome ↔ the seven Table 1 variables (m)
operators      roulette-wheel selection, elitist survival, the pymoo algorithm of the settings
evaluation     the evaluation inside pymoo's ``Problem`` (cached, local or on Dask) and objectives
settings       :class:`GaSettings`
results        :class:`DesignScore`, :class:`OptimizeResult`, the non-dominated set
run            :func:`optimize`: the ask/evaluate/tell loop with a checkpoint every generation
============== ==================================================================================

Writing the outputs (``result.json``, ``best.toml``, figures) is the report layer's
(:func:`parahaptic.report.write_optimize_outputs`).

References: eq (46), (47); model.md §8.
"""

from .encoding import decode, encode
from .evaluation import CachedEvaluator, DesignProblem, evaluate_chunk, objectives
from .operators import (
    ElitistSurvival,
    RouletteWheelSelection,
    make_algorithm,
    roulette_probabilities,
)
from .results import DesignScore, OptimizeResult, dominating, non_dominated, scores
from .run import CHECKPOINT, CHECKPOINT_VERSION, CheckpointError, optimize
from .settings import GaSettings, Objective

__all__ = [
    "CHECKPOINT",
    "CHECKPOINT_VERSION",
    "CheckpointError",
    "CachedEvaluator",
    "DesignProblem",
    "DesignScore",
    "ElitistSurvival",
    "GaSettings",
    "Objective",
    "OptimizeResult",
    "RouletteWheelSelection",
    "decode",
    "dominating",
    "encode",
    "evaluate_chunk",
    "make_algorithm",
    "non_dominated",
    "objectives",
    "optimize",
    "roulette_probabilities",
    "scores",
]
