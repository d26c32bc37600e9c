"""The report of ``evolve reproduce``: markdown sections (report.md) beside every number they
show (results.json), written into one folder with the figures."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from evolve.commands.tables import format_table
from evolve.records.atomicio import atomic_write


def md_table(header: Sequence[Any], rows: Sequence[Sequence[Any]]) -> str:
    """A markdown table of the report (floats with 3 decimals, 1 from 100 on)."""
    return format_table(header, rows, markdown=True)


class Report:
    """Collects the sections of report.md and the numbers of results.json, one key per
    section; figures are written beside them (:meth:`figure`)."""

    def __init__(self, out: Path) -> None:
        self.out = out
        self.sections: list[str] = []
        self.results: dict[str, Any] = {}

    def figure(self, name: str) -> Path:
        """Where a figure of the report is written (report.md links it by ``name``)."""
        return self.out / name

    def add(self, key: str, text: str, results: dict[str, Any]) -> None:
        """A section (markdown) and its numbers (``results[key]``)."""
        self.sections.append(text)
        self.results[key] = results

    def prepend(self, key: str, text: str, results: Any) -> None:
        """A section that opens the report (the claims), and its numbers."""
        self.sections.insert(0, text)
        self.results[key] = results

    def write(self, head: str) -> tuple[Path, Path]:
        """report.md (``head``, then the sections) and results.json, each written whole or not
        at all; returns their paths."""
        report, results = self.out / "report.md", self.out / "results.json"
        atomic_write(report, head + "\n" + "\n".join(self.sections))
        atomic_write(results, json.dumps(self.results, indent=1, default=float))
        return report, results
