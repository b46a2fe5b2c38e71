"""Building validated option models from user input (CLI flags, Python keyword arguments),
with messages that name the flag or field, its value, and what would be valid."""

from __future__ import annotations

from typing import Callable, TypeVar

from pydantic import BaseModel, ValidationError

from cotograsp_sdk.errors import CotoError

M = TypeVar("M", bound=BaseModel)


def validated(model: type[M], values: dict, flag: Callable[[str], str] = str) -> M:
    """`model(**values)`, or a CotoError such as `--pose-budget: -1 is not valid: Input should
    be greater than or equal to 1`. `flag` maps a field name to how the user spelt it."""
    try:
        return model(**values)
    except ValidationError as err:
        problems = []
        for e in err.errors():
            field = str(e["loc"][0]) if e["loc"] else ""
            shown = flag(field) if field else model.__name__
            problems.append(f"{shown}: {e.get('input')!r} is not valid: {e['msg'].removeprefix('Value error, ')}")
        raise CotoError("; ".join(problems)) from None
