"""Population evaluation inside pymoo's ``Problem``: V, Σ_i, Σ_F of each decoded design, and
the objectives (−KCDI for the GA; (−V, −Σ_i, Σ_F) with a feasibility constraint for NSGA-II).

One Rust batch (``design_indices``) per generation for the designs not already evaluated — a GA
repeats many chromosomes, so evaluations are cached by decoded design — or, with a Dask client,
chunks of that batch evaluated on the workers and gathered in order.

References: eq (43)-(47); model.md §8.
"""

from __future__ import annotations

import asyncio
import sys
import time
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from pymoo.core.problem import Problem

from ...workspace import WorkspaceSettings
from ..kcdi import (
    VARIABLES,
    IndexBounds,
    RawIndices,
    design_rows,
    kcdi_from_indices,
)
from ..kcdi import raw_indices as _raw_indices
from .encoding import decode
from .settings import Objective

#: One cache entry: V, Σ_i, Σ_F, dexterous nodes, reason.
CacheEntry = tuple[float, float, float, int, str | None]


def evaluate_chunk(rows: NDArray[np.float64], settings: WorkspaceSettings) -> RawIndices:
    """Worker task: one Rust batch (picklable, module level for Dask)."""
    return _raw_indices(rows, settings)


#: How often a Dask run checks, while waiting for its tasks, that a worker is still there, s.
WAIT_POLL_S = 5.0


class CachedEvaluator:
    """V, Σ_i, Σ_F of design rows, each distinct design evaluated once; locally in one Rust batch
    or on a Dask ``client`` in ``chunks`` gathered in order. The cache is plain data and pickles
    (with the checkpoint); the client does not (it is dropped and re-attached on resume)."""

    def __init__(
        self, settings: WorkspaceSettings, client: Any = None, chunks: int | None = None
    ) -> None:
        self.settings = settings
        self.client = client
        self.chunks = chunks
        self.cache: dict[tuple[float, ...], CacheEntry] = {}
        self.n_evaluated = 0
        self.seconds = 0.0

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state["client"] = None
        return state

    def _wait(self, futures: list[Any]) -> None:
        """Wait for the tasks, saying so once when every worker is gone meanwhile (the tasks
        then wait for a new worker; without this the run would hang silently)."""
        from distributed import wait

        warned = False
        while True:
            try:
                wait(futures, timeout=WAIT_POLL_S)
                return
            except (TimeoutError, asyncio.TimeoutError):
                if not warned and not self.client.scheduler_info().get("workers"):
                    print(
                        "parahaptic: every Dask worker was lost during the generation; waiting "
                        "for one (Ctrl-C to stop; the checkpoint is kept, resume with --resume)",
                        file=sys.stderr,
                        flush=True,
                    )
                    warned = True

    def _compute(self, rows: NDArray[np.float64]) -> RawIndices:
        if self.client is None:
            return _raw_indices(rows, self.settings)
        workers = len(self.client.scheduler_info().get("workers", {}))
        if workers == 0:
            # Every worker lost (or none started yet): say so instead of a silent hang.
            print(
                "parahaptic: no Dask worker connected to the scheduler; waiting for one "
                "(Ctrl-C to stop; the checkpoint is kept, resume with --resume)",
                file=sys.stderr,
                flush=True,
            )
            self.client.wait_for_workers(1)
        n = self.chunks or max(1, workers)
        parts = [p for p in np.array_split(rows, min(n, len(rows))) if len(p)]
        futures = [self.client.submit(evaluate_chunk, p, self.settings, pure=False) for p in parts]
        self._wait(futures)
        got: list[RawIndices] = self.client.gather(futures)
        return RawIndices(
            np.concatenate([g.volume for g in got]),
            np.concatenate([g.global_isotropy for g in got]),
            np.concatenate([g.global_force_ratio for g in got]),
            np.concatenate([g.dexterous_nodes for g in got]),
            [r for g in got for r in g.reasons],
        )

    def __call__(self, x: ArrayLike) -> RawIndices:
        rows = design_rows(x)
        keys = [tuple(float(v) for v in r) for r in rows]
        todo = list(dict.fromkeys(k for k in keys if k not in self.cache))
        if todo:
            t0 = time.perf_counter()
            r = self._compute(np.array(todo))
            self.seconds += time.perf_counter() - t0
            self.n_evaluated += len(todo)
            for j, k in enumerate(todo):
                self.cache[k] = (
                    float(r.volume[j]),
                    float(r.global_isotropy[j]),
                    float(r.global_force_ratio[j]),
                    int(r.dexterous_nodes[j]),
                    r.reasons[j],
                )
        vals = [self.cache[k] for k in keys]
        return RawIndices(
            np.array([v[0] for v in vals]),
            np.array([v[1] for v in vals]),
            np.array([v[2] for v in vals]),
            np.array([v[3] for v in vals], dtype=np.int64),
            [v[4] for v in vals],
        )


def objectives(
    raw: RawIndices, bounds: IndexBounds, objective: Objective
) -> tuple[NDArray[np.float64], NDArray[np.float64] | None, NDArray[np.float64]]:
    """pymoo's F (and G, None for the GA) and the KCDI of evaluated designs."""
    k, *_ = kcdi_from_indices(
        raw.volume, raw.global_isotropy, raw.global_force_ratio, bounds, raw.feasible
    )
    if objective == "kcdi":
        return -k[:, None], None, k
    feas = raw.feasible
    worst_sf = max(bounds.global_force_ratio[1], 1.0) * 10.0
    F = np.column_stack(
        [
            -np.where(feas, raw.volume, 0.0),
            -np.where(feas, raw.global_isotropy, 0.0),
            np.where(feas, raw.global_force_ratio, worst_sf),
        ]
    )
    G = (0.5 - raw.dexterous_nodes.astype(float))[:, None]  # feasible: at least one node
    return F, G, k


class DesignProblem(Problem):
    """The binary design problem: ``n_bits`` = 7·bits boolean variables, evaluated by
    ``evaluator`` against the normalisation ``bounds``. Besides F (and G) each individual gets
    ``kcdi`` and ``feasible_design`` (pymoo reserves ``feasible``). Pickles with the algorithm
    (the evaluator's cache with it, not its client)."""

    def __init__(
        self,
        n_bits: int,
        objective: Objective,
        bounds: IndexBounds | None = None,
        evaluator: CachedEvaluator | None = None,
    ) -> None:
        n_obj, n_constr = (1, 0) if objective == "kcdi" else (3, 1)
        super().__init__(n_var=n_bits, n_obj=n_obj, n_ieq_constr=n_constr, xl=0, xu=1, vtype=bool)
        self.bits = n_bits // len(VARIABLES)
        self.objective: Objective = objective
        self.bounds = bounds
        self.evaluator = evaluator

    def _evaluate(
        self, x: NDArray[np.bool_], out: dict[str, Any], *args: Any, **kwargs: Any
    ) -> None:
        if self.evaluator is None or self.bounds is None:
            raise RuntimeError("DesignProblem needs an evaluator and bounds to evaluate designs")
        raw = self.evaluator(decode(x, self.bits))
        F, G, k = objectives(raw, self.bounds, self.objective)
        out["F"] = F
        if G is not None:
            out["G"] = G
        out["kcdi"] = k
        out["feasible_design"] = raw.feasible
