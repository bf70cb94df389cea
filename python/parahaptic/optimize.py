"""Optimum design (§IV.3): the paper's binary GA on KCDI, and NSGA-II on (V, Σ_i, Σ_F), on pymoo.

Symbols
=======
=========  ===============================================================================
x_i        design variable i of Table 1 (``composite.VARIABLES``), m
a_i, b_i   its bounds (Table 1), m
n_i        bits per variable (``bits``, the same for every variable)
f(x)       KCDI (eq 46), maximised; pymoo minimises −KCDI
=========  ===============================================================================

The GA (``objective="kcdi"``) follows §IV.3: a binary chromosome of 7·n bits decoded by eq (47),
most significant bit first; a random initial population of 20; roulette-wheel selection
proportional to fitness (:class:`RouletteWheelSelection`, a pymoo ``Selection``); crossover
(pymoo's k-point crossover, default one point, rate 0.9) and bit-flip mutation (default rate
1/(7·n) per bit); generational replacement keeping the ``n_elite`` best individuals of parents
and offspring (:class:`ElitistSurvival`, a pymoo ``Survival``), so the best design found is never
lost. pymoo draws every random number from one seeded ``numpy.random.Generator`` held by the
algorithm, so a run repeats exactly and a pickled algorithm resumes exactly.

Roulette wheel with zero fitness (model.md §8): most random designs have no dexterous workspace
and score 0. Individuals of fitness 0 get no slot while any individual has positive fitness; when
every fitness is 0 the wheel is uniform (each individual equally likely).

Population evaluation: one Rust batch (``design_indices``) per generation for the designs not
already evaluated — a GA repeats many chromosomes, so evaluations are cached by decoded design —
or, with a Dask client, chunks of that batch evaluated on the workers and gathered in order.

References: eq (46), (47); model.md §8.
"""

from __future__ import annotations

import json
import os
import pickle
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.algorithms.soo.nonconvex.ga import GA
from pymoo.core.problem import Problem
from pymoo.core.selection import Selection
from pymoo.core.survival import Survival
from pymoo.operators.crossover.pntx import PointCrossover
from pymoo.operators.crossover.ux import UniformCrossover
from pymoo.operators.mutation.bitflip import BitflipMutation
from pymoo.operators.sampling.rnd import BinaryRandomSampling
from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

from ._core import Design
from .composite import (
    VARIABLES,
    IndexBounds,
    RawIndices,
    WorkspaceSettings,
    design_rows,
    estimate_bounds,
    kcdi_from_indices,
    raw_indices,
    table1_bounds,
)

Objective = Literal["kcdi", "pareto"]
CHECKPOINT = "checkpoint.pkl"
CHECKPOINT_VERSION = 1


# ---------------------------------------------------------------------------------------------
# Encoding (eq 47)
# ---------------------------------------------------------------------------------------------


def decode(
    chromosomes: np.ndarray,
    bits: int,
    lower: np.ndarray | None = None,
    upper: np.ndarray | None = None,
) -> np.ndarray:
    """Design variables (M, 7) in m from binary chromosomes (M, 7·bits), MSB first per variable:
    x_i = a_i + dec(bits_i)(b_i − a_i)/(2^n_i − 1).

    References: eq (47).
    """
    if bits < 1 or bits > 52:
        raise ValueError(f"bits must be in 1..52 (exact in float64), got {bits}")
    lo, hi = table1_bounds() if lower is None or upper is None else (lower, upper)
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    c = np.atleast_2d(np.asarray(chromosomes)).astype(bool)
    n = len(lo)
    if c.shape[1] != n * bits:
        raise ValueError(f"chromosomes must have {n}·{bits} = {n * bits} bits, got {c.shape[1]}")
    weights = 2.0 ** np.arange(bits - 1, -1, -1)
    dec = c.reshape(len(c), n, bits).astype(float) @ weights
    return lo + dec * (hi - lo) / (2.0**bits - 1.0)


