"""Rendering the report: the results document into the Jinja2 template ``templates/report.html.j2``.

The page's structure and prose live in the template; this module prepares the table rows (cells
formatted as shown: mm, degrees, N·m) and the figures (base64 PNG). Autoescaped.

References: the paper's Tables 2-4; model.md §7, §9.
"""

from __future__ import annotations

import base64
import math
from typing import Any

import jinja2

#: Table 2 of the paper (mm), the column the design is shown against.
PAPER_TABLE_2_MM = {
    "l1": 89.3,
    "l2": 160.7,
    "l3": 133.5,
    "l4": 55.1,
    "l5": 98.0,
    "r_t": 37.7,
    "r_b2": 50.0,
    "h_b": 50.0,
    "r_b1": 50.0,
    "l12": 250.0,
}

_ENV = jinja2.Environment(
    loader=jinja2.PackageLoader("parahaptic.report", "templates"),
    autoescape=jinja2.select_autoescape(["html", "j2"], default_for_string=True),
    trim_blocks=True,
    lstrip_blocks=True,
    undefined=jinja2.StrictUndefined,
)


def fmt(v: Any, spec: str = ".3g") -> str:
    """``v`` formatted with ``spec``; "—" for None or a non-finite float."""
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "—"
    return format(v, spec)


_ENV.filters["f"] = fmt


def _range(v: Any) -> str:
    """``"lo .. hi"`` in mm, or "—" (an empty workspace has no extent)."""
    if not v or any(x is None or not math.isfinite(x) for x in v):
        return "—"
    return f"{v[0]:.0f} .. {v[1]:.0f}"


def table_rows(r: dict[str, Any]) -> dict[str, list[list[Any]]]:
    """The cells of the report's tables, formatted as shown."""
    ws, wv = r["workspace"], r["variant_workspace"]
    pm = r["design"]["parameters_mm"]
    design = [
        [k, fmt(pm[k], ".1f"), fmt(PAPER_TABLE_2_MM.get(k), ".1f")]
        for k in ("l1", "l2", "l3", "l4", "l5", "r_t", "r_b2", "h_b", "r_b1", "l12")
    ]
    t3 = r["paper"]["table3"]
    st = r["strict"]["largest_box_at_home"]
    table3 = [
        ["max width (mm)", fmt(ws["max_width_mm"], ".0f"), fmt(t3["max_width_m"] * 1e3, ".0f")],
        ["max height (mm)", fmt(ws["max_height_mm"], ".0f"), fmt(t3["max_height_m"] * 1e3, ".0f")],
        ["x range (mm)", _range(ws["x_mm"]), "—"],
        ["y range (mm)", _range(ws["y_mm"]), "—"],
        ["z range (mm)", _range(ws["z_mm"]), "(centred at 150)"],
        ["dexterous nodes", ws["nodes"], "—"],
        ["volume V (m³)", fmt(ws["volume_m3"], ".3e"), "—"],
        [
            "rotation box (criterion paper)",
            "±45° / ±45° / ±90° (3×3×5 samples)",
            "±45° / ±45° / ±90°",
        ],
        [
            "largest singularity-free box at home (strict)",
            f"±{fmt(st['tilt_deg'], '.1f')}° / ±{fmt(st['tilt_deg'], '.1f')}° / "
            f"±{fmt(st['twist_deg'], '.1f')}°",
            "—",
        ],
        ["payload", "20 N / 1 N·m", "20 N / 1 N·m"],
    ]
    global_indices = []
    variant_label = (
        f"{wv['lower_motor']} (Gosselin type)"
        if wv["lower_motor"] == "horizontal"
        else wv["lower_motor"]
    )
    for label, w in ((f"{r['design']['lower_motor']} (proposed)", ws), (variant_label, wv)):
        g = w["global_indices"]
        global_indices.append(
            [
                label,
                w["nodes"],
                fmt(w["volume_m3"], ".2e"),
                fmt(g["isotropy"], ".4f"),
                fmt(g["isotropy_t"], ".4f"),
                fmt(g["isotropy_r"], ".4f"),
                fmt(g["force_ratio_m"], ".3f"),
                fmt(g["force_ratio_t_m"], ".4f"),
                fmt(g["force_ratio_r"], ".3f"),
            ]
        )
    sz = r["sizing"]
    t4 = r["paper"]["table4_Nm"]
    table4 = []
    for case in ("force", "moment", "both") if "nominal" in sz else ():
        for m, motor in ((0, "upper θ1 (T_A1)"), (1, "lower θ4 (T_A2)")):
            key = "upper" if m == 0 else "lower"
            p = sz["nominal"][case][f"{key}_pose"]["position_mm"]
            table4.append(
                [
                    case,
                    motor,
                    fmt(t4[case][m], ".2f"),
                    fmt(sz["nominal"][case][f"{key}_Nm"], ".2f"),
                    fmt(sz["table3_box"][case][f"{key}_Nm"], ".2f") if "table3_box" in sz else "—",
                    fmt(sz["home"][case][f"{key}_Nm"], ".2f"),
                    fmt(sz["all"][case][f"{key}_Nm"], ".1f"),
                    f"({p[0]:.0f}, {p[1]:.0f}, {p[2]:.0f}) mm, leg "
                    f"{sz['nominal'][case][f'{key}_leg']}",
                ]
            )
    differences = [[_get(d, "choice"), _get(d, "effect")] for d in r["differences"]]
    timings = [[k, f"{v:.2f}"] for k, v in r["timings_s"].items()]
    return {
        "design": design,
        "table3": table3,
        "global_indices": global_indices,
        "table4": table4,
        "differences": differences,
        "timings": timings,
    }


def _get(d: Any, key: str) -> Any:
    return d[key] if isinstance(d, dict) else getattr(d, key)


def render_html(r: dict[str, Any], pngs: dict[str, bytes], plotly_html: str) -> str:
    """The self-contained HTML page of the report: results document ``r``, figures ``pngs``
    (name -> PNG bytes) and the plotly fragment, into ``templates/report.html.j2``."""
    b64 = {k: base64.b64encode(v).decode("ascii") for k, v in pngs.items()}
    return _ENV.get_template("report.html.j2").render(
        r=r, rows=table_rows(r), pngs=b64, plotly_html=plotly_html
    )
