"""The checkpoint file format: the GA state as JSON data, with a version and a checksum.

A checkpoint holds data only: reading one runs no code, whoever wrote it (a pickle would run
whatever code it names). The file is one line of JSON::

    {"format": "evolve-checkpoint", "version": 2, "checksum": "sha256:<64 hex>", "content": {...}}

``content``:

- ``generation`` (the one finished), ``config_fingerprint``, ``versions`` (the result-deciding
  code versions), ``evaluations``, ``failures``;
- ``random``: Python's ``random.getstate()``, the GA's only random stream: ``version`` (3),
  ``internal`` (625 ints), ``gauss_next`` (a float or null);
- ``population`` and ``hall_of_fame`` (``maxsize``, ``entries`` best first): individuals, each
  ``genes``, ``fitness`` (the fitness values; empty if not evaluated) and ``attributes`` (what the
  GA attached to it: score, status, generation, ...);
- ``logbook``: ``header`` and ``rows`` (one object per generation);
- ``known``: the evaluations kept for ``ga.reuse_fitness``: ``genes``, ``generation``, ``result``
  (the fields of an :class:`~evolve.evaluation.fitness.EvalResult`).
- ``strategy`` (only in a run of ``ga.strategy: cma``, absent for the GA): CMA-ES's state
  (:mod:`evolve.ga.cmaes`): ``name`` ("cma"), ``centroid``, ``pc``, ``ps``, ``diagD`` (vectors
  of the genes' count), ``C`` and ``B`` (square matrices), ``sigma``, ``cond``,
  ``update_count``, and ``numpy_random``, the state of the numpy generator it draws from
  (``bit_generator`` "MT19937", ``key``: 624 words of 32 bits, ``pos``, ``has_gauss``,
  ``cached_gaussian``), as ``numpy.random.RandomState.get_state`` gives it.

Attributes and results are stored field by field, whatever fields they have, so a new field needs
no new format version; they must be plain JSON data (objects with string keys, arrays, strings,
numbers, booleans, null), which a write checks (TypeError naming the offending path). Key order is
kept (the score breakdown's, the logbook's columns). Floats are written as Python's ``repr``, which
reads back bit for bit (-0.0 and subnormals included); NaN and the infinities as ``NaN``,
``Infinity`` and ``-Infinity``, as Python's json module writes and reads them. The checksum is the
sha256 of ``content`` exactly as the file holds it, i.e. of
``json.dumps(content, separators=(",", ":"), ensure_ascii=True)`` with the keys in stored order.

The reader checks the format name, the version, the checksum, the structure (pydantic models,
strict types: a gene is a number, not a string) and that the state hangs together (a valid random
state, the hall of fame best first, attribute names that are plain names, never a method or a
dunder), and rebuilds the DEAP individuals itself (``creator.Gait``); anything else is a
:class:`FormatError` with the reason. Version 1 was a pickle format; evolve reads no pickle.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import random
from typing import Annotated, Any, Literal

from deap import creator, tools
from pydantic import BaseModel, ConfigDict, Field, JsonValue, TypeAdapter, ValidationError

from evolve.evaluation.fitness import EvalResult
from evolve.ga import cmaes, toolbox
from evolve.records.safejson import TooDeep, parse_json

FORMAT_NAME = "evolve-checkpoint"
#: the version of the JSON format (1 was the pickle format)
FORMAT_VERSION = 2


class FormatError(ValueError):
    """Bytes that are not an intact checkpoint of this format; the message says why."""


_STRICT = ConfigDict(extra="forbid", strict=True)
#: an attribute name the reader may set on an individual: a plain name (checked against the
#: class too: never ``fitness`` or a method of list)
AttributeName = Annotated[str, Field(pattern=r"^[A-Za-z][A-Za-z0-9_]*$")]
Count = Annotated[int, Field(ge=0)]
#: a word of a Mersenne Twister state
Word = Annotated[int, Field(ge=0, lt=2**32)]


class _Individual(BaseModel):
    model_config = _STRICT
    genes: list[float]
    fitness: list[float]
    attributes: dict[AttributeName, JsonValue]


class _Evaluation(BaseModel):
    model_config = _STRICT
    genes: list[float]
    generation: Count
    result: dict[str, JsonValue]


class _HallOfFame(BaseModel):
    model_config = _STRICT
    maxsize: Count
    entries: list[_Individual]


class _Logbook(BaseModel):
    model_config = _STRICT
    header: list[str] | None
    rows: list[dict[str, JsonValue]]


class _PythonRandom(BaseModel):
    model_config = _STRICT
    version: Literal[3]
    internal: Annotated[list[Count], Field(min_length=625, max_length=625)]
    gauss_next: float | None


class _NumpyRandom(BaseModel):
    model_config = _STRICT
    bit_generator: Literal["MT19937"]
    key: Annotated[
        list[Annotated[int, Field(ge=0, lt=2**32)]], Field(min_length=624, max_length=624)
    ]
    pos: Annotated[int, Field(ge=0, le=624)]
    has_gauss: Literal[0, 1]
    cached_gaussian: float


class _CmaState(BaseModel):
    model_config = _STRICT
    name: Literal["cma"]
    centroid: list[float]
    pc: list[float]
    ps: list[float]
    diagD: list[float]  # noqa: N815 - DEAP's name
    C: list[list[float]]  # noqa: N815
    B: list[list[float]]  # noqa: N815
    sigma: float
    cond: float
    update_count: Count
    numpy_random: _NumpyRandom


class Content(BaseModel):
    """A checkpoint's ``content``, its structure checked (strict types)."""

    model_config = _STRICT
    generation: Count
    config_fingerprint: str
    versions: dict[str, str]
    evaluations: Count
    failures: Count
    random: _PythonRandom
    population: list[_Individual]
    hall_of_fame: _HallOfFame
    logbook: _Logbook
    known: list[_Evaluation]
    strategy: _CmaState | None = None


