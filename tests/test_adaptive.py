"""``method="adaptive"`` of :func:`parahaptic.dexterous_workspace` (issue 22, README "Adaptive
refinement") against the full grid at the same step, the independent source: the same nodes,
V and global indices on Table 2; settings round-trip the method; bad input names the bound."""

import numpy as np
import pytest

import parahaptic as ph


@pytest.mark.parametrize("step", [0.010, 0.005])
def test_adaptive_is_the_full_grid_on_table2(step: float) -> None:
    dev = ph.Device(ph.Design.paper())
    grid = ph.dexterous_workspace(dev, step=step)
    adaptive = ph.dexterous_workspace(dev, step=step, method="adaptive")
    assert adaptive.method == "adaptive" and grid.method == "grid"
    np.testing.assert_array_equal(grid.nodes, adaptive.nodes)
    assert grid.volume == adaptive.volume
    assert grid.global_indices == adaptive.global_indices
    assert adaptive.evaluated_nodes is not None and grid.evaluated_nodes is not None
    assert adaptive.evaluated_nodes <= grid.evaluated_nodes


def test_method_is_a_setting() -> None:
    s = ph.WorkspaceSettings(method="adaptive", step=0.001)
    assert s.method == "adaptive"
    assert s.to_dict()["method"] == "adaptive"
    assert s.replace(method="grid", step=0.01).method == "grid"
    assert ph.WorkspaceSettings().method == "grid"


def test_bad_method_and_bounds() -> None:
    with pytest.raises(ValueError, match="adaptive"):
        ph.WorkspaceSettings(method="octree")
    with pytest.raises(ValueError, match="MIN_STEP"):
        ph.WorkspaceSettings(step=5e-5, method="adaptive")
    with pytest.raises(ValueError, match="MAX_ADAPTIVE_NODES"):
        ph.WorkspaceSettings(step=2e-4, method="adaptive")
    with pytest.raises(ValueError, match="5e7"):
        ph.WorkspaceSettings(step=0.001)
