"""The one capped reader of what a run directory hands evolve: a file over its limit is refused by
its size before it is read, JSON nested past the limit is refused however deep (no
RecursionError), what is not a regular file (a FIFO, a device) is refused without waiting for
it, and the readers built on it (logbook.csv here; checkpoints, best.json, versions.json and
configs in their own tests) say which file and why."""

from __future__ import annotations

import json
import os
import tracemalloc

import pytest
from evolve_testutil import run_with_timeout

from evolve import cli
from evolve.commands import summary
from evolve.records.safejson import (
    MAX_DEPTH,
    MB,
    FileTooLarge,
    NotRegularFile,
    TooDeep,
    parse_json,
    read_capped,
)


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


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="named pipes are POSIX")
def test_what_is_not_a_regular_file_is_refused_without_waiting_for_it(tmp_path, capsys):
    fifo = tmp_path / "f.yaml"
    os.mkfifo(fifo)  # nobody writes into it: open() alone would wait forever
    with pytest.raises(NotRegularFile, match="not a regular file but a named pipe"):
        run_with_timeout(lambda: read_capped(fifo, MB, "a config file"), 10)
    assert run_with_timeout(lambda: cli.main(["run", str(fifo)]), 10) == 2
    err = capsys.readouterr().err
    assert err == (
        f"evolve: {fifo}: 1 error\n"
        "  - cannot read the config file: not a regular file but a named pipe (FIFO)\n"
    )
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    os.mkfifo(run_dir / "best.json")
    assert run_with_timeout(lambda: cli.main(["replay", str(run_dir)]), 10) == 2
    assert "best.json: cannot be read (not a regular file but a named pipe (FIFO))" in (
        capsys.readouterr().err
    )
    if os.path.exists("/dev/zero"):  # endless: refused as a device, not read to the limit
        assert cli.main(["run", "/dev/zero"]) == 2
        assert "not a regular file but a character device" in capsys.readouterr().err
