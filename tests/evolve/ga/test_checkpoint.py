"""Checkpoints as data: the JSON format (fields, version, checksum), exact round trips (floats,
random state, attributes the GA attaches), damaged files skipped on resume, temporary files of
interrupted writes removed, pickles refused with what to do, never unpickled by
show or resume."""

from __future__ import annotations

import json
import math
import pickle
import random
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from evolve_testutil import content_checksum, fake_config, forge

from evolve import cli
from evolve.config.errors import ConfigError
from evolve.config.load import validate_config
from evolve.evaluation.fitness import EvalResult
from evolve.ga import run
from evolve.ga.checkpoint import (
    CheckpointError,
    checkpoint_path,
    list_checkpoints,
    load_checkpoint,
    prepare_resume,
    save_checkpoint,
)
from evolve.ga.checkpoint_format import encode
from evolve.ga.toolbox import TIMING_COLUMNS

CHANGES = {"env": {"kwargs": {"noise": 0.5}}}


def snapshot(state, timing: bool = True) -> dict:
    """The whole GA state: individuals with every attribute (fitness compared by value);
    without ``timing``, not what differs between equivalent runs (wall clock, worker pids)."""
    return {
        "generation": state.generation,
        "population": [(list(i), vars(i)) for i in state.population],
        "hall_of_fame": [(list(i), vars(i)) for i in state.hall_of_fame],
        "hof_keys": [k.values for k in state.hall_of_fame.keys],
        "maxsize": state.hall_of_fame.maxsize,
        "logbook": [
            {k: v for k, v in row.items() if timing or k not in TIMING_COLUMNS}
            for row in state.logbook
        ],
        "header": state.logbook.header,
        "random_state": state.random_state,
        "counts": (state.evaluations, state.failures),
        "known": [
            (genes, gen, res if timing else replace(res, seconds=0.0, worker=0))
            for genes, (gen, res) in state.known.items()
        ],
    }


def start(tmp_path: Path, name: str, stop_after: int | None = None):
    config = validate_config(fake_config(**CHANGES))
    run_dir = tmp_path / name
    run_dir.mkdir()
    state = run.start(config, run_dir, stop_after=stop_after, progress=lambda line: None)
    return state, run_dir


def resume_quietly(run_dir: Path):
    return run.resume(prepare_resume(run_dir), progress=lambda line: None)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """An uninterrupted 4-generation run of the fake env (with clones reused: known is kept)."""
    return start(tmp_path_factory.mktemp("ref"), "ref")


# -- the format -----------------------------------------------------------------------------------
def test_the_file_is_one_json_object_with_format_version_checksum_and_content(reference):
    state, run_dir = reference
    text = checkpoint_path(run_dir, 4).read_text()
    data = json.loads(text)
    assert list(data) == ["format", "version", "checksum", "content"]
    assert (data["format"], data["version"]) == ("evolve-checkpoint", 2)
    assert data["checksum"] == content_checksum(text)
    content = data["content"]
    assert list(content) == [
        "generation",
        "config_fingerprint",
        "versions",
        "evaluations",
        "failures",
        "random",
        "population",
        "hall_of_fame",
        "logbook",
        "known",
    ]
    assert content["generation"] == 4 and len(content["population"]) == 8
    first = content["population"][0]
    assert set(first) == {"genes", "fitness", "attributes"}
    assert {"score", "status", "generation"} <= set(first["attributes"])  # whatever the GA set
    assert set(first["attributes"]) == set(vars(state.population[0])) - {"fitness"}
    assert content["hall_of_fame"]["maxsize"] == 3 and len(content["hall_of_fame"]["entries"]) == 3
    assert len(content["known"]) == len(state.known) > 0
    assert len(content["random"]["internal"]) == 625
    assert text.count("\n") == 1 and text.endswith("}\n")


