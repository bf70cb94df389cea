"""A report section that could not be computed (issue 24): why, and what to do.

Every section of the report is computed by its own function (:mod:`.compute`); a section that
fails with one of the failures it is expected to meet is replaced by an :class:`Unavailable`,
which the page shows in the section's place (one line) and ``results.json`` holds under the
section's key (``{"unavailable": true, "error": ..., "reason": ..., "what_to_do": ...}``); the
rest of the report is still written. Which failures are expected (model choice, README):

- ``ValueError`` from the library (:class:`parahaptic.DesignError` and the other errors of the
  package are ``ValueError`` subclasses; numpy's ``LinAlgError`` is one too): a design or a
  region the analysis cannot use, e.g. a home pose out of reach;
- ``ImportError`` for the optional MuJoCo engine (the simulation section only).

Anything else (``KeyError``, ``TypeError``, ``IndexError``, …) is a bug and propagates: it is
never turned into a line of the report. Each failure caught is logged (``parahaptic.report``,
level WARNING) with its type and message.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

__all__ = [
    "LIBRARY_FAILURES",
    "ENGINE_FAILURES",
    "LeftOut",
    "Unavailable",
    "attempt",
    "is_unavailable",
    "needs",
]

LOG = logging.getLogger("parahaptic.report")

#: The failures of a section computed by the library (see the module doc).
LIBRARY_FAILURES: tuple[type[BaseException], ...] = (ValueError,)
#: The failures of the simulation section: the library's, and the engine not installed.
ENGINE_FAILURES: tuple[type[BaseException], ...] = (ValueError, ImportError)

#: What to do when a section fails, by section (the default: :data:`DEFAULT_HINT`).
HINTS: dict[str, str] = {
    "home": "check the design (section 1) against Table 1's bounds, or try a design nearer Table 2",
    "sizing_home": "the home pose (0, 0, 150 mm) is out of reach or singular for this design: "
    "size over the workspace (the other columns), or pick a design whose home pose is "
    "reachable",
    "sizing_table3_box": "no node inside Table 3's box can be sized: use the other columns",
    "simulation": "simulate a design whose home pose (0, 0, 150 mm) is reachable, away from "
    "singularities, within the joint limits and collision-free (sections 1 and 10), or give "
    "other physical data (--physical)",
}
#: What to do for a failure of its own kind, by its class name (whatever the section; the
#: classes live in modules this one does not import, e.g. the engine's).
ERROR_HINTS: dict[str, str] = {
    "StartPoseError": "the run starts at the home pose (0, 0, 150 mm), which this design cannot "
    "hold (named above: out of reach, outside a joint limit, colliding or near a singularity); "
    "simulate a design whose home pose is inside its limits and regular, or give physical "
    "data whose joint limits admit it (--physical FILE)",
}
DEFAULT_HINT = "try a design nearer Table 2 (parahaptic report without --design), or a finer --step"
#: The hint for a missing optional package.
IMPORT_HINT = "install the optional package it names (pip install 'parahaptic[sim]' for MuJoCo)"


@dataclass(frozen=True)
class Unavailable:
    """A section of the report that was not computed: ``section`` its key, ``error`` the
    failure's type name, ``reason`` its message (or the section it needed), ``what_to_do``
    one sentence for the user."""

    section: str
    error: str
    reason: str
    what_to_do: str

    @classmethod
    def of(cls, section: str, error: BaseException) -> Unavailable:
        """The section ``section`` failed with ``error`` (logged)."""
        reason = str(error).strip().splitlines()[0] if str(error).strip() else repr(error)
        if isinstance(error, ImportError):
            hint = IMPORT_HINT
        else:
            hint = ERROR_HINTS.get(type(error).__name__) or HINTS.get(section, DEFAULT_HINT)
        LOG.warning("report section %r not computed: %s: %s", section, type(error).__name__, reason)
        return cls(section, type(error).__name__, reason, hint)

    @property
    def line(self) -> str:
        """The one line the page shows in the section's place."""
        return f"Not computed: {self.reason} ({self.error}). What to do: {self.what_to_do}."

    def to_json(self) -> dict[str, Any]:
        return {
            "unavailable": True,
            "error": self.error,
            "reason": self.reason,
            "what_to_do": self.what_to_do,
            "line": self.line,
        }


@dataclass(frozen=True)
class LeftOut:
    """A section left out on purpose (a setting): ``reason`` says which."""

    reason: str

    def to_json(self) -> dict[str, Any]:
        return {"left_out": self.reason}


T = TypeVar("T")


def attempt(
    section: str,
    compute: Callable[[], T],
    failures: tuple[type[BaseException], ...] = LIBRARY_FAILURES,
) -> T | Unavailable:
    """``compute()``, or an :class:`Unavailable` when it raises one of ``failures``."""
    try:
        return compute()
    except failures as e:
        return Unavailable.of(section, e)


def needs(section: str, *parts: Any) -> Unavailable | None:
    """An :class:`Unavailable` for ``section`` when one of the ``parts`` it is computed from is
    unavailable (naming it, with its hint), None when all are there."""
    for p in parts:
        if isinstance(p, Unavailable):
            return Unavailable(
                section,
                "unavailable",
                f"needs the {p.section.replace('_', ' ')} section, which was not computed "
                f"({p.reason})",
                p.what_to_do,
            )
    return None


def is_unavailable(x: Any) -> bool:
    """Whether ``x`` (a section or its JSON part) stands for a section not computed."""
    return isinstance(x, Unavailable) or (isinstance(x, dict) and x.get("unavailable") is True)
