"""The reproduction report end to end on a coarse grid, and its HTML in headless Chromium.

Console errors: Chromium's ``--enable-logging=stderr --v=0`` prints every console message as an
``INFO:CONSOLE`` line without its level, so the test loads a copy of the report whose <head>
starts with a probe that re-emits ``console.error``/``console.warn`` and uncaught errors with a
``PARAHAPTIC-CONSOLE-ERROR`` prefix; stderr is then searched for that prefix and for "Uncaught".
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from html import unescape

import numpy as np
import pytest

from parahaptic.cli import main
from parahaptic.report import ReportSettings, build_report
from parahaptic.report.compute import STEPS

pytestmark = pytest.mark.slow

PROBE = (
    "<script>(function(){var t='PARAHAPTIC-CONSOLE-ERROR ';"
    "var e=console.error.bind(console),w=console.warn.bind(console);"
    "console.error=function(){console.log(t+Array.from(arguments).join(' '));"
    "e.apply(null,arguments)};"
    "console.warn=function(){console.log(t+'warn '+Array.from(arguments).join(' '));"
    "w.apply(null,arguments)};"
    "window.addEventListener('error',function(ev){console.log(t+'uncaught '+ev.message)});"
    "window.addEventListener('unhandledrejection',"
    "function(ev){console.log(t+'rejection '+ev.reason)});"
    "})();</script>"
)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    return build_report(out, settings=ReportSettings(step=0.02, quick=True, progress=False))


def test_report_writes_html_json_and_figures(report):
    assert report.html.exists() and report.json.exists()
    for name in (
        "design",
        "fig10a_workspace",
        "fig10_maps",
        "fig9_gosselin_maps",
        "fig9_gosselin_workspace",
        "table4_sizing",
    ):
        png = report.figures[name]
        assert png.exists() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # every step of the report timed (speed itself is measured by `make bench`, not here)
    assert set(STEPS) <= set(report.timings)
    assert report.timings["total_s"] == pytest.approx(report.seconds)


def _table_after(html: str, heading: str) -> list[list[str]]:
    """The cells of the first <table> after ``heading`` (text, unescaped)."""
    start = html.index(heading)
    table = html[html.index("<table>", start) : html.index("</table>", start)]
    rows = re.findall(r"<tr>(.*?)</tr>", table)
    return [[unescape(c) for c in re.findall(r"<t[dh]>(.*?)</t[dh]>", r)] for r in rows]


#: Table 4 of the paper (N·m), from the paper's text (not from the code): payload -> T_A1, T_A2.
PAPER_TABLE_4_TEXT = {"force": (2.88, 12.03), "moment": (3.79, 6.79), "both": (4.53, 13.82)}


def test_results_json_holds_the_numbers_shown(report):
    r = json.loads(report.json.read_text())
    ws = r["workspace"]
    assert ws["step_m"] == 0.02 and ws["nodes"] > 0
    assert ws["volume_m3"] == pytest.approx(ws["nodes"] * 0.02**3)
    # model.md §10 vectors (independent of the code)
    assert r["home"]["isotropy"] == pytest.approx(0.084144, abs=1e-6)
    assert r["home"]["det_g_u_a"] == pytest.approx(23.1256, abs=1e-3)
    # model.md §7: the paper's full box is not singularity-free, so `strict` finds nothing
    assert r["strict"]["full_box"]["nodes"] == 0
    # regression pin (the code's own output), checked independently in test_workspace.py
    # (test_largest_orientation_box_at_home: just above the scale the strict criterion fails)
    assert r["strict"]["largest_box_at_home"]["scale"] == pytest.approx(0.578, abs=3e-3)
    for case in ("force", "moment", "both"):
        assert r["sizing"]["nominal"][case]["lower_Nm"] > 0
    # the Gosselin variant's isotropy collapses on its singular planes
    g = r["gosselin_singular_planes"]
    assert g["isotropy_on_planes_max"] < 1e-3 < g["isotropy_off_planes_median"]


def test_html_tables_show_the_results_and_the_paper(report):
    r = json.loads(report.json.read_text())
    html = report.html.read_text()
    ws = r["workspace"]
    # Table 3 rows, computed column against results.json, paper column against the paper
    t3 = {row[0]: row[1:] for row in _table_after(html, "2. Dexterous workspace")}
    assert t3["max width (mm)"] == [f"{ws['max_width_mm']:.0f}", "200"]
    assert t3["max height (mm)"] == [f"{ws['max_height_mm']:.0f}", "100"]
    assert t3["dexterous nodes"][0] == str(ws["nodes"])
    # the width shown is the larger x/y span of the nodes (brute force over the node list is
    # what Extent does; here: from the ranges in results.json)
    spans = [ws["x_mm"][1] - ws["x_mm"][0], ws["y_mm"][1] - ws["y_mm"][0]]
    assert ws["max_width_mm"] == pytest.approx(max(spans))
    # Table 4: the paper's column is the paper's Table 4, ours the computed sizing
    t4 = _table_after(html, "6. Actuator sizing")
    assert t4[0][:3] == ["payload", "motor", "Table 4 (N·m)"]
    rows = {(row[0], row[1][:5]): row for row in t4[1:]}
    assert len(rows) == 6
    for case, (upper, lower) in PAPER_TABLE_4_TEXT.items():
        for motor, paper_value in (("upper", upper), ("lower", lower)):
            row = rows[(case, motor)]
            assert row[2] == f"{paper_value:.2f}"
            assert row[3] == f"{r['sizing']['nominal'][case][f'{motor}_Nm']:.2f}"
            assert row[5] == f"{r['sizing']['home'][case][f'{motor}_Nm']:.2f}"
    # the design table: Table 2 of the paper next to this design (the paper's design here)
    t2 = {row[0]: row[1:] for row in _table_after(html, "1. Design (Table 2)")}
    assert t2["l1"] == ["89.3", "89.3"] and t2["l2"] == ["160.7", "160.7"]


def test_differences_name_each_model_choice_with_its_measured_effect(report):
    r = json.loads(report.json.read_text())
    diffs = {d["choice"]: d["effect"] for d in r["differences"]}
    ws, st = r["workspace"], r["strict"]
    home = r["home"]["samples_paper_box"]
    expected_starts = [
        "Straight lever",
        "Branches",
        "Criterion `paper`",
        "`strict` vs `paper`",
        "Orientation sampling",
        "σ_min = ",
        "Grid step and box",
        "Nominal length",
        "FK with the θ5 sensors",
        "Sizing:",
        "Reading of eq (36)",
        "Table 4's lower-motor force row",
        "Normalisation sample",
        "Leg 1 on +x",
    ]
    for choice, start in zip(diffs, expected_starts, strict=True):
        assert choice.startswith(start), (choice, start)
    effects = list(diffs.values())
    # each effect quotes the numbers it is about, as results.json has them
    assert f"{ws['max_width_mm']:.0f} mm wide × {ws['max_height_mm']:.0f} mm high" in effects[0]
    assert f"{home['min_isotropy']:.2e}" in effects[2]
    assert f"gives {st['full_box']['nodes']} nodes" in effects[3]
    assert f"s = {st['largest_box_at_home']['scale']:.3f}" in effects[3]
    assert effects[4] == effects[5] == "Not measured in --quick mode."  # the fixture is quick
    assert f"Σ_i = {ws['global_indices']['isotropy']:.4f}" in effects[7]
    sz = r["sizing"]["nominal"]
    assert f"{sz['both']['upper_Nm']:.2f} / {sz['both']['lower_Nm']:.2f} N·m" in effects[9]
    assert "Table 4's 2.88 / 12.03, 3.79 / 6.79, 4.53 / 13.82" in effects[9]
    # and the page shows them all
    shown = _table_after(report.html.read_text(), "9. Differences from the paper")[1:]
    assert [row[0] for row in shown] == list(diffs)


def test_reading_study_rows_marked_row_and_both_readings(report):
    """The reading study: its rows as results.json has them, the marked row the closest by the
    stated score, and its paper-matching row against a workspace sampled by hand (θx = ±45°,
    θy = ±45°, θz = ±45°, ±90° alone, and 0: explicit samples, not the axes scheme)."""
    import parahaptic as ph
    from parahaptic.report.reading import PAPER_READING, distance_to_paper

    r = json.loads(report.json.read_text())
    rd = r["reading"]
    rows = rd["rows"]
    assert {(row["scheme"], row["min_isotropy"]) for row in rows} >= {
        (s, m) for s in ("grid", "axes") for m in (1e-3, 2e-3, 5e-3, 1e-2)
    }
    scores = [
        distance_to_paper(
            row["max_width_mm"], row["max_height_mm"], tuple(row["z_mm"]), row["table4_Nm"]
        )
        if row["nodes"]
        else np.inf
        for row in rows
    ]
    assert rd["closest"] == int(np.argmin(scores))
    html = report.html.read_text()
    shown = _table_after(html, "7. Reading study")
    assert len(shown) == len(rows) + 1
    assert shown[1 + rd["closest"]][0].startswith("▶")
    assert sum(row[0].startswith("▶") for row in shown) == 1
    # the paper-matching row, recomputed with hand-written samples
    d45, d90 = np.radians(45), np.radians(90)
    hand = [[0, 0, 0], [-d45, 0, 0], [d45, 0, 0], [0, -d45, 0], [0, d45, 0]]
    hand += [[0, 0, a] for a in (-d90, -d45, d45, d90)]
    ws = ph.dexterous_workspace(
        ph.Device(ph.Design.paper()),
        step=r["settings"]["step_m"],
        orientations=ph.OrientationBox(samples=hand),
        min_isotropy=PAPER_READING["min_isotropy"],
    )
    p = next(
        row
        for row in rows
        if row["scheme"] == PAPER_READING["scheme"]
        and row["min_isotropy"] == PAPER_READING["min_isotropy"]
    )
    assert p["nodes"] == len(ws.points) and p["samples"] == len(hand)
    assert p["max_width_mm"] == pytest.approx(ws.extent.max_width * 1e3)
    both = {row[0]: row[1:] for row in _table_after(html, "Table 3 and Table 4 under both")}
    assert both["max width (mm)"][1] == f"{p['max_width_mm']:.0f}"
    assert both["max width (mm)"][2] == "200"


def test_html_is_self_contained(report):
    html = report.html.read_text()
    assert html.count("data:image/png;base64,") >= 6
    assert not re.search(r"<script[^>]+src=", html), "external script"
    assert not re.search(r"<link[^>]+href=\"?https?:", html), "external stylesheet"
    assert "Plotly" in html


def test_cli_report_end_to_end(tmp_path, capsys):
    out = tmp_path / "cli"
    argv = ["report", "--out", str(out), "--step", "20", "--quick"]
    assert main([*argv, "--orientations", "axes", "--min-isotropy", "0.005"]) == 0
    text = capsys.readouterr().out
    assert "dexterous workspace:" in text and "sizing both" in text
    assert (out / "report.html").exists() and (out / "results.json").exists()
    r = json.loads((out / "results.json").read_text())
    # --step in mm reaches the library in m; the reading options reach the workspace
    assert r["workspace"]["step_m"] == pytest.approx(0.02)
    assert r["workspace"]["orientations"]["scheme"] == "axes"
    assert r["workspace"]["orientations"]["samples"] == 9
    assert r["settings"]["min_isotropy"] == 0.005
    # a step in metres is caught, naming the unit
    with pytest.raises(SystemExit):
        main([*argv[:3], "--step", "0.02"])
    assert "--step is in mm" in capsys.readouterr().err


def _chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


def test_html_loads_in_headless_chromium_without_console_errors(report, tmp_path):
    assert _chromium(), "chromium is a test dependency: `make browser` installs it"
    html = report.html.read_text()
    probed = tmp_path / "probed.html"
    probed.write_text(html.replace("<head>", "<head>" + PROBE, 1))
    base = [
        _chromium(),
        "--headless",
        "--disable-gpu",
        "--no-sandbox",
        "--hide-scrollbars",
        "--enable-logging=stderr",
        "--v=0",
        "--virtual-time-budget=10000",
    ]
    dom = subprocess.run(
        base + ["--dump-dom", probed.as_uri()], capture_output=True, text=True, timeout=120
    )
    assert dom.returncode == 0, dom.stderr[-2000:]
    console = [ln for ln in dom.stderr.splitlines() if "CONSOLE" in ln]
    errors = [ln for ln in console if "PARAHAPTIC-CONSOLE-ERROR" in ln or "Uncaught" in ln]
    assert not errors, errors
    # plotly ran: it replaced its <div> with an SVG-backed plot
    assert "plot-container" in dom.stdout and "main-svg" in dom.stdout
    shot = tmp_path / "shot.png"
    res = subprocess.run(
        base + [f"--screenshot={shot}", "--window-size=1200,2400", probed.as_uri()],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 0 and shot.exists(), res.stderr[-2000:]
    from PIL import Image

    img = np.asarray(Image.open(shot).convert("L"), dtype=float)
    assert img.shape[0] >= 2000 and img.std() > 10, img.std()
    # not one flat colour: many grey levels from text, tables and figures
    assert len(np.unique(img.astype(np.uint8))) > 50


def test_sentences_follow_the_design_reported(tmp_path):
    """A second design (not Table 2) under the axes reading: the heading, θ1 at home, the
    sample count and the edge sentence are computed for it, not fixed text."""
    from parahaptic import Design

    d = Design(0.0909, 0.0977, 0.1022, 0.1255, 0.0788, 0.068, 0.0823)
    rep = build_report(
        tmp_path,
        d,
        "vertical",
        "second design",
        ReportSettings(step=0.02, quick=True, progress=False, orientations="axes"),
    )
    r = json.loads(rep.json.read_text())
    html = rep.html.read_text()
    assert "<h2>1. Design</h2>" in html and "1. Design (Table 2)" not in html
    effects = {x["choice"][:8]: x["effect"] for x in r["differences"]}
    theta1 = r["home"]["q_a_deg"][0]
    assert abs(theta1 - 14.977) > 1  # another design: another θ1 at home
    assert f"θ1 = {theta1:.3f}°" in effects["Branches"]
    assert r["workspace"]["orientations"]["samples"] == 9
    assert "over all 9 orientation samples" in effects["Sizing: "]
    assert "ours: all 9 samples" in html
