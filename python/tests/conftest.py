"""Shared fixtures of the Python tests (run by ctest: python/CMakeLists.txt sets PYTHONPATH to
the build tree's python/ and ROASWEEP_BINARY to the CLI)."""
import os
import subprocess
from pathlib import Path

import pytest

SOURCE_DIR = Path(os.environ.get("ROASWEEP_SOURCE_DIR", Path(__file__).resolve().parents[2]))
FIXTURES = SOURCE_DIR / "tests" / "fixtures"


def binary():
    b = os.environ.get("ROASWEEP_BINARY")
    if not b or not Path(b).exists():
        pytest.fail("ROASWEEP_BINARY must name the roasweep CLI (ctest sets it)")
    return b


def cli(*args, check=True):
    """Runs the roasweep CLI; returns the CompletedProcess (text). Exit 1 (a result that
    carries a status flag, still written) counts as success."""
    r = subprocess.run([binary(), *map(str, args)], capture_output=True, text=True)
    if check and r.returncode not in (0, 1):
        raise AssertionError(f"roasweep {' '.join(map(str, args))}: exit {r.returncode}\n{r.stderr}")
    return r


def run_sweep(directory, name, text, *extra):
    """Writes the config `text` to DIRECTORY/NAME.toml, runs it, returns the .h5 path."""
    cfg = Path(directory) / f"{name}.toml"
    cfg.write_text(text)
    out = Path(directory) / f"{name}.h5"
    cli("run", cfg, "--quiet", "--threads", "2", "-o", out, *extra)
    return out
