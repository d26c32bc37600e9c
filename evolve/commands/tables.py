"""Tables for people: one formatter, plain text (``evolve show``, ``replay``, ``evaluate``,
``bench``, the score breakdowns, ``reproduce``'s claims) or markdown (``evolve reproduce``'s
report.md, evaluate.md).

:func:`format_table` turns a header and rows of values into text; how a value becomes a cell is
the ``cell`` function (by default :func:`text_cell` for plain text, :func:`markdown_cell` for
markdown), so the callers share the layout and differ only in how they print numbers.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any


def text_cell(value: Any) -> str:
    """A plain-text cell: floats with 6 significant digits, None empty."""
    if isinstance(value, float):
        return f"{value:.6g}"
    return "" if value is None else str(value)


def markdown_cell(value: Any) -> str:
    """A markdown cell: floats with 3 decimals (1 from 100 on), bars escaped."""
    if isinstance(value, float):
        return f"{value:.3f}" if abs(value) < 100 else f"{value:.1f}"
    return str(value).replace("|", "\\|")  # a literal bar would end the cell


def format_table(
    header: Sequence[Any] | None,
    rows: Sequence[Sequence[Any]],
    *,
    markdown: bool = False,
    align: str | None = None,
    cell: Callable[[Any], str] | None = None,
    indent: str = "",
) -> str:
    """``rows`` under ``header`` as a table.

    Plain text: columns padded to their widest cell, two spaces apart, the header (if any)
    underlined with dashes, every line after ``indent``; ``align`` has one letter per column,
    "l" or "r" (default: all right). Markdown: a pipe table (a header is required; no padding,
    ``align`` and ``indent`` ignored)."""
    cell = cell or (markdown_cell if markdown else text_cell)
    body = [[cell(v) for v in row] for row in rows]
    if markdown:
        if header is None:
            raise ValueError("a markdown table needs a header")
        lines = ["| " + " | ".join(cell(h) for h in header) + " |", "|" + "---|" * len(header)]
        lines += ["| " + " | ".join(row) + " |" for row in body]
        return "\n".join(lines)
    head = None if header is None else [str(h) for h in header]
    ncols = len(head) if head is not None else max((len(r) for r in body), default=0)
    align = align or "r" * ncols
    widths = [
        max([len(head[i]) if head else 0] + [len(row[i]) for row in body]) for i in range(ncols)
    ]

    def line(cells: Sequence[str]) -> str:
        padded = (
            c.ljust(w) if a == "l" else c.rjust(w)
            for c, w, a in zip(cells, widths, align, strict=True)
        )
        return indent + "  ".join(padded)

    lines = [] if head is None else [line(head), indent + "  ".join("-" * w for w in widths)]
    lines += [line(row) for row in body]
    return "\n".join(lines)


def format_records(
    records: Sequence[Mapping[str, Any]], columns: Sequence[str], **options: Any
) -> str:
    """:func:`format_table` of dict rows: ``columns`` are the header and the keys (a missing key
    is an empty cell)."""
    return format_table(columns, [[r.get(c) for c in columns] for r in records], **options)