def encode(
    x: np.ndarray, bits: int, lower: np.ndarray | None = None, upper: np.ndarray | None = None
) -> np.ndarray:
    """The chromosome (M, 7·bits) whose eq (47) decoding is nearest to ``x`` (M, 7), m."""
    lo, hi = table1_bounds() if lower is None or upper is None else (lower, upper)
    x = np.atleast_2d(np.asarray(x, dtype=float))
    k = np.rint((x - lo) / (hi - lo) * (2**bits - 1)).astype(np.int64).clip(0, 2**bits - 1)
    shifts = np.arange(bits - 1, -1, -1)
    return ((k[..., None] >> shifts) & 1).astype(bool).reshape(len(x), -1)


# ---------------------------------------------------------------------------------------------
# Operators the paper uses and pymoo lacks
# ---------------------------------------------------------------------------------------------


def roulette_probabilities(fitness: np.ndarray) -> np.ndarray:
    """Selection probabilities proportional to ``fitness`` (negative and NaN count as 0); uniform
    when every fitness is 0."""
    f = np.clip(np.nan_to_num(np.asarray(fitness, dtype=float), nan=0.0), 0.0, None)
    total = f.sum()
    if not total > 0:
        return np.full(len(f), 1.0 / len(f))
    return f / total


class RouletteWheelSelection(Selection):
    """Roulette-wheel (fitness-proportionate) selection for a single objective F = −fitness,
    as in §IV.3: each of the ``n_select · n_parents`` parents is drawn independently with
    probability fitness/Σfitness; uniform when all fitness is 0 (:func:`roulette_probabilities`).
    """

    def _do(self, problem, pop, n_select, n_parents, *args, random_state=None, **kwargs):
        F = pop.get("F")
        if F.ndim != 2 or F.shape[1] != 1:
            raise ValueError(
                f"roulette-wheel selection needs one objective, got F of shape {F.shape}"
            )
        p = roulette_probabilities(-F[:, 0])
        # inverse-CDF draws: one uniform number per slot of the wheel
        cdf = np.cumsum(p)
        cdf[-1] = 1.0
        u = random_state.random(n_select * n_parents)
        idx = np.searchsorted(cdf, u, side="right").clip(0, len(p) - 1)
        return idx.reshape(n_select, n_parents)


class ElitistSurvival(Survival):
    """Generational replacement with elitism: the ``n_elite`` best of parents and offspring
    survive, the rest of the new population is the offspring in order. The best design found is
    never lost."""

    def __init__(self, n_elite: int = 1) -> None:
        super().__init__(filter_infeasible=False)
        if n_elite < 1:
            raise ValueError(f"n_elite must be at least 1 (the best design is kept), got {n_elite}")
        self.n_elite = n_elite

    def _do(self, problem, pop, *args, n_survive=None, algorithm=None, **kwargs):
        F = pop.get("F")[:, 0]
        parents = getattr(algorithm, "pop", None)
        n_par = len(parents) if parents is not None and parents is not pop else 0
        order = np.argsort(F, kind="stable")
        elite = list(order[: min(self.n_elite, n_survive)])
        chosen = set(elite)
        rest = [i for i in range(n_par, len(pop)) if i not in chosen]
        rest += [i for i in order if i < n_par and i not in chosen]  # only if too few offspring
        return pop[np.array(elite + rest[: n_survive - len(elite)], dtype=int)]


# ---------------------------------------------------------------------------------------------
# Settings and evaluation
# ---------------------------------------------------------------------------------------------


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


def _evaluate_chunk(rows: np.ndarray, settings: WorkspaceSettings) -> RawIndices:
    """Worker task: one Rust batch (picklable, module level for Dask)."""
    return raw_indices(rows, settings)


class CachedEvaluator:
    """V, Σ_i, Σ_F of design rows, each distinct design evaluated once; locally in one Rust batch
    or on a Dask ``client`` in ``chunks`` gathered in order. The cache is plain data (saved with
    the checkpoint); the client is not."""

    def __init__(self, settings: WorkspaceSettings, client: Any = None, chunks: int | None = None):
        self.settings = settings
        self.client = client
        self.chunks = chunks
        self.cache: dict[tuple[float, ...], tuple[float, float, float, int, str | None]] = {}
        self.n_evaluated = 0
        self.seconds = 0.0

    def state(self) -> dict[str, Any]:
        return {"cache": self.cache, "n_evaluated": self.n_evaluated, "seconds": self.seconds}

    def restore(self, state: dict[str, Any]) -> None:
        self.cache = state["cache"]
        self.n_evaluated = state["n_evaluated"]
        self.seconds = state["seconds"]

    def _compute(self, rows: np.ndarray) -> RawIndices:
        if self.client is None:
            return raw_indices(rows, self.settings)
        n = self.chunks or max(1, len(self.client.scheduler_info().get("workers", {})))
        parts = [p for p in np.array_split(rows, min(n, len(rows))) if len(p)]
        futures = [self.client.submit(_evaluate_chunk, p, self.settings, pure=False) for p in parts]
        got = self.client.gather(futures)
        return RawIndices(
            np.concatenate([g.volume for g in got]),
            np.concatenate([g.global_isotropy for g in got]),
            np.concatenate([g.global_force_ratio for g in got]),
            np.concatenate([g.dexterous_nodes for g in got]),
            [r for g in got for r in g.reasons],
        )

    def __call__(self, x: np.ndarray) -> RawIndices:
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