class _File(BaseModel):
    model_config = _STRICT
    format: Literal["evolve-checkpoint"]
    version: Literal[2]
    checksum: Annotated[str, Field(pattern=r"^sha256:[0-9a-f]{64}$")]
    content: dict[str, Any]


_RESULT = TypeAdapter(EvalResult)


def _issues(exc: ValidationError, prefix: str, most: int = 3) -> str:
    errors = exc.errors()
    text = "; ".join(
        f"{'.'.join([prefix, *map(str, e['loc'])])}: {e['msg']}" for e in errors[:most]
    )
    return text + (f" (and {len(errors) - most} more)" if len(errors) > most else "")


def _serialized(data: Any) -> str:
    return json.dumps(data, separators=(",", ":"), ensure_ascii=True, allow_nan=True)


def _checksum(text: str) -> str:
    return "sha256:" + hashlib.sha256(text.encode("ascii")).hexdigest()


# -- writing -------------------------------------------------------------------------------------
def _fields(value: Any) -> Any:
    """A dataclass (an EvalResult) as a dict of its fields, recursively, tuples as lists (its
    typed fields are tuples again on reading)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _fields(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {k: _fields(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_fields(v) for v in value]
    return value


def _individual_data(ind) -> dict:
    attributes = {k: v for k, v in vars(ind).items() if k != "fitness"}
    return {"genes": list(ind), "fitness": list(ind.fitness.values), "attributes": attributes}


def content_of(state, fingerprint: str, versions: dict[str, str]) -> dict:
    """The ``content`` of a checkpoint of ``state`` (an :class:`evolve.ga.checkpoint.GAState`), as
    plain data; TypeError if some of it is not plain JSON data."""
    if state.logbook.chapters:
        raise TypeError("cannot checkpoint a logbook with chapters")
    version, internal, gauss_next = state.random_state
    hof = state.hall_of_fame
    content = {
        "generation": state.generation,
        "config_fingerprint": fingerprint,
        "versions": dict(versions),
        "evaluations": state.evaluations,
        "failures": state.failures,
        "random": {"version": version, "internal": list(internal), "gauss_next": gauss_next},
        "population": [_individual_data(ind) for ind in state.population],
        "hall_of_fame": {"maxsize": hof.maxsize, "entries": [_individual_data(i) for i in hof]},
        "logbook": {
            "header": None if state.logbook.header is None else list(state.logbook.header),
            "rows": [dict(row) for row in state.logbook],
        },
        "known": [
            {"genes": list(genes), "generation": gen, "result": _fields(res)}
            for genes, (gen, res) in state.known.items()
        ],
    }
    if state.strategy is not None:
        content["strategy"] = state.strategy  # absent for the GA: its files are as before
    try:
        Content.model_validate(content)  # what the reader accepts, checked before writing
    except ValidationError as exc:
        raise TypeError(
            "cannot checkpoint the GA state, it is not plain JSON data: "
            + _issues(exc, "content", most=5)
        ) from None
    return content


def encode(state, fingerprint: str, versions: dict[str, str]) -> str:
    """The text of a checkpoint file of ``state``."""
    body = _serialized(content_of(state, fingerprint, versions))
    head = _serialized({"format": FORMAT_NAME, "version": FORMAT_VERSION})
    return f'{head[:-1]},"checksum":"{_checksum(body)}","content":{body}}}\n'


# -- reading -------------------------------------------------------------------------------------
def verified(raw: bytes) -> Content:
    """The content of a checkpoint file's bytes, its format, version, checksum and structure
    checked; FormatError if they are not an intact checkpoint."""
    if not raw:
        raise FormatError("empty (0 bytes)")
    if raw[:1] == b"\x80" and raw[1:2] in (b"\x02", b"\x03", b"\x04", b"\x05"):
        raise FormatError(
            f"a pickle, not a JSON checkpoint (pickle protocol {raw[1]}); evolve reads no pickle: "
            "loading one runs the code it names"
        )
    try:
        data = parse_json(raw)
    except UnicodeDecodeError as exc:
        raise FormatError(f"not JSON text (not UTF-8 at byte {exc.start})") from None
    except json.JSONDecodeError as exc:
        raise FormatError(
            f"not valid JSON, truncated or damaged ({exc.msg} at char {exc.pos} of {len(raw)})"
        ) from None
    except TooDeep as exc:
        raise FormatError(f"not a checkpoint: {exc}") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT_NAME:
        raise FormatError(f'not an evolve checkpoint (no "format": "{FORMAT_NAME}")')
    if data.get("version") != FORMAT_VERSION:
        raise FormatError(
            f"checkpoint format version {data.get('version')!r}; this evolve reads version "
            f"{FORMAT_VERSION}"
        )
    try:
        envelope = _File.model_validate(data)
    except ValidationError as exc:
        raise FormatError("unexpected structure: " + _issues(exc, "file")) from None
    actual = _checksum(_serialized(envelope.content))
    if actual != envelope.checksum:
        raise FormatError(
            "checksum mismatch: the content was changed or damaged after it was written (the "
            f"file says {envelope.checksum[:19]}..., the content hashes to {actual[:19]}...)"
        )
    try:
        return Content.model_validate(envelope.content)
    except ValidationError as exc:
        raise FormatError("unexpected content: " + _issues(exc, "content")) from None


def _individual(entry: _Individual):
    arity = len(creator.GaitFitness.weights)
    if entry.fitness and len(entry.fitness) != arity:  # DEAP would drop the extra values
        raise FormatError(
            f"unexpected content: a fitness of {len(entry.fitness)} values; an individual's "
            f"fitness has {arity} (or none before it is evaluated)"
        )
    ind = creator.Gait(entry.genes)
    if entry.fitness:
        ind.fitness.values = tuple(entry.fitness)
    for name, value in entry.attributes.items():
        if hasattr(creator.Gait, name):
            raise FormatError(f"unexpected content: an attribute named {name!r}")
        setattr(ind, name, value)
    return ind


def decode(content: Content) -> tuple[dict[str, Any], str, dict[str, str]]:
    """(the fields of an :class:`evolve.ga.checkpoint.GAState`, config fingerprint, code versions)
    of a checkpoint's :func:`verified` content; FormatError if its state does not hang
    together."""
    rnd = content.random
    random_state = (rnd.version, tuple(rnd.internal), rnd.gauss_next)
    try:
        random.Random().setstate(random_state)
    except (ValueError, TypeError, OverflowError) as exc:
        raise FormatError(f"unexpected content: random: not a state of Python's ({exc})") from None
    hof = toolbox.make_hall_of_fame(content.hall_of_fame.maxsize)
    hof.items = [_individual(e) for e in content.hall_of_fame.entries]
    hof.keys = [ind.fitness for ind in reversed(hof.items)]  # DEAP keeps the keys worst first
    if len(hof.items) > hof.maxsize or any(
        a.fitness < b.fitness for a, b in zip(hof.items, hof.items[1:], strict=False)
    ):
        raise FormatError("unexpected content: hall_of_fame: over maxsize, or not best first")
    logbook = tools.Logbook()
    header = content.logbook.header
    later = [c for c in toolbox.LATER_TIMING_COLUMNS if header and c not in header]
    logbook.header = header + later if later else header  # an older evolve's: its cells empty
    logbook.extend([{**row, **dict.fromkeys(later)} for row in content.logbook.rows])
    known = {}
    for i, entry in enumerate(content.known):
        try:
            result = _RESULT.validate_python(entry.result)
        except ValidationError as exc:
            raise FormatError("unexpected content: " + _issues(exc, f"known.{i}.result")) from None
        known[tuple(entry.genes)] = (entry.generation, result)
    if len(known) != len(content.known):
        raise FormatError("unexpected content: known: a genome listed twice")
    strategy = None
    if content.strategy is not None:
        strategy = content.strategy.model_dump()
        try:
            cmaes.numpy_generator(strategy["numpy_random"])
        except (ValueError, TypeError, OverflowError) as exc:
            raise FormatError(
                f"unexpected content: strategy.numpy_random: not a state of numpy's ({exc})"
            ) from None
    fields = {
        "generation": content.generation,
        "population": [_individual(e) for e in content.population],
        "hall_of_fame": hof,
        "logbook": logbook,
        "random_state": random_state,
        "evaluations": content.evaluations,
        "failures": content.failures,
        "known": known,
        "strategy": strategy,
    }
    return fields, content.config_fingerprint, dict(content.versions)
