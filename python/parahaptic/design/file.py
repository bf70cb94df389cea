"""Design files: TOML with explicit units (model.md §2, Table 1-2).

Format: one key per design parameter at the top level, each a string ``"<number> <unit>"`` with
the unit one of ``mm``, ``cm``, ``m`` (a space between number and unit is optional)::

    # parahaptic design file
    name = "Table 2"            # optional, free text
    lower_motor = "vertical"    # optional: "vertical" (default) or "horizontal" (Gosselin type)
    l1   = "89.3 mm"
    l3   = "133.5 mm"
    l4   = "55.1 mm"
    l5   = "98.0 mm"
    r_t  = "37.7 mm"
    r_b2 = "50.0 mm"
    h_b  = "50.0 mm"
    # optional constants of Table 1:
    r_b1 = "50 mm"              # default 50 mm
    l12  = "250 mm"             # l1 + l2, default 250 mm; l2 = l12 - l1 must be > 0

The seven variables (l1, l3, l4, l5, r_t, r_b2, h_b) are required and must lie inside Table 1's
bounds (pass ``check_bounds=False`` to load a design outside them). Every error is a
:class:`DesignFileError` whose message names the file and the key.

References: model.md §2; the paper's Table 1 and Table 2.
"""

from __future__ import annotations

import math
import os
import re
import sys
import tempfile
from pathlib import Path
from typing import Any

from .._core import Design
from ..device import LowerMotor

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python 3.10: the same parser, from PyPI (a dependency there)
    import tomli as tomllib

VARIABLES = ("l1", "l3", "l4", "l5", "r_t", "r_b2", "h_b")
CONSTANTS = {"r_b1": 0.050, "l12": 0.250}
META = ("name", "lower_motor")
UNITS = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}
#: Largest design file read, bytes (a design file is a few hundred).
MAX_FILE_BYTES = 64 * 1024
_LENGTH = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([A-Za-z]*)\s*$")


class DesignFileError(ValueError):
    """A design file that cannot be read; the message names the file and the key."""


def parse_length(key: str, value: object, where: str = "design file") -> float:
    """``"89.3 mm"`` -> 0.0893 (m). Raises :class:`DesignFileError` naming ``key``."""
    if not isinstance(value, str):
        raise DesignFileError(
            f"{where}: key '{key}' = {value!r}: missing unit; write a length with its unit, "
            f'e.g. {key} = "{value} mm" (units: {", ".join(UNITS)})'
        )
    m = _LENGTH.match(value)
    if not m:
        raise DesignFileError(
            f"{where}: key '{key}' = {value!r}: not a length; expected \"<number> <unit>\", "
            f'e.g. "89.3 mm"'
        )
    number, unit = float(m.group(1)), m.group(2)
    if not unit:
        raise DesignFileError(
            f"{where}: key '{key}' = {value!r}: missing unit (units: {', '.join(UNITS)})"
        )
    if unit not in UNITS:
        raise DesignFileError(
            f"{where}: key '{key}' = {value!r}: unknown unit '{unit}' (units: {', '.join(UNITS)})"
        )
    if not math.isfinite(number):
        raise DesignFileError(f"{where}: key '{key}' = {value!r}: not a finite length")
    return number * UNITS[unit]