class DesignProblem(Problem):
    """The binary design problem: 7·bits boolean variables. Evaluation is done by the caller
    (ask/tell), so the problem stays plain data and pickles with the algorithm."""

    def __init__(self, n_bits: int, objective: Objective):
        n_obj, n_constr = (1, 0) if objective == "kcdi" else (3, 1)
        super().__init__(n_var=n_bits, n_obj=n_obj, n_ieq_constr=n_constr, xl=0, xu=1, vtype=bool)

    def _evaluate(self, x, out, *args, **kwargs):
        raise RuntimeError("DesignProblem is evaluated through ask/tell by parahaptic.optimize")


def make_algorithm(s: GaSettings):
    """The pymoo algorithm for ``s`` (not yet set up)."""
    crossover = (
        UniformCrossover(prob=s.crossover_rate)
        if s.crossover_points == 0
        else PointCrossover(n_points=s.crossover_points, prob=s.crossover_rate)
    )
    mutation = BitflipMutation(prob=1.0, prob_var=s.bit_mutation_rate)
    if s.objective == "kcdi":
        return GA(
            pop_size=s.population,
            sampling=BinaryRandomSampling(),
            selection=RouletteWheelSelection(),
            crossover=crossover,
            mutation=mutation,
            survival=ElitistSurvival(s.n_elite),
            eliminate_duplicates=False,
            n_offsprings=s.population,
        )
    return NSGA2(
        pop_size=s.population,
        sampling=BinaryRandomSampling(),
        crossover=crossover,
        mutation=mutation,
        eliminate_duplicates=False,
    )


# ---------------------------------------------------------------------------------------------
# Results
# ---------------------------------------------------------------------------------------------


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


def _scores(rows: np.ndarray, raw: RawIndices, bounds: IndexBounds) -> list[DesignScore]:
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


def _objectives(raw: RawIndices, bounds: IndexBounds, objective: Objective):
    """pymoo's F (and G) for evaluated designs."""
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


def non_dominated(raw: RawIndices) -> np.ndarray:
    """Indices of the feasible designs not dominated in (max V, max Σ_i, min Σ_F)."""
    feas = np.flatnonzero(raw.feasible)
    if len(feas) == 0:
        return feas
    F = np.column_stack(
        [-raw.volume[feas], -raw.global_isotropy[feas], raw.global_force_ratio[feas]]
    )
    front = NonDominatedSorting().do(F, only_non_dominated_front=True)
    return feas[np.sort(front)]


# ---------------------------------------------------------------------------------------------
# The run: ask/tell with an atomic checkpoint every generation
# ---------------------------------------------------------------------------------------------


def _atomic_pickle(obj: Any, path: Path) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            pickle.dump(obj, f, protocol=pickle.HIGHEST_PROTOCOL)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _atomic_text(text: str, path: Path) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".", suffix=".tmp")
    with os.fdopen(fd, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)


def _settings_key(s: GaSettings) -> dict[str, Any]:
    return s.to_dict()