def test_a_checkpoint_reads_back_as_the_state_it_was_written_from(reference):
    state, run_dir = reference
    payload = load_checkpoint(checkpoint_path(run_dir, 4))
    assert snapshot(payload["state"]) == snapshot(state)
    again = encode(payload["state"], payload["fingerprint"], payload["versions"])
    assert again == checkpoint_path(run_dir, 4).read_text()  # and writes back byte for byte
    # key order kept: the score breakdown (Eq (4) first), the logbook's columns
    back = payload["state"].population[0]
    assert list(back.score) == list(state.population[0].score)
    assert [list(r) for r in payload["state"].logbook] == [list(r) for r in state.logbook]


def test_floats_round_trip_bit_for_bit(reference, tmp_path):
    state, run_dir = reference
    config = validate_config(fake_config(**CHANGES))
    special = [-0.0, 0.0, 1e-300, 5e-324, 0.1 + 0.2, 1.7976931348623157e308, 1 / 3]
    state = load_checkpoint(checkpoint_path(run_dir, 4))["state"]
    ind = state.population[0]
    ind.score = {**ind.score, "special": special, "nan": math.nan, "inf": [math.inf, -math.inf]}
    save_checkpoint(tmp_path, state, config, {})
    back = load_checkpoint(checkpoint_path(tmp_path, 4))["state"].population[0]
    assert [x.hex() for x in back.score["special"]] == [x.hex() for x in special]
    assert math.copysign(1.0, back.score["special"][0]) == -1.0
    assert math.isnan(back.score["nan"]) and back.score["inf"] == [math.inf, -math.inf]
    # the fitnesses and genes of a real run (every one of them), bit for bit
    ref = reference[0]
    ref_bits = [
        (float(f).hex(), [g.hex() for g in i]) for i in ref.population for f in i.fitness.values
    ]
    again = load_checkpoint(checkpoint_path(run_dir, 4))["state"]
    bits = [
        (float(f).hex(), [g.hex() for g in i]) for i in again.population for f in i.fitness.values
    ]
    assert bits == ref_bits


def test_the_random_state_is_restored_exactly(tmp_path):
    state, run_dir = start(tmp_path, "r", stop_after=2)
    restored = load_checkpoint(checkpoint_path(run_dir, 2))["state"].random_state
    assert restored == state.random_state  # random.getstate() after generation 2
    assert isinstance(restored, tuple) and isinstance(restored[1], tuple)
    ours, theirs = random.Random(), random.Random()
    ours.setstate(restored)
    theirs.setstate(state.random_state)
    assert [ours.random() for _ in range(5)] == [theirs.random() for _ in range(5)]


def test_new_plain_data_fields_need_no_new_format(reference, tmp_path):
    state = load_checkpoint(checkpoint_path(reference[1], 4))["state"]
    config = validate_config(fake_config(**CHANGES))
    per_scenario = [{"course": "slope1", "fitness": 1.25, "outcome": "fell", "steps": 3}]
    state.population[0].scenarios = per_scenario  # an attribute the GA may attach one day
    genes = next(iter(state.known))
    generation, result = state.known[genes]
    state.known[genes] = (generation, EvalResult(2.5, "ok", "", {"S_t": 2.5, "fell": False}, 7))
    save_checkpoint(tmp_path, state, config, {})
    back = load_checkpoint(checkpoint_path(tmp_path, 4))["state"]
    assert back.population[0].scenarios == per_scenario
    assert back.known[genes] == state.known[genes]


@pytest.mark.parametrize(
    ("value", "why"),
    [((1, 2), "a tuple"), (np.int64(3), "a numpy integer"), ({1: "x"}, "a non-string key")],
)
def test_writing_data_that_is_not_plain_json_fails_and_names_it(reference, tmp_path, value, why):
    state = load_checkpoint(checkpoint_path(reference[1], 4))["state"]
    state.population[2].extra = value
    with pytest.raises(TypeError, match=r"content\.population\.2\.attributes\.extra"):
        save_checkpoint(tmp_path, state, validate_config(fake_config(**CHANGES)), {})
    assert not list_checkpoints(tmp_path), why


