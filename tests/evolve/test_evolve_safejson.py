"""The one capped reader of what a run directory hands evolve: a file over its limit is refused by
its size before it is read, JSON nested past the limit is refused however deep (no
RecursionError), and the readers built on it (logbook.csv here; checkpoints, best.json,
versions.json and configs in their own tests) say which file and why."""

from __future__ import annotations

import json
import os
import tracemalloc

import pytest

from evolve import cli
from evolve.commands import summary
from evolve.records.safejson import MAX_DEPTH, MB, FileTooLarge, TooDeep, parse_json, read_capped


def test_a_file_over_the_limit_is_refused_before_it_is_read(tmp_path):
    huge = tmp_path / "gen-0002.json"
    with open(huge, "wb") as fh:
        fh.truncate(400 * MB)  # sparse: 400 MB long, nothing on disk
    tracemalloc.start()
    with pytest.raises(FileTooLarge) as err:
        read_capped(huge, 256 * MB, "a checkpoint")
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert str(err.value) == (
        "400 MB, more than the 256 MB that a checkpoint may be; evolve does not read it"
    )
    assert peak < MB  # not read
    assert os.path.getsize(huge) == 400 * MB
    small = tmp_path / "small"
    small.write_bytes(b"12345")
    assert read_capped(small, 5, "a file") == b"12345"
    with pytest.raises(FileTooLarge, match="^5 bytes, more than the 4 bytes that a file may be"):
        read_capped(small, 4, "a file")


@pytest.mark.parametrize(
    "text",
    [
        "[" * 100_000 + "]" * 100_000,
        "[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1),
        '{"a":' * 33 + "1" + "}" * 33,
    ],
)
def test_json_nested_past_the_limit_is_refused(text):
    with pytest.raises(TooDeep, match="^nested more than 32 levels deep"):
        parse_json(text.encode())


def test_json_up_to_the_limit_reads_as_json_does():
    text = "[" * MAX_DEPTH + "NaN" + "]" * MAX_DEPTH
    assert repr(parse_json(text.encode())) == repr(json.loads(text))


def test_a_logbook_over_its_limit_is_not_read(tmp_path, capsys, monkeypatch):
    (tmp_path / "config.yaml").write_text("ga: {generations: 2}\n")
    (tmp_path / "logbook.csv").write_text("gen,max\n" + "1,2.5\n" * 40)
    monkeypatch.setattr(summary, "LOGBOOK_LIMIT_BYTES", 100)
    assert cli.main(["show", str(tmp_path)]) == 2
    assert capsys.readouterr().err == (
        f"evolve: show: 1 error\n  - {tmp_path / 'logbook.csv'}: not a logbook.csv of evolve (248 "
        "bytes, more than the 100 bytes that a logbook.csv may be; evolve does not read it)\n"
    )
