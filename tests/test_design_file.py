"""Design files: TOML with explicit units; one test per error message."""

from __future__ import annotations

import pytest

import parahaptic as ph
from parahaptic.cli import main
from parahaptic.design.file import (
    DesignFileError,
    dumps_design,
    load_design,
    loads_design,
    save_design,
)

TABLE2 = """
name = "Table 2"
l1   = "89.3 mm"
l3   = "133.5 mm"
l4   = "55.1 mm"
l5   = "98.0 mm"
r_t  = "37.7 mm"
r_b2 = "50.0 mm"
h_b  = "50.0 mm"
"""


def _with(**changes: str | None) -> str:
    lines = []
    for line in TABLE2.strip().splitlines():
        key = line.split("=")[0].strip()
        if key in changes:
            if changes[key] is not None:
                lines.append(f"{key} = {changes.pop(key)}")
            else:
                changes.pop(key)
        else:
            lines.append(line)
    lines += [f"{k} = {v}" for k, v in changes.items()]
    return "\n".join(lines) + "\n"


def test_table2_file_gives_the_paper_design():
    design, lower, name = loads_design(TABLE2)
    for k, v in ph.Design.paper().to_dict().items():
        assert design.to_dict()[k] == pytest.approx(v, abs=1e-15), k
    assert lower == "vertical" and name == "Table 2"


def test_units_mm_cm_m_agree():
    a, _, _ = loads_design(_with(l3='"133.5 mm"'))
    b, _, _ = loads_design(_with(l3='"13.35 cm"'))
    c, _, _ = loads_design(_with(l3='"0.1335 m"'))
    d, _, _ = loads_design(_with(l3='"133.5mm"'))
    assert a.l3 == pytest.approx(b.l3) == pytest.approx(c.l3) == pytest.approx(d.l3)
    assert a.l3 == pytest.approx(0.1335)


def test_save_load_round_trip(tmp_path):
    design = ph.Design(0.1, 0.12, 0.06, 0.09, 0.04, 0.05, 0.06)
    path = tmp_path / "d.toml"
    save_design(path, design, "horizontal", name='say "hi"')
    back, lower, name = load_design(path)
    assert lower == "horizontal" and name == 'say "hi"'
    for (k, v), w in zip(design.to_dict().items(), back.to_dict().values(), strict=True):
        assert w == pytest.approx(v, abs=1e-12), k
    assert "mm" in dumps_design(design)


def test_unknown_key_is_named():
    with pytest.raises(DesignFileError, match=r"unknown key 'l7'"):
        loads_design(_with(l7='"10 mm"'))


def test_missing_unit_on_a_number_is_named():
    with pytest.raises(DesignFileError, match=r"key 'l4' = 55.1: missing unit"):
        loads_design(_with(l4="55.1"))


def test_missing_unit_in_a_string_is_named():
    with pytest.raises(DesignFileError, match=r"key 'l5' = '98': missing unit"):
        loads_design(_with(l5='"98"'))


def test_unknown_unit_is_named():
    with pytest.raises(DesignFileError, match=r"key 'r_t' = '3.77 in': unknown unit 'in'"):
        loads_design(_with(r_t='"3.77 in"'))


def test_not_a_length_is_named():
    with pytest.raises(DesignFileError, match=r"key 'h_b' = 'fifty mm': not a length"):
        loads_design(_with(h_b='"fifty mm"'))


def test_value_outside_table1_bounds_is_named():
    with pytest.raises(
        DesignFileError, match=r"key 'r_b2' = 80 mm is outside Table 1's bounds \[30, 70\] mm"
    ):
        loads_design(_with(r_b2='"8 cm"'))
    # allowed when the caller opts out of the bounds check
    design, _, _ = loads_design(_with(r_b2='"8 cm"'), check_bounds=False)
    assert design.r_b2 == pytest.approx(0.08)


def test_l2_not_positive_is_named():
    with pytest.raises(DesignFileError, match=r"l2 = l12 - l1 = -10 mm: l2 must be positive"):
        loads_design(_with(l1='"210 mm"', l12='"200 mm"'))


def test_non_positive_length_is_named():
    with pytest.raises(DesignFileError, match=r"key 'l3' = -5 mm: must be positive"):
        loads_design(_with(l3='"-5 mm"'), check_bounds=False)


def test_missing_key_is_named():
    with pytest.raises(DesignFileError, match=r"missing key 'h_b'"):
        loads_design(_with(h_b=None))


def test_bad_lower_motor_is_named():
    with pytest.raises(DesignFileError, match=r"key 'lower_motor' = 'diagonal'"):
        loads_design(_with(lower_motor='"diagonal"'))


def test_malformed_toml_is_reported_with_the_file(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('l1 = "89.3 mm\n')
    with pytest.raises(DesignFileError, match=r"bad.toml: malformed TOML"):
        load_design(path)


def test_unreadable_file_is_reported(tmp_path):
    with pytest.raises(DesignFileError, match=r"cannot read"):
        load_design(tmp_path / "absent.toml")


def test_cli_reports_a_bad_design_file_without_traceback(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(_with(l9='"1 mm"'))
    assert main(["report", "--design", str(path), "--out", str(tmp_path / "r")]) == 2
    assert "unknown key 'l9'" in capsys.readouterr().err
