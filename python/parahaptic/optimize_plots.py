"""Figures of an optimisation run (matplotlib, Agg): convergence and the Pareto front.

Axes show mm³ → cm³ for V and mm for Σ_F; the results themselves are SI.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

if TYPE_CHECKING:
    from .optimize import OptimizeResult


def convergence(result: OptimizeResult, path: Path) -> None:
    """Best-so-far and population-mean KCDI per generation, Table 2's KCDI as a line."""
    h = result.history
    g = [e["generation"] for e in h]
    fig, ax = plt.subplots(figsize=(6, 4), dpi=120)
    ax.plot(g, [e["best_kcdi"] for e in h], label="best so far")
    ax.plot(g, [e["mean_kcdi"] for e in h], label="population mean", alpha=0.7)
    ax.axhline(
        result.paper_kcdi,
        color="k",
        ls="--",
        lw=1,
        label=f"Table 2 design ({result.paper_kcdi:.3f})",
    )
    ax.set_xlabel("generation")
    ax.set_ylabel("KCDI (eq 46)")
    ax.set_ylim(0, 1.02)
    ax.set_title(
        f"{result.objective}: population {result.settings['population']}, seed {result.seed}"
    )
    ax.legend(loc="lower right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def pareto(result: OptimizeResult, path: Path) -> None:
    """Non-dominated designs in (V, Σ_F) coloured by Σ_i, with the KCDI optimum and Table 2."""
    front = result.pareto_front
    fig, ax = plt.subplots(figsize=(6.5, 4.5), dpi=120)
    if front:
        v = np.array([p.volume for p in front]) * 1e6
        sf = np.array([p.global_force_ratio for p in front]) * 1e3
        si = np.array([p.global_isotropy for p in front])
        sc = ax.scatter(v, sf, c=si, cmap="viridis", s=18, label="non-dominated designs")
        fig.colorbar(sc, ax=ax, label="Σ_i (global isotropy)")
    for p, mark, name in ((result.best, "*", "KCDI optimum"), (result.paper, "X", "Table 2")):
        ax.scatter(
            [p.volume * 1e6],
            [p.global_force_ratio * 1e3],
            marker=mark,
            s=160,
            edgecolor="k",
            facecolor="red" if mark == "*" else "orange",
            label=f"{name}: KCDI {p.kcdi:.3f}, Σ_i {p.global_isotropy:.4f}",
            zorder=5,
        )
    ax.set_xlabel("V, dexterous workspace (cm³)")
    ax.set_ylabel("Σ_F, global max force-transmission ratio (mm)")
    who = "NSGA-II" if result.objective == "pareto" else "designs the GA evaluated"
    pl = result.placement
    ax.set_title(
        f"Non-dominated (max V, max Σ_i, min Σ_F), {who}\n"
        f"Table 2 dominated by {pl['paper_dominated_by']} of {len(front)}",
        fontsize=10,
    )
    ax.legend(loc="upper left", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
