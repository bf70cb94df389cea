"""What every command checks before any work: the output directory."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


class UsageError(Exception):
    """A mistake on the command line: printed as one line, exit code 2."""


def output_dir(path: str, option: str = "--out", create: bool = True) -> Path:
    """``path`` as a writable directory (created if missing), or :class:`UsageError` naming it.
    With ``create=False`` only checked: nothing is written (for a check before any work)."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise UsageError(f"{option} {path}: exists and is not a directory; name a directory")
    if not create:
        base = p.absolute()
        while not base.exists():
            base = base.parent
        if not (base.is_dir() and os.access(base, os.W_OK | os.X_OK)):
            raise UsageError(f"{option} {path}: cannot write there; name a writable directory")
        return p
    try:
        p.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=p):
            pass
    except OSError as e:
        raise UsageError(
            f"{option} {path}: cannot write there ({e.strerror}); name a writable directory"
        ) from None
    return p
