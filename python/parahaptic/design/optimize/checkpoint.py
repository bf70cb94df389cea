"""The optimiser's checkpoint: the run state as plain data (JSON), never code.

What is stored (``checkpoint.json``, written atomically after every generation): the settings,
the normalisation bounds, the history, the wall time so far, pymoo's counters, the random
generator's state (the bit generator's ``state`` dict), every individual of the population and
of the last offspring (each of its arrays with dtype and shape, its evaluated set and its data),
and the evaluator's cache (design row → V, Σ_i, Σ_F, dexterous nodes, reason, feel figures).
The settings include the constraints and the physical data: a resume with others is refused. A
version and a SHA-256 of the canonical JSON guard it: a corrupt, truncated, foreign-version or
edited file is a :class:`CheckpointError` naming the file and what is wrong.

:func:`restore` rebuilds the pymoo algorithm from it: the algorithm of the same settings set up
again (so every operator is this code's, not the file's), then the population, offspring,
counters and generator state put back. Floats round-trip exactly through JSON (shortest repr),
so a resumed run equals an uninterrupted one bit for bit.

The file is strict JSON (RFC 8259: no ``NaN`` or ``Infinity`` tokens, written with
``allow_nan=False``): a non-finite float (pymoo's crowding distance ``inf`` of a front's extreme
designs, the NaN indices of an infeasible design in the cache) is written as the string
``"nan"``, ``"inf"`` or ``"-inf"`` and read back as that float where the state holds a number
(array values, individual data, cache values, history); the strings are the spellings of
:func:`..file.physical_to_dict`. Version 4 files, written before this with the bare tokens, are
still read.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import time
from pathlib import Path
from typing import Any

import numpy as np
from pymoo.core.algorithm import Algorithm
from pymoo.core.individual import Individual
from pymoo.core.population import Population

from ..file import atomic_write
from ..kcdi import IndexBounds
from .evaluation import CachedEvaluator, DesignProblem, make_evaluator
from .operators import make_algorithm
from .settings import GaSettings

CHECKPOINT = "checkpoint.json"
FORMAT = "parahaptic-optimize-checkpoint"
VERSION = 5
#: Older versions :func:`load` still reads (4: non-finite floats as bare NaN/Infinity tokens).
READABLE_VERSIONS = (4, 5)
#: How a non-finite float is spelled in the file, and back.
NONFINITE = {"nan": math.nan, "inf": math.inf, "-inf": -math.inf}


class CheckpointError(ValueError):
    """A checkpoint that cannot be used: the message names the file and what is wrong."""


def _array(a: np.ndarray) -> dict[str, Any]:
    return {"dtype": a.dtype.str, "shape": list(a.shape), "values": a.ravel().tolist()}


def _number(v: Any) -> Any:
    """A number of the file: ``"nan"``, ``"inf"``, ``"-inf"`` as floats, numbers as they are;
    anything else is malformed."""
    if isinstance(v, str):
        if v not in NONFINITE:
            raise ValueError(f"number {v!r}")
        return NONFINITE[v]
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ValueError(f"number {v!r}")
    return v


def strict(obj: Any) -> Any:
    """``obj`` (plain data) with every non-finite float replaced by its string of
    :data:`NONFINITE`: what ``json.dumps(..., allow_nan=False)`` accepts."""
    if isinstance(obj, float) and not math.isfinite(obj):
        return "nan" if math.isnan(obj) else ("inf" if obj > 0 else "-inf")
    if isinstance(obj, dict):
        return {k: strict(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [strict(v) for v in obj]
    return obj


def _from_array(d: dict[str, Any]) -> np.ndarray:
    dtype = np.dtype(d["dtype"])
    if dtype.kind not in "biuf":
        raise ValueError(f"array of dtype {dtype}")
    values = d["values"]
    if not isinstance(values, list):
        raise ValueError(f"array values {values!r}")
    if dtype.kind == "f":
        values = [_number(v) for v in values]
    return np.array(values, dtype=dtype).reshape(d["shape"])


def _scalar(v: Any) -> Any:
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v)
    if isinstance(v, np.ndarray):
        return {"array": _array(v)}
    raise TypeError(f"individual data of type {type(v).__name__}")


def _from_scalar(v: Any) -> Any:
    if isinstance(v, dict):
        return _from_array(v["array"])
    if isinstance(v, str) and v in NONFINITE:
        return NONFINITE[v]
    if not isinstance(v, (bool, int, float)):
        raise ValueError(f"individual data {v!r}")
    return v


def _individual(ind: Individual) -> dict[str, Any]:
    arrays = {k: _array(v) for k, v in vars(ind).items() if isinstance(v, np.ndarray)}
    return {
        "arrays": arrays,
        "evaluated": sorted(ind.evaluated),
        "data": {k: _scalar(v) for k, v in ind.data.items()},
    }


def _from_individual(d: dict[str, Any]) -> Individual:
    ind = Individual()
    for k, v in d["arrays"].items():
        if not (k.startswith("_") and hasattr(ind, k)):
            raise ValueError(f"individual field {k!r}")
        setattr(ind, k, _from_array(v))
    ind.evaluated = {str(e) for e in d["evaluated"]}
    ind.data = {str(k): _from_scalar(v) for k, v in d["data"].items()}
    return ind


def _population(pop: Population | None) -> list[dict[str, Any]] | None:
    return None if pop is None else [_individual(ind) for ind in pop]


def _from_population(d: list[dict[str, Any]] | None) -> Population | None:
    return None if d is None else Population.create(*[_from_individual(i) for i in d])


def state_of(
    algorithm: Algorithm,
    settings: GaSettings,
    bounds: IndexBounds,
    evaluator: CachedEvaluator,
    history: list[dict[str, Any]],
    wall: float,
) -> dict[str, Any]:
    """The run state as plain data."""
    return {
        "settings": settings.to_dict(),
        "bounds": bounds.to_dict(),
        "history": history,
        "wall": float(wall),
        "n_iter": int(algorithm.n_iter),
        "n_eval": int(algorithm.evaluator.n_eval),
        "rng": algorithm.random_state.bit_generator.state,
        "pop": _population(algorithm.pop),
        "off": _population(algorithm.off),
        "cache": [
            [list(k), list(v[:3]), int(v[3]), v[4], list(v[5])] for k, v in evaluator.cache.items()
        ],
        "n_evaluated": int(evaluator.n_evaluated),
        "seconds": float(evaluator.seconds),
    }


def _digest(payload: dict[str, Any], allow_nan: bool = False) -> str:
    canon = json.dumps(payload, sort_keys=True, separators=(",", ":"), allow_nan=allow_nan)
    return hashlib.sha256(canon.encode("utf-8")).hexdigest()


def save(state: dict[str, Any], path: str | os.PathLike[str]) -> None:
    """Write the state atomically with its format, version and checksum, as strict JSON
    (non-finite floats as strings, module doc)."""
    plain = strict(state)
    doc = {"format": FORMAT, "version": VERSION, "sha256": _digest(plain), "state": plain}
    atomic_write(json.dumps(doc, allow_nan=False) + "\n", path)


def load(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The state of a checkpoint file; :class:`CheckpointError` when it cannot be trusted."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except OSError as e:
        raise CheckpointError(f"checkpoint {p}: cannot be read ({e.strerror})") from None
    try:
        doc = json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise CheckpointError(
            f"checkpoint {p}: not a parahaptic checkpoint (not UTF-8 text; "
            "an old checkpoint.pkl is not read)"
        ) from None
    except json.JSONDecodeError as e:
        raise CheckpointError(
            f"checkpoint {p}: corrupt or truncated (invalid JSON at byte {e.pos})"
        ) from None
    except RecursionError:
        raise CheckpointError(f"checkpoint {p}: corrupt (nested too deeply)") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise CheckpointError(f"checkpoint {p}: not a parahaptic checkpoint (no format {FORMAT!r})")
    version = doc.get("version")
    if version not in READABLE_VERSIONS or isinstance(version, bool):
        raise CheckpointError(
            f"checkpoint {p}: version {version!r}, this parahaptic reads versions "
            f"{', '.join(map(str, READABLE_VERSIONS))}; start a new run (without --resume) or "
            "use the version that wrote it"
        )
    state = doc.get("state")
    try:
        ok = isinstance(state, dict) and doc.get("sha256") == _digest(state, allow_nan=version < 5)
    except ValueError:  # a bare NaN token in a version-5 file: not what was written
        ok = False
    if not ok:
        raise CheckpointError(f"checkpoint {p}: checksum mismatch (the file was edited or damaged)")
    assert isinstance(state, dict)
    return state


def restore(
    state: dict[str, Any], path: Path, s: GaSettings, client: Any = None, chunks: int | None = None
) -> tuple[Algorithm, CachedEvaluator, IndexBounds, list[dict[str, Any]], float]:
    """Rebuild the algorithm of ``s`` (the state's settings must be ``s.to_dict()``), the
    evaluator, the bounds, the history and the wall time."""
    try:
        bounds = IndexBounds.from_dict(state["bounds"])
        ev = make_evaluator(s, client, chunks)
        for key, vals, nodes, reason, feel in state["cache"]:
            if reason is not None and not isinstance(reason, str):
                raise ValueError(f"reason {reason!r}")
            if len(feel) != len(ev.feel_names):
                raise ValueError(f"{len(feel)} feel figures, expected {len(ev.feel_names)}")
            ev.cache[tuple(float(_number(v)) for v in key)] = (
                float(_number(vals[0])),
                float(_number(vals[1])),
                float(_number(vals[2])),
                int(nodes),
                reason,
                tuple(float(_number(f)) for f in feel),
            )
        ev.n_evaluated = int(state["n_evaluated"])
        ev.seconds = float(state["seconds"])
        algorithm = make_algorithm(s)
        algorithm.setup(
            DesignProblem(s.n_bits, s.objective, bounds, ev, s.constraints),
            termination=("n_gen", s.generations),
            seed=s.seed,
            verbose=False,
        )
        algorithm.random_state.bit_generator.state = state["rng"]
        algorithm.pop = _from_population(state["pop"])
        algorithm.off = _from_population(state["off"])
        algorithm.n_iter = int(state["n_iter"])
        algorithm.evaluator.n_eval = int(state["n_eval"])
        algorithm.is_initialized = True
        algorithm.start_time = time.time()  # pymoo's wall clock (not part of the result)
        algorithm._set_optimum()
        history = [
            {str(k): (v if isinstance(v, int) else _number(v)) for k, v in h.items()}
            for h in state["history"]
        ]
        wall = float(_number(state["wall"]))
    except CheckpointError:
        raise
    except (KeyError, TypeError, ValueError, IndexError, AttributeError) as e:
        raise CheckpointError(
            f"checkpoint {path}: malformed ({e.__class__.__name__}: {e})"
        ) from None
    return algorithm, ev, bounds, history, wall
