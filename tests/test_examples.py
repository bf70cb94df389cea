"""Every Python example runs (pymoo's habit) and computes what it says it computes.

Each example has a check below on the values it leaves in its namespace, against an independent
source (model.md vectors, a round trip, the wrench it asked for); an example without a check
fails, so a new example comes with one.
"""

from __future__ import annotations

import runpy
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

EXAMPLES = sorted((Path(__file__).resolve().parents[1] / "examples").glob("*.py"))


def _quickstart(g: dict[str, Any], out: str) -> None:
    # model.md §10: home pose q_A = (14.977153°, 0) per leg
    np.testing.assert_allclose(np.degrees(g["ik"].q_a[0]), [14.977153, 0.0] * 3, atol=1e-6)
    # FK(IK(u)) = u for both poses (round trip)
    np.testing.assert_allclose(g["fk"].pose, g["poses"], atol=1e-9)
    # model.md §10: det G_u^A = 23.1256 and σ_i = 0.084144 at home
    assert g["ev"].det[0] == pytest.approx(23.1256, abs=1e-4)
    assert g["ev"].indices.isotropy[0] == pytest.approx(0.084144, abs=1e-6)
    # the torques produce the wrench asked for (statics, eq 34)
    np.testing.assert_allclose(
        g["dev"].statics(g["HOME"], g["t_a"]), [0, 0, 20.0, 0, 0, 0], atol=1e-9
    )
    # and the printout shows them
    assert "14.977153" in out and "T_A for 20 N up" in out


CHECKS: dict[str, Callable[[dict[str, Any], str], None]] = {"quickstart.py": _quickstart}


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_runs_and_computes_what_it_says(path, capsys):
    assert path.name in CHECKS, f"examples/{path.name} has no check in tests/test_examples.py"
    g = runpy.run_path(str(path), run_name="__main__")
    CHECKS[path.name](g | {"HOME": g["ph"].HOME}, capsys.readouterr().out)
