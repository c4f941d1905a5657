"""Shared helpers: the `mcvar` binary that cargo built, run by subprocess."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _binary():
    if os.environ.get("MCVAR_BIN"):
        return pathlib.Path(os.environ["MCVAR_BIN"])
    found = [ROOT / "target" / p / "mcvar" for p in ("release", "debug")]
    found = [p for p in found if p.exists()]
    if not found:
        pytest.exit("no mcvar binary: run `cargo build` (or set MCVAR_BIN)", returncode=2)
    # The newest: the one built from this source.
    return max(found, key=lambda p: p.stat().st_mtime)


BIN = _binary()


def cli(*args, ok=True):
    """Runs the CLI; returns (stdout bytes, stderr text, exit code)."""
    r = subprocess.run([str(BIN), *map(str, args)], capture_output=True, timeout=600)
    if ok and r.returncode != 0:
        raise AssertionError(f"mcvar {' '.join(map(str, args))}: {r.stderr.decode()}")
    return r.stdout, r.stderr.decode(), r.returncode


def cli_error(*args):
    """The CLI's one-line error for `args`, without its `mcvar: error: ` prefix."""
    _, err, code = cli(*args, ok=False)
    assert code == 2, (code, err)
    line = err.strip()
    prefix = "mcvar: error: "
    assert line.startswith(prefix), line
    return line[len(prefix):]
