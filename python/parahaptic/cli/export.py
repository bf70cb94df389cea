"""``parahaptic export mjcf``: the device as a MuJoCo model (issue 13, docs/mjcf.md).

``--out FILE`` writes the XML file (an existing file is replaced); ``--out -`` writes the XML to
standard output (the messages then go to standard error); a path ending in a slash, or an
existing directory, is refused: it names a directory, not the file to write.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any

from .common import EPILOG, UsageError, add_physical_option, device_with_physical


def _export(args: argparse.Namespace) -> int:
    from ..engine import export_mjcf

    to_stdout = args.out == "-"
    out = Path(args.out)
    if not to_stdout:
        if args.out.endswith(("/", os.sep)):
            raise UsageError(
                f"--out {args.out}: a trailing slash names a directory; name the XML file to "
                f"write (e.g. --out {args.out.rstrip('/' + os.sep) or 'device.xml'}), or - for "
                "standard output"
            )
        if out.is_dir():
            raise UsageError(f"--out {args.out}: is a directory; name the XML file to write")
        if not out.parent.exists():
            raise UsageError(f"--out {args.out}: the directory {out.parent} does not exist")
    device, source = device_with_physical(args.design, args.physical)
    try:
        text = export_mjcf(device)
    except ValueError as e:
        raise UsageError(str(e)) from None
    say = sys.stderr if to_stdout else sys.stdout
    print(f"physical data: {source}", file=say)
    if to_stdout:
        sys.stdout.write(text)
        sys.stdout.flush()
        return 0
    out.write_text(text, encoding="utf-8")
    print(f"wrote {out} (MJCF; joints theta1_m … theta6_m, plate on a free joint, docs/mjcf.md)")
    return 0


def add_parser(sub: Any) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "export",
        help="export the device to another tool's format (mjcf: a MuJoCo model)",
        description="Export the device to another tool's format. Formats: mjcf (a MuJoCo "
        "model). 'parahaptic export mjcf --help' lists its options.",
        epilog=EPILOG,
    )
    formats = p.add_subparsers(dest="format", required=True, metavar="FORMAT")
    m = formats.add_parser(
        "mjcf",
        help="a MuJoCo MJCF file whose joints are the model's angles",
        description="Write the device as a MuJoCo MJCF file whose joints are the model's "
        "angles (docs/mjcf.md). Loads in MuJoCo and its viewer without edits. The physical "
        "data (masses, limits, solids, motors) follow --physical, as in 'parahaptic simulate'.",
        epilog=EPILOG,
    )
    m.add_argument("--design", help="design file (TOML, explicit units) (default: Table 2)")
    add_physical_option(m)
    m.add_argument(
        "--out",
        default="device.xml",
        metavar="FILE|-",
        help="the XML file to write (replaced if it exists), or - for standard output; a "
        "directory is refused (default: %(default)s)",
    )
    m.set_defaults(func=_export)
    return p