def optimize(
    settings: GaSettings | None = None,
    out_dir: str | os.PathLike | None = None,
    resume: bool = False,
    client: Any = None,
    chunks: int | None = None,
    progress: bool = False,
    stop_after: int | None = None,
    bounds: IndexBounds | None = None,
) -> OptimizeResult:
    """Run the GA (``objective="kcdi"``) or NSGA-II (``"pareto"``) of ``settings``.

    ``out_dir``: where ``checkpoint.pkl`` is written atomically after every generation (a killed
    run loses at most the generation in progress); ``resume=True`` continues from it and gives
    the same result as an uninterrupted run (the checkpoint must come from the same settings).
    ``client``: a ``dask.distributed.Client`` to evaluate on. ``stop_after``: return after that
    many generations of this call (as a kill would; for tests). ``bounds``: normalisation bounds
    (default: :func:`estimate_bounds` with ``norm_sample``, ``norm_seed``).
    """
    s = settings or GaSettings()
    ck = Path(out_dir) / CHECKPOINT if out_dir is not None else None
    if ck is not None:
        ck.parent.mkdir(parents=True, exist_ok=True)
    ev = CachedEvaluator(s.workspace, client, chunks)
    history: list[dict[str, Any]] = []
    if resume:
        if ck is None or not ck.exists():
            raise FileNotFoundError(f"--resume: no checkpoint at {ck}")
        with open(ck, "rb") as f:
            state = pickle.load(f)
        if state["version"] != CHECKPOINT_VERSION or state["settings"] != _settings_key(s):
            diff = {
                k: (v, state["settings"].get(k))
                for k, v in _settings_key(s).items()
                if state["settings"].get(k) != v
            }
            raise ValueError(f"checkpoint {ck} was written with other settings (now, then): {diff}")
        algorithm = state["algorithm"]
        bounds = IndexBounds.from_dict(state["bounds"])
        history = state["history"]
        ev.restore(state["evaluator"])
        wall0 = state["wall"]
    else:
        bounds = bounds or estimate_bounds(s.norm_sample, s.norm_seed, s.workspace)
        algorithm = make_algorithm(s)
        algorithm.setup(
            DesignProblem(s.n_bits, s.objective),
            termination=("n_gen", s.generations),
            seed=s.seed,
            verbose=False,
        )
        wall0 = 0.0
    t_start = time.perf_counter()

    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(
            total=s.generations,
            initial=len(history),
            unit="gen",
            desc=f"{s.objective} ({s.population}×{s.generations})",
        )
    done_now = 0
    try:
        while algorithm.has_next():
            if stop_after is not None and done_now >= stop_after:
                break
            pop = algorithm.ask()
            x = decode(pop.get("X"), s.bits)
            raw = ev(x)
            F, G, k = _objectives(raw, bounds, s.objective)
            pop.set("F", F)
            if G is not None:
                pop.set("G", G)
            algorithm.tell(infills=pop)
            # the population after survival (elitism): its best is the best found so far
            kp = _population_kcdi(algorithm.pop, s, ev, bounds)
            history.append(
                {
                    "generation": len(history) + 1,
                    "best_kcdi": float(max(kp.max(), history[-1]["best_kcdi"] if history else 0.0)),
                    "population_best_kcdi": float(kp.max()),
                    "mean_kcdi": float(kp.mean()),
                    "offspring_mean_kcdi": float(k.mean()),
                    "offspring_feasible": int(raw.feasible.sum()),
                    "distinct_evaluated": int(ev.n_evaluated),
                }
            )
            done_now += 1
            if ck is not None:
                _atomic_pickle(
                    {
                        "version": CHECKPOINT_VERSION,
                        "settings": _settings_key(s),
                        "algorithm": algorithm,
                        "bounds": bounds.to_dict(),
                        "history": history,
                        "evaluator": ev.state(),
                        "wall": wall0 + time.perf_counter() - t_start,
                    },
                    ck,
                )
            if bar is not None:
                bar.set_postfix(
                    best=f"{history[-1]['best_kcdi']:.4f}", mean=f"{history[-1]['mean_kcdi']:.4f}"
                )
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    wall = wall0 + time.perf_counter() - t_start
    return _result(algorithm, s, ev, bounds, history, wall)


def _population_kcdi(pop, s: GaSettings, ev: CachedEvaluator, bounds: IndexBounds) -> np.ndarray:
    raw = ev(decode(pop.get("X"), s.bits))
    k, *_ = kcdi_from_indices(
        raw.volume, raw.global_isotropy, raw.global_force_ratio, bounds, raw.feasible
    )
    return k