def design_from_dict(
    data: dict[str, Any], where: str = "design file", check_bounds: bool = True
) -> tuple[Design, LowerMotor, str | None]:
    """Validate a parsed design file; returns (design, lower_motor, name)."""
    allowed = set(VARIABLES) | set(CONSTANTS) | set(META)
    for key in data:
        if key not in allowed:
            raise DesignFileError(
                f"{where}: unknown key '{key}' (allowed: {', '.join(sorted(allowed))})"
            )
    for key in VARIABLES:
        if key not in data:
            raise DesignFileError(f"{where}: missing key '{key}' (a length, e.g. \"89.3 mm\")")
    values = {k: parse_length(k, data[k], where) for k in VARIABLES}
    for key, default in CONSTANTS.items():
        values[key] = parse_length(key, data[key], where) if key in data else default
    for key, v in values.items():
        if v <= 0:
            raise DesignFileError(f"{where}: key '{key}' = {v * 1e3:g} mm: must be positive")
    if check_bounds:
        for key, (lo, hi) in Design.bounds().items():
            v = values[key]
            if not (lo - 1e-12 <= v <= hi + 1e-12):
                raise DesignFileError(
                    f"{where}: key '{key}' = {v * 1e3:g} mm is outside Table 1's bounds "
                    f"[{lo * 1e3:g}, {hi * 1e3:g}] mm"
                )
    l2 = values["l12"] - values["l1"]
    if l2 <= 0:
        raise DesignFileError(
            f"{where}: key 'l1' = {values['l1'] * 1e3:g} mm gives l2 = l12 - l1 = "
            f"{l2 * 1e3:g} mm: l2 must be positive (l12 = {values['l12'] * 1e3:g} mm)"
        )
    given = data.get("lower_motor", "vertical")
    if given not in ("vertical", "horizontal"):
        raise DesignFileError(
            f"{where}: key 'lower_motor' = {given!r}: expected 'vertical' or 'horizontal'"
        )
    lower_motor: LowerMotor = "vertical" if given == "vertical" else "horizontal"
    name = data.get("name")
    if name is not None and not isinstance(name, str):
        raise DesignFileError(f"{where}: key 'name' = {name!r}: expected a string")
    try:
        design = Design(*(values[k] for k in (*VARIABLES, "r_b1", "l12")))
    except ValueError as e:  # the core's own check, should the rules above ever differ
        raise DesignFileError(f"{where}: {e}") from None
    return design, lower_motor, name


def loads_design(
    text: str, where: str = "design file", check_bounds: bool = True
) -> tuple[Design, LowerMotor, str | None]:
    """Parse TOML text; returns (design, lower_motor, name)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise DesignFileError(f"{where}: malformed TOML: {e}") from None
    except RecursionError:
        raise DesignFileError(f"{where}: malformed TOML: nested too deeply") from None
    return design_from_dict(data, where, check_bounds)


def load_design(
    path: str | Path, check_bounds: bool = True
) -> tuple[Design, LowerMotor, str | None]:
    """Read a design file; returns (design, lower_motor, name). See the module doc for the
    format. Raises :class:`DesignFileError` (a ``ValueError``) naming the file and key."""
    p = Path(path)
    try:
        with open(p, "rb") as f:
            raw = f.read(MAX_FILE_BYTES + 1)
    except OSError as e:
        raise DesignFileError(f"{p}: cannot read: {e.strerror}") from None
    if len(raw) > MAX_FILE_BYTES:
        raise DesignFileError(
            f"{p}: larger than {MAX_FILE_BYTES // 1024} KiB; a design file is a few lines of TOML"
        )
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        raise DesignFileError(
            f"{p}: not a text file (not UTF-8 at byte {e.start}); expected a TOML design file"
        ) from None
    return loads_design(text, str(p), check_bounds)


def dumps_design(design: Design, lower_motor: str = "vertical", name: str | None = None) -> str:
    """The design file text (mm, 6 significant decimals) for ``design``."""
    lines = ['# parahaptic design file: lengths as "<number> <unit>", unit mm, cm or m']
    if name is not None:
        lines.append(f"name = {_toml_string(name)}")
    lines.append(f'lower_motor = "{lower_motor}"')
    d = design.to_dict()
    for key in (*VARIABLES, *CONSTANTS):
        lines.append(f'{key:4s} = "{_mm(d[key])} mm"')
    return "\n".join(lines) + "\n"


def save_design(
    path: str | Path,
    design: Design,
    lower_motor: str = "vertical",
    name: str | None = None,
) -> None:
    """Write ``design`` as a design file (lengths in mm)."""
    Path(path).write_text(dumps_design(design, lower_motor, name), encoding="utf-8")


def _mm(v: float) -> str:
    return f"{v * 1e3:.6f}".rstrip("0").rstrip(".")


def _toml_string(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def atomic_write(data: str | bytes, path: str | os.PathLike[str]) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same directory, fsync and a
    rename: never half written. The file gets ordinary permissions (0666 less the umask, like
    ``open``), not the 0600 of the temporary file."""
    path = Path(path)
    raw = data.encode("utf-8") if isinstance(data, str) else data
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(raw)
            f.flush()
            os.fsync(f.fileno())
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(tmp, 0o666 & ~mask)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
