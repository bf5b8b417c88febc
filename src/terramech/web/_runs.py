"""The saved runs of the API: listed (searched, filtered, paged), read, renamed, deleted.

(No ``from __future__ import annotations`` here: FastAPI reads the route functions'
annotations.)
"""

from typing import Annotated, Any, Literal, get_args

from fastapi import APIRouter, Body, Query, Request, Response
from pydantic import BaseModel, ConfigDict, Field, StringConstraints, model_validator

from terramech._validation import reject_unknown
from terramech.errors import ParameterError
from terramech.store import RUN_NAME_MAX, RUN_NOTE_MAX, Store
from terramech.web._build import NotFound
from terramech.web._limits import Limits

__all__ = ["RUN_KINDS", "RunPatch", "runs_routes"]

#: The kinds of saved run: what saved it (a route with ``save: true``, or a job).
RunKind = Literal["curve", "compare", "ballast", "robot", "sweep", "uncertainty", "simulate"]
RUN_KINDS: tuple[str, ...] = get_args(RunKind)
#: The query parameters of ``GET /api/runs``.
LIST_PARAMETERS = ("q", "kind", "model", "limit", "offset")
#: The default page of ``GET /api/runs`` [runs].
DEFAULT_PAGE = 100
#: The largest offset of ``GET /api/runs`` [runs] (the databases' integers end at 2^63).
MAX_OFFSET = 10**9

_TOTAL = {
    "X-Total-Count": {
        "description": "how many saved runs match the query in all (the list is one page)",
        "schema": {"type": "integer", "minimum": 0},
    }
}


class RunPatch(BaseModel):
    """What ``PATCH /api/runs/{id}`` changes: the run's name, its note, or both."""

    model_config = ConfigDict(extra="forbid")

    name: (
        Annotated[
            str, StringConstraints(strip_whitespace=True, min_length=1, max_length=RUN_NAME_MAX)
        ]
        | None
    ) = Field(
        None,
        description=f"the run's new name: 1 to {RUN_NAME_MAX} characters, leading and "
        "trailing spaces removed",
    )
    note: Annotated[str, StringConstraints(max_length=RUN_NOTE_MAX)] | None = Field(
        None,
        description=f"free text about the run, at most {RUN_NOTE_MAX:,} characters; an "
        "empty string removes the note",
    )

    @model_validator(mode="after")
    def _something(self) -> "RunPatch":
        if self.name is None and self.note is None:
            raise ValueError("give name or note (or both)")
        return self


def _no_nul(value: str | None, field: str) -> None:
    # PostgreSQL stores no NUL character in text; refuse it on every database alike
    if value is not None and "\x00" in value:
        raise ParameterError(f"{field} must not contain a NUL character (\\x00)")


def runs_routes(router: APIRouter, store: Store, limits: Limits) -> None:
    """Register ``/runs`` and ``/runs/{rid}`` (GET, PATCH, DELETE) on ``router``."""
    page = min(DEFAULT_PAGE, limits.max_runs_page)

    @router.get(
        "/runs",
        tags=["runs"],
        summary="Saved runs, newest first (without results): searched, filtered, paged",
        responses={200: {"description": "one page of runs", "headers": _TOTAL}},
    )
    def list_runs(
        request: Request,
        response: Response,
        q: str | None = Query(
            None,
            max_length=RUN_NAME_MAX,
            description="text the run's name contains, case-insensitively (plain text: % "
            "and _ are no wildcards; on SQLite only ASCII letters fold case)",
        ),
        kind: RunKind | None = Query(None, description="only runs of this kind (what saved it)"),
        model: str | None = Query(
            None,
            max_length=64,
            description="only runs of this model: a curve's or uncertainty band's model "
            "(registry name) or a sweep's case.model (a registry name, robot or tractor)",
        ),
        limit: int = Query(
            page,
            ge=0,
            le=limits.max_runs_page,
            description=f"most runs in the answer [runs], 0 to {limits.max_runs_page:,} "
            f"(max_runs_page); default {page}",
        ),
        offset: int = Query(
            0,
            ge=0,
            le=MAX_OFFSET,
            description="runs to skip, newest first [runs] (the page starts after them)",
        ),
    ) -> list[dict[str, Any]]:
        """The runs matching every filter given, newest first; the ``X-Total-Count``
        header says how many match in all (pages: ``offset`` = 0, ``limit``, 2 ``limit``,
        ...)."""
        # a misspelt filter (?name=plot) would list every run as if it matched
        given = request.query_params
        reject_unknown("query parameter", given.keys(), LIST_PARAMETERS)
        for key in LIST_PARAMETERS:
            if len(given.getlist(key)) > 1:
                raise ParameterError(
                    f"{key} is given {len(given.getlist(key))} times; give it once"
                )
        _no_nul(q, "q")
        _no_nul(model, "model")
        rows, total = store.search_runs(q, kind=kind, model=model, limit=limit, offset=offset)
        response.headers["X-Total-Count"] = str(total)
        return [r.to_dict(with_result=False) for r in rows]

    @router.get("/runs/{rid}", tags=["runs"], summary="A saved run: inputs, result, version")
    def get_run(rid: str) -> dict[str, Any]:
        run = store.get_run(rid)
        if run is None:
            raise NotFound(f"no saved run with id {rid!r}")
        return run.to_dict()

    @router.patch(
        "/runs/{rid}",
        tags=["runs"],
        summary="Rename a saved run or change its note",
        responses={200: {"description": "the run as listed (without its result)"}},
    )
    def patch_run(rid: str, body: RunPatch = Body(...)) -> dict[str, Any]:
        """Change the name and/or the note; the inputs and the result stay as computed."""
        _no_nul(body.name, "name")
        _no_nul(body.note, "note")
        run = store.rename_run(rid, name=body.name, note=body.note)
        if run is None:
            raise NotFound(f"no saved run with id {rid!r}")
        return run.to_dict(with_result=False)

    @router.delete("/runs/{rid}", tags=["runs"], summary="Delete a saved run")
    def delete_run(rid: str) -> dict[str, Any]:
        if not store.delete_run(rid):
            raise NotFound(f"no saved run with id {rid!r}")
        return {"id": rid, "deleted": True}
