"""The one way evolve checks values: pydantic, with these strict field types.

The types accept what a user means and nothing else: a number is an int or a float (an int where
an int is asked for), never a boolean or a string, and a real number is finite. The config schema
(:mod:`evolve.config.schema`, :mod:`evolve.config.evaluation`) is built from them and
:class:`Model`, the env checks reuse them through :func:`validated`, the held-out request
(:class:`evolve.commands.evaluate.HeldOutRequest`) through :func:`problem`, and the command
line's numeric options through :func:`argument_type`. :func:`issues_of` turns a
pydantic error into :class:`~evolve.config.errors.ConfigIssue` s that name the key's dotted path
and what is allowed.
"""

from __future__ import annotations

import argparse
import functools
from collections.abc import Callable, Sequence
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError

from evolve.config.errors import ConfigIssue, did_you_mean

#: a finite real number (an int is taken as a float)
Real = Annotated[float, Field(strict=True, allow_inf_nan=False)]
#: a probability, in [0, 1]
Probability = Annotated[float, Field(strict=True, ge=0.0, le=1.0, allow_inf_nan=False)]
#: a finite real number > 0
PositiveReal = Annotated[float, Field(strict=True, gt=0.0, allow_inf_nan=False)]
#: true or false
Flag = Annotated[bool, Field(strict=True)]


class Model(BaseModel):
    """The base of every config model: unknown keys are errors, a validated model is frozen."""

    model_config = ConfigDict(extra="forbid", frozen=True)


def Int(ge: int, le: int | None = None) -> Any:  # noqa: N802 - used like a type
    """An integer in [ge, le] (le None: no upper bound)."""
    return Annotated[int, Field(strict=True, ge=ge, le=le)]


@functools.cache
def _adapter(kind: Any) -> TypeAdapter:
    return TypeAdapter(kind)


def validated(kind: Any, value: Any) -> Any | None:
    """``value`` validated as ``kind`` (a model class or one of these types), or None if it is not
    valid (its error is reported elsewhere)."""
    try:
        return _adapter(kind).validate_python(value)
    except ValidationError:
        return None


def _first_error(exc: ValidationError, value: Any) -> str:
    """The first error of ``exc`` and the value that raised it, as a user reads it."""
    msg = exc.errors(include_url=False)[0]["msg"]
    return f"{msg.removeprefix('Value error, ')} (got {value!r})"


def problem(kind: Any, value: Any) -> str | None:
    """What is wrong with ``value`` as ``kind`` (a model class or one of these types), in the
    words :func:`argument_type` uses; None if it is valid."""
    try:
        _adapter(kind).validate_python(value)
    except ValidationError as exc:
        return _first_error(exc, value)
    return None


def argument_type(kind: Any) -> Callable[[str], Any]:
    """An argparse ``type=``: the option's text validated as ``kind``."""

    def parse(text: str) -> Any:
        try:
            return _adapter(kind).validate_strings(text)
        except ValidationError as exc:
            raise argparse.ArgumentTypeError(_first_error(exc, text)) from None

    return parse


# -- pydantic's errors, for a user ---------------------------------------------------------------
class _DictOf:
    """Marker: a dict whose values are ``model``; the next loc part is a free key."""

    def __init__(self, model: type[BaseModel]) -> None:
        self.model = model


def _allowed_keys(root: type[BaseModel], loc: Sequence[Any]) -> list[str] | None:
    """The keys allowed at ``loc`` (a pydantic error location) below the model ``root``."""
    model: Any = root
    for part in loc:
        if isinstance(model, _DictOf):
            model = model.model
            continue
        fields = getattr(model, "model_fields", None)
        if fields is None or part not in fields:
            return None
        ann = fields[part].annotation
        if (
            getattr(ann, "__origin__", None) is dict
            and isinstance(ann.__args__[1], type)
            and issubclass(ann.__args__[1], BaseModel)
        ):
            model = _DictOf(ann.__args__[1])
        else:
            model = ann
    if isinstance(model, type) and issubclass(model, BaseModel):
        return list(model.model_fields)
    return None


def issues_of(exc: ValidationError, root: type[BaseModel]) -> list[ConfigIssue]:
    """One issue per error of ``exc``, raised validating the model ``root``: the dotted path,
    and for an unknown key the allowed ones (and the likely one meant)."""
    issues = []
    for err in exc.errors(include_url=False):
        loc = list(err["loc"])
        path = ".".join(str(p) for p in loc)
        kind = err["type"]
        if kind == "extra_forbidden":
            allowed = _allowed_keys(root, loc[:-1])
            msg = (
                "unknown key"
                + did_you_mean(str(loc[-1]), allowed or ())
                + (f"; allowed keys: {', '.join(allowed)}" if allowed else "")
            )
        elif kind == "missing":
            msg = "required key is missing"
        else:
            msg = err["msg"]
            if msg.startswith("Value error, "):
                msg = msg[len("Value error, ") :]
            if "input" in err and not isinstance(err["input"], (dict, list)):
                msg += f" (got {err['input']!r})"
        issues.append(ConfigIssue(path, msg))
    return issues
