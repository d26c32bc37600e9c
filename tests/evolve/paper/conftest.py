"""The quick report, made once for the paper's tests (its checks: test_reproduce.py; its weight
study's: test_weights.py)."""

import subprocess
import sys

import pytest

from evolve.paper.reproduce import SECTIONS


@pytest.fixture(scope="session")
def quick_report(tmp_path_factory):
    """``evolve reproduce --quick`` into a fresh folder: (the folder, its stdout); not to be
    changed (copy it)."""
    out = tmp_path_factory.mktemp("reproduce") / "report"
    run = subprocess.run(
        [sys.executable, "-m", "evolve.cli", "reproduce", "--quick", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert run.returncode == 0, run.stderr[-3000:]
    assert f"reproduce: {SECTIONS}/{SECTIONS} sections  elapsed" in run.stderr  # the progress
    assert "  [weights]: " in run.stderr and "episodes  elapsed" in run.stderr  # the sweep's
    return out, run.stdout
