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

import numpy as np
import pytest

from parahaptic.cli import main
from parahaptic.report import ReportSettings, build_report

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
    for name in ("design", "fig10a_workspace", "fig10_maps", "fig9_gosselin_maps", "table4_sizing"):
        png = report.figures[name]
        assert png.exists() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert report.seconds < 60


def test_results_json_holds_the_numbers_shown(report):
    r = json.loads(report.json.read_text())
    ws = r["workspace"]
    assert ws["step_m"] == 0.02 and ws["nodes"] > 0
    assert ws["volume_m3"] == pytest.approx(ws["nodes"] * 0.02**3)
    assert r["home"]["isotropy"] == pytest.approx(0.084144, abs=1e-6)
    assert r["home"]["det_g_u_a"] == pytest.approx(23.1256, abs=1e-3)
    assert r["paper"]["table4_Nm"]["both"] == [4.53, 13.82]
    assert r["strict"]["full_box"]["nodes"] == 0
    assert r["strict"]["largest_box_at_home"]["scale"] == pytest.approx(0.578, abs=3e-3)
    for case in ("force", "moment", "both"):
        assert r["sizing"]["nominal"][case]["lower_Nm"] > 0
    # the Gosselin variant's isotropy collapses on its singular planes
    g = r["gosselin_singular_planes"]
    assert g["isotropy_on_planes_max"] < 1e-3 < g["isotropy_off_planes_median"]
    assert len(r["differences"]) >= 8
    html = report.html.read_text()
    # every headline number appears in the page
    assert f"{ws['max_width_mm']:.0f}" in html
    assert f"{r['sizing']['nominal']['both']['lower_Nm']:.2f}" in html


def test_html_is_self_contained(report):
    html = report.html.read_text()
    assert html.count("data:image/png;base64,") >= 6
    assert not re.search(r"<script[^>]+src=", html), "external script"
    assert not re.search(r"<link[^>]+href=\"?https?:", html), "external stylesheet"
    assert "Plotly" in html


def test_cli_report_end_to_end(tmp_path, capsys):
    out = tmp_path / "cli"
    assert main(["report", "--out", str(out), "--step", "0.02", "--quick"]) == 0
    text = capsys.readouterr().out
    assert "dexterous workspace:" in text and "sizing both" in text
    assert (out / "report.html").exists() and (out / "results.json").exists()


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