def _dominating(front: list[DesignScore], d: DesignScore) -> int:
    """How many front designs dominate ``d`` in (max V, max Σ_i, min Σ_F); −1 if infeasible."""
    if d.reason is not None:
        return -1
    x = np.array([-d.volume, -d.global_isotropy, d.global_force_ratio])
    F = np.array([[-p.volume, -p.global_isotropy, p.global_force_ratio] for p in front])
    if len(F) == 0:
        return 0
    return int((np.all(F <= x, axis=1) & np.any(F < x, axis=1)).sum())


def _result(
    algorithm,
    s: GaSettings,
    ev: CachedEvaluator,
    bounds: IndexBounds,
    history: list[dict[str, Any]],
    wall: float,
) -> OptimizeResult:
    # every design evaluated, in first-evaluated order (deterministic)
    keys = list(ev.cache)
    all_rows = np.array(keys)
    all_raw = ev(all_rows)
    all_scores = _scores(all_rows, all_raw, bounds)
    if s.objective == "kcdi":
        x = decode(algorithm.pop.get("X"), s.bits)
        pop_scores = _scores(x, ev(x), bounds)
        best = max(pop_scores, key=lambda d: d.kcdi)  # first of the ties: the elite
    front = [all_scores[i] for i in non_dominated(all_raw)]
    if s.objective == "pareto":
        # a dominated design never has a larger KCDI, so the front holds the KCDI optimum
        best = max(front or all_scores, key=lambda d: d.kcdi)
    paper = Design.paper()
    t0 = time.perf_counter()
    paper_rows = design_rows(paper)
    paper_score = _scores(paper_rows, raw_indices(paper_rows, s.workspace), bounds)[0]
    t_paper = time.perf_counter() - t0
    n_gen = len(history)
    placement = {
        "paper_dominated_by": _dominating(front, paper_score),
        "best_dominated_by": _dominating(front, best),
    }
    timing = {
        "wall_seconds": wall,
        "evaluation_seconds": ev.seconds,
        "distinct_designs_evaluated": ev.n_evaluated,
        "designs_requested": n_gen * s.population,
        "seconds_per_design": ev.seconds / ev.n_evaluated if ev.n_evaluated else float("nan"),
        "paper_design_seconds": t_paper,
    }
    return OptimizeResult(
        objective=s.objective,
        seed=s.seed,
        generations=n_gen,
        settings=s.to_dict(),
        bounds=bounds,
        best=best,
        paper=paper_score,
        history=history,
        pareto_front=front,
        placement=placement,
        timing=timing,
    )


# ---------------------------------------------------------------------------------------------
# Outputs
# ---------------------------------------------------------------------------------------------


def write_design_toml(
    design: Design, path: Path, name: str = "", lower_motor: str = "vertical"
) -> None:
    """Write ``design`` as a design file (TOML, lengths in mm with explicit units) in the format
    of :mod:`parahaptic.design_file`, atomically."""
    try:
        from .design_file import dumps_design
    except ImportError:  # design_file.py not present: the same format, written here
        dumps_design = None
    if dumps_design is not None:
        text = dumps_design(design, lower_motor, name or None)
    else:
        lines = ['# parahaptic design file: lengths as "<number> <unit>"']
        if name:
            lines.append(f"name = {json.dumps(name, ensure_ascii=False)}")
        lines.append(f'lower_motor = "{lower_motor}"')
        lines += [f'{k:4s} = "{v * 1e3:.6f} mm"' for k, v in design.to_dict().items()]
        text = "\n".join(lines) + "\n"
    _atomic_text(text, path)


def write_outputs(result: OptimizeResult, out_dir: str | os.PathLike) -> dict[str, Path]:
    """``result.json``, ``best.toml``, ``convergence.png`` and ``pareto.png`` in ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {
        "result": out / "result.json",
        "best": out / "best.toml",
        "convergence": out / "convergence.png",
        "pareto": out / "pareto.png",
    }
    _atomic_text(json.dumps(result.to_dict(), indent=2, allow_nan=True) + "\n", paths["result"])
    write_design_toml(
        result.best_design(),
        paths["best"],
        f"{result.objective} optimum, KCDI {result.best_kcdi:.6f}, seed {result.seed}",
        result.bounds.settings.lower_motor,
    )
    from . import optimize_plots

    optimize_plots.convergence(result, paths["convergence"])
    optimize_plots.pareto(result, paths["pareto"])
    return paths
