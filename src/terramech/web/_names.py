"""The name a request may give the run it saves (``run_name``; the saved-runs library)."""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import AfterValidator, Field, StringConstraints

from terramech.store import RUN_NAME_MAX

__all__ = ["RunName", "run_name_field"]


def _no_nul(value: str) -> str:
    # PostgreSQL stores no NUL character in text; refuse it on every database alike
    if "\x00" in value:
        raise ValueError("must not contain a NUL character (\\x00)")
    return value


#: 1 to RUN_NAME_MAX characters once leading and trailing spaces are removed, no NUL.
RunName = Annotated[
    str,
    StringConstraints(strip_whitespace=True, min_length=1, max_length=RUN_NAME_MAX),
    AfterValidator(_no_nul),
]


def run_name_field(saved: str = "with save: true") -> Any:
    """The ``run_name`` field of a request body (``saved``: when the run is saved)."""
    return Field(
        None,
        description=f"{saved}, the saved run's name: 1 to {RUN_NAME_MAX} characters, leading "
        "and trailing spaces removed (default: made from its kind and what it ran, e.g. "
        "'curve: wong_reece'); it can be changed later (PATCH /api/runs/{id})",
    )
