"""The design layer: design files, the composite index KCDI and the optimiser.

Builds on the device layer (:mod:`parahaptic.device`, :mod:`parahaptic.workspace`, …) and never
imports the report layer or the CLI. :mod:`.optimize` needs pymoo (the ``optimize`` extra) and is
not imported here.
"""

from .file import DesignFileError, dumps_design, load_design, loads_design, save_design
from .kcdi import (
    EMPTY_WORKSPACE,
    VARIABLES,
    IndexBounds,
    KcdiResult,
    RawIndices,
    design_rows,
    estimate_bounds,
    kcdi,
    kcdi_from_indices,
    raw_indices,
    table1_bounds,
)

__all__ = [
    "EMPTY_WORKSPACE",
    "VARIABLES",
    "DesignFileError",
    "IndexBounds",
    "KcdiResult",
    "RawIndices",
    "design_rows",
    "dumps_design",
    "estimate_bounds",
    "kcdi",
    "kcdi_from_indices",
    "load_design",
    "loads_design",
    "raw_indices",
    "save_design",
    "table1_bounds",
]
