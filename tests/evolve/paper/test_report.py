"""The report of evolve reproduce: report.md and results.json are each written whole or not at
all (a disk that fills up while they are written leaves the earlier files, never half of one)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

# Report.write into a folder whose files may not grow past 64 bytes (a full disk: EFBIG)
FULL_DISK = """
import json, resource, signal, sys
from pathlib import Path
from evolve.paper.report import Report

out = Path(sys.argv[1])
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # the write fails with EFBIG instead
resource.setrlimit(resource.RLIMIT_FSIZE, (64, 64))
report = Report(out)
report.add("numbers", "## numbers\\n" + "| a | b |\\n" * 40, {"values": list(range(100))})
try:
    report.write("# head\\n")
except OSError as exc:
    print(exc.errno)
"""


@pytest.mark.skipif(sys.platform == "win32", reason="file size limits are POSIX")
def test_the_report_is_written_whole_or_not_at_all(tmp_path):
    (tmp_path / "report.md").write_text("# an earlier report\n")
    (tmp_path / "results.json").write_text("{}")
    proc = subprocess.run(
        [sys.executable, "-c", FULL_DISK, str(tmp_path)], capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "27"  # EFBIG: the write failed
    assert (tmp_path / "report.md").read_text() == "# an earlier report\n"
    assert json.loads((tmp_path / "results.json").read_text()) == {}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.md", "results.json"]