# -- damaged, foreign and forged files ------------------------------------------------------------
DAMAGES = {
    "empty": (lambda text: b"", "empty \\(0 bytes\\)"),
    "truncated": (lambda text: text.encode()[: len(text) // 2], "not valid JSON, truncated"),
    "random": (
        lambda text: bytes(np.random.default_rng(1).integers(0, 256, 3000, np.uint8)),
        "not JSON text",
    ),
    "edited": (
        lambda text: text.replace('"status":"ok"', '"status":"OK"', 1).encode(),
        "checksum mismatch",
    ),
    "pickle": (lambda text: pickle.dumps({"format": 1}), "a pickle, not a JSON checkpoint"),
    "0x80": (lambda text: b"\x80\x81" + bytes(range(256)), "not JSON text"),  # not a pickle
    "foreign": (lambda text: b'{"generation": 4}', "not an evolve checkpoint"),
    "newer": (
        lambda text: text.replace('"version":2', '"version":3', 1).encode(),
        "format version 3; this evolve reads version 2",
    ),
}


@pytest.mark.parametrize("damage", sorted(DAMAGES))
def test_a_damaged_newest_checkpoint_is_skipped_and_the_run_resumes_identically(
    reference, tmp_path, damage, capsys
):
    full, _ = reference
    _, run_dir = start(tmp_path, "cut", stop_after=3)
    newest = checkpoint_path(run_dir, 3)
    change, why = DAMAGES[damage]
    newest.write_bytes(change(newest.read_text()))
    with pytest.raises(CheckpointError, match=why):
        load_checkpoint(newest)
    assert cli.main(["resume", str(run_dir)]) == 0
    err = capsys.readouterr().err
    note = "skipped checkpoints/gen-0003.json: "
    assert note in err and "resuming from checkpoints/gen-0002.json" in err
    assert note in (run_dir / "run.log").read_text()
    assert snapshot(load_checkpoint(checkpoint_path(run_dir, 4))["state"], False) == snapshot(
        full, False
    )


def test_forged_content_is_rejected_even_with_a_valid_checksum(reference, tmp_path):
    src = checkpoint_path(reference[1], 2)
    forgeries = {
        "dunder": (lambda c: c["population"][0]["attributes"].update({"__class__": 1}), "pattern"),
        "method": (lambda c: c["population"][0]["attributes"].update({"append": 1}), "'append'"),
        "string gene": (lambda c: c["population"][0]["genes"].__setitem__(0, "0.07"), "genes.0"),
        "extra key": (lambda c: c.update({"code": "import os"}), "content.code"),
        "random": (lambda c: c["random"]["internal"].__setitem__(624, 10**6), "random"),
        "renamed": (lambda c: c.update({"generation": 1}), "holds generation 1"),
        "hof order": (lambda c: c["hall_of_fame"]["entries"].reverse(), "best first"),
    }
    for name, (edit, why) in forgeries.items():
        path = tmp_path / "checkpoints" / "gen-0002.json"
        path.parent.mkdir(exist_ok=True)
        shutil.copy(src, path)
        forge(path, edit)
        with pytest.raises(CheckpointError, match=why):
            load_checkpoint(path)
        print(name, "rejected")


def test_resume_exits_2_when_no_checkpoint_loads(tmp_path, capsys):
    _, run_dir = start(tmp_path, "r", stop_after=2)
    checkpoint_path(run_dir, 1).write_bytes(b"")
    checkpoint_path(run_dir, 2).write_bytes(b"\x00garbage")
    assert cli.main(["resume", str(run_dir)]) == 2
    err = capsys.readouterr().err
    assert "checkpoints/gen-0002.json: not valid JSON" in err
    assert "checkpoints/gen-0001.json: empty (0 bytes)" in err
    assert "none of its 2 checkpoint(s) can be read" in err and "Traceback" not in err


def test_temporary_files_of_interrupted_writes_are_removed_on_resume_and_never_read(
    reference, tmp_path
):
    full, _ = reference
    _, run_dir = start(tmp_path, "t", stop_after=2)
    leftovers = [
        run_dir / "checkpoints" / ".gen-0003.json.k2x_9abc.tmp",
        run_dir / ".best.json.a1b2c3d4.tmp",
        run_dir / ".logbook.csv.zzzzzzzz.tmp",
    ]
    for p in leftovers:
        p.write_text("{")
    shutil.copy(checkpoint_path(run_dir, 2), leftovers[0])  # even a whole one is not a checkpoint
    kept = run_dir / ".notes.tmp"  # not a name atomic_write makes
    kept.write_text("mine")
    assert [n for n, _ in list_checkpoints(run_dir)] == [1, 2]
    point = prepare_resume(run_dir)
    assert point.state.generation == 2
    assert not any(p.exists() for p in leftovers) and kept.exists()
    assert point.notes == (
        "removed 3 temporary file(s) of writes a kill interrupted: .best.json.a1b2c3d4.tmp, "
        ".logbook.csv.zzzzzzzz.tmp, checkpoints/.gen-0003.json.k2x_9abc.tmp",
    )
    assert snapshot(run.resume(point, progress=lambda line: None), False) == snapshot(full, False)


# -- pickles: refused with what to do, never unpickled ---------------------------------------------
def to_pickles(run_dir: Path) -> None:
    """The run's checkpoints as pickles (a format evolve never reads)."""
    for generation, path in list_checkpoints(run_dir):
        payload = load_checkpoint(path)
        old = {k: payload[k] for k in ("fingerprint", "versions", "state")}
        checkpoint_path(run_dir, generation, ".pkl").write_bytes(pickle.dumps({"format": 1, **old}))
        path.unlink()


def test_resume_refuses_pickles_naming_the_file_why_and_what_to_do(reference, tmp_path, capsys):
    _, run_dir = start(tmp_path, "old", stop_after=2)
    to_pickles(run_dir)
    newest = checkpoint_path(run_dir, 2, ".pkl")
    with pytest.raises(ConfigError, match="loading a pickle runs whatever code it holds"):
        prepare_resume(run_dir)
    assert cli.main(["resume", str(run_dir)]) == 2
    err = capsys.readouterr().err
    assert f"{newest}: the run's checkpoints are pickles" in err  # what file
    assert "evolve does not read them" in err  # why
    assert f"`evolve run {run_dir / 'config.yaml'} --out NEW_DIR`" in err  # what to do
    assert newest.exists() and list_checkpoints(run_dir) == []  # nothing written or removed


class Touch:
    """A pickle that creates a file when it is loaded."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def __reduce__(self):
        return (Path.touch, (self.path,))


def test_no_command_unpickles_a_planted_checkpoint(reference, tmp_path, capsys):
    marker = tmp_path / "pwned"
    bomb = pickle.dumps(Touch(marker))
    pickle.loads(bomb)  # the control: loading it does create the file
    assert marker.exists()
    marker.unlink()
    run_dir = tmp_path / "run"
    shutil.copytree(reference[1], run_dir)
    checkpoint_path(run_dir, 9).write_bytes(bomb)
    assert cli.main(["show", str(run_dir)]) == 0
    assert cli.main(["resume", str(run_dir)]) == 0  # gen-0009.json skipped: 4/4, complete
    assert "skipped checkpoints/gen-0009.json: a pickle, not a JSON" in capsys.readouterr().err
    checkpoint_path(run_dir, 9, ".pkl").write_bytes(bomb)
    assert cli.main(["show", str(run_dir)]) == 0
    assert cli.main(["resume", str(run_dir)]) == 2  # a pickle newer than every JSON: refused
    assert "the run's checkpoints are pickles" in capsys.readouterr().err
    assert cli.main(["evaluate", str(run_dir), "--courses", "1", "--workers", "1"]) == 0
    # no command converts pickles any more (evolve convert, resume --trust-pickle: removed)
    for argv in (["convert", str(run_dir)], ["resume", str(run_dir), "--trust-pickle"]):
        with pytest.raises(SystemExit) as err:
            cli.main(argv)
        assert err.value.code == 2
    assert not marker.exists()
