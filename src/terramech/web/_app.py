"""The FastAPI application: routes, authentication, limits and error handling.

(No ``from __future__ import annotations`` here: FastAPI reads the route functions'
annotations, some of which are models made at run time.)
"""

import hmac
import ipaddress
import logging
from collections.abc import Callable
from contextlib import asynccontextmanager
from typing import Any

import anyio
from fastapi import APIRouter, Body, Depends, FastAPI, HTTPException, Query, Request
from fastapi.exception_handlers import http_exception_handler
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import BaseModel
from starlette.exceptions import HTTPException as StarletteHTTPException

from terramech import __version__, catalogue
from terramech._validation import reject_unknown
from terramech.casefile import soil_from_dict, tyre_from_dict
from terramech.errors import ParameterError, TerramechError, UnknownModelError
from terramech.registry import models
from terramech.store import KINDS, Store
from terramech.web import _api
from terramech.web._build import NotFound, build_tractor, measurements_from_record, refuse_paths
from terramech.web._jobs import JobRunner
from terramech.web._limits import Limits, TooMany
from terramech.web._openapi import document_errors
from terramech.web._runs import runs_routes
from terramech.web._simulate import simulation_work
from terramech.web._ui import mount_ui

log = logging.getLogger("terramech.web")

CATALOGUE_KINDS = ("soils", "tyres", "wheels", "surfaces", "tractors", "materials")
_LOOPBACK_NAMES = ("localhost",)


# ----------------------------------------------------------------------------- errors
def _error(status: int, detail: str, errors: list[dict[str, Any]] | None = None) -> JSONResponse:
    body: dict[str, Any] = {"detail": detail}
    if errors is not None:
        body["errors"] = errors
    return JSONResponse(_api.jsonable(body), status_code=status)


_UNION_TAGS = ("float", "int", "str", "bool", "list", "dict", "tagged-union")


def _field(loc: tuple[Any, ...]) -> str:
    parts = [str(p) for p in loc if p not in ("body", "query", "path")]
    # drop the union members pydantic names in the location (float, str, a model's name,
    # function-after[...]): the fields are lower case
    parts = [
        p
        for p in parts
        if not (
            p in _UNION_TAGS
            or "[" in p
            or p[:1].isupper()
            or p.startswith(("function-", "constrained-"))
        )
    ]
    text = ""
    for p in parts:
        text += f"[{p}]" if p.isdigit() else (f".{p}" if text else p)
    return text or "body"


def _validation_errors(exc: RequestValidationError) -> list[dict[str, Any]]:
    """One entry per field: the field, the value given and what is allowed."""
    by_field: dict[str, list[dict[str, Any]]] = {}
    for e in exc.errors():
        by_field.setdefault(_field(tuple(e.get("loc", ()))), []).append(e)
    # a value of a union (a string or a table) that failed inside the table: report the
    # table's errors, not that it is not a string either
    for name in list(by_field):
        deeper = any(other.startswith(name + ".") for other in by_field if other != name)
        if deeper and all(str(e.get("type", "")).endswith("_type") for e in by_field[name]):
            del by_field[name]
    out = []
    for name, errs in by_field.items():
        # in a union (a number or a string with its unit) the range error says the most
        best = [e for e in errs if not str(e.get("type", "")).endswith("_type")] or errs
        e = best[0]
        msg = str(e.get("msg", "invalid"))
        if len(best) > 1 and all(str(x.get("type", "")).endswith("_type") for x in best):
            msg = "wrong type: " + "; ".join(str(x.get("msg")) for x in best[:3])
        if e.get("type") == "json_invalid":
            name = "body"
            reason = (e.get("ctx") or {}).get("error", "")
            text = f"the body is not valid JSON ({reason})" if reason else "the body is not JSON"
        elif e.get("type") == "missing":
            text = f"{name} is required"
        elif e.get("type") == "extra_forbidden":
            text = f"{name} is not a known key"
        else:
            text = f"{name} = {e.get('input')!r}: {msg}"
        entry: dict[str, Any] = {"field": name, "message": text}
        if e.get("type") not in ("missing", "json_invalid"):
            entry["value"] = e.get("input")
        if e.get("ctx"):
            entry["allowed"] = {k: str(v) for k, v in e["ctx"].items()}
        out.append(entry)
    return out


def _refused(request: Request) -> JSONResponse | None:
    """The 401 of a request to ``/api`` without the token (or None): a body FastAPI cannot
    read or validate is refused before the route's token check would run."""
    check = getattr(request.app.state, "auth", None)
    if check is None or not request.url.path.startswith("/api"):
        return None
    try:
        check(request)
    except StarletteHTTPException as exc:
        response = _error(exc.status_code, str(exc.detail))
        response.headers.update(exc.headers or {})
        return response
    return None


def _install_handlers(app: FastAPI) -> None:
    @app.exception_handler(RequestValidationError)
    async def _invalid(request: Request, exc: RequestValidationError) -> JSONResponse:
        if (refused := _refused(request)) is not None:
            return refused
        errors = _validation_errors(exc)
        return _error(422, "; ".join(e["message"] for e in errors), errors)

    @app.exception_handler(NotFound)
    async def _not_found(_request: Request, exc: NotFound) -> JSONResponse:
        return _error(404, str(exc))

    @app.exception_handler(UnknownModelError)
    async def _unknown(request: Request, exc: UnknownModelError) -> JSONResponse:
        # an unknown id in the path is a missing resource; in a body, a bad value
        return _error(404 if request.method in ("GET", "DELETE") else 422, str(exc))

    @app.exception_handler(TooMany)
    async def _too_many(_request: Request, exc: TooMany) -> JSONResponse:
        return _error(429, str(exc))

    @app.exception_handler(TerramechError)
    async def _library(_request: Request, exc: TerramechError) -> JSONResponse:
        return _error(422, str(exc))

    @app.exception_handler(StarletteHTTPException)
    async def _http(request: Request, exc: StarletteHTTPException) -> Any:
        # FastAPI answers a JSON body it cannot decode (not UTF-8) with a bare 400 "There was
        # an error parsing the body"; like any other body that is not JSON, it is a 422
        if exc.status_code == 400 and (refused := _refused(request)) is not None:
            return refused
        if exc.status_code == 400 and isinstance(exc.__cause__, UnicodeDecodeError):
            text = f"the body is not valid JSON (not UTF-8 text: {exc.__cause__.reason})"
            return _error(422, text, [{"field": "body", "message": text}])
        return await http_exception_handler(request, exc)


class CatchAll:
    """ASGI middleware: an exception nothing else handled becomes a JSON 500 with no
    traceback in it (the traceback goes to the server's log)."""

    def __init__(self, app: Any) -> None:
        self.app = app

    async def __call__(self, scope: Any, receive: Any, send: Any) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        started = False

        async def watch(msg: Any) -> None:
            nonlocal started
            if msg["type"] == "http.response.start":
                started = True
            await send(msg)

        try:
            await self.app(scope, receive, watch)
        except Exception:  # the point: nothing leaks
            log.exception("internal error on %s %s", scope.get("method"), scope.get("path"))
            if not started:
                await _error(500, "internal error (logged by the server)")(scope, receive, send)


# ----------------------------------------------------------------------------- body size
class BodyLimit:
    """ASGI middleware: a request body larger than ``max_bytes`` gets 413 (by its
    Content-Length, or counted as it arrives)."""

    def __init__(self, app: Any, max_bytes: int) -> None:
        self.app = app
        self.max_bytes = max_bytes

    async def __call__(self, scope: Any, receive: Any, send: Any) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        message = (
            f"request body too large: more than {self.max_bytes:,} bytes "
            f"(max_body_bytes = {self.max_bytes:,})"
        )
        for name, value in scope.get("headers", []):
            if name == b"content-length":
                try:
                    size = int(value)
                except ValueError:
                    size = -1
                if size > self.max_bytes or size < 0:
                    await _error(413, message)(scope, receive, send)
                    return
        # read the body first (at most max_bytes of it), then hand it to the app whole:
        # a body sent in chunks without a Content-Length is refused as soon as it is too long
        chunks: list[bytes] = []
        seen = 0
        more = True
        while more:
            msg = await receive()
            if msg["type"] != "http.request":  # the client went away
                return
            body = msg.get("body", b"")
            seen += len(body)
            if seen > self.max_bytes:
                await _error(413, message)(scope, receive, send)
                return
            chunks.append(body)
            more = bool(msg.get("more_body", False))
        whole = b"".join(chunks)
        sent = False

        async def replay() -> Any:
            nonlocal sent
            if not sent:
                sent = True
                return {"type": "http.request", "body": whole, "more_body": False}
            return await receive()

        await self.app(scope, replay, send)


# ----------------------------------------------------------------------------- auth
def _is_loopback(host: str | None) -> bool:
    if host is None:
        return False
    if host in _LOOPBACK_NAMES:
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def _query_names(route: Any) -> set[str]:
    """The query parameters a route declares: its own and its dependencies'."""
    found: set[str] = set()
    todo = [getattr(route, "dependant", None)]
    while todo:
        dep = todo.pop()
        if dep is not None:
            found.update(p.alias for p in dep.query_params)
            todo.extend(dep.dependencies)
    return found


def _known_query(request: Request) -> None:
    """Refuse a query parameter the route does not take (422): a misspelt one (``?copyfrom=``,
    ``?limt=``) would otherwise be ignored and the answer look as if it had been applied."""
    route = request.scope.get("route")
    if route is None or not request.query_params:
        return
    allowed = _query_names(route)
    given = list(request.query_params.keys())
    if not allowed:
        raise ParameterError(
            f"unknown query parameter {given[0]!r}: {request.method} {route.path} takes none"
        )
    reject_unknown("query parameter", given, allowed)


def _auth(token: str | None, no_auth: bool) -> Callable[[Request], None]:
    def check(request: Request) -> None:
        if token is not None:
            header = request.headers.get("authorization", "")
            scheme, _, given = header.partition(" ")
            if scheme.lower() != "bearer" or not hmac.compare_digest(
                given.strip().encode(), token.encode()
            ):
                raise HTTPException(
                    401,
                    "missing or wrong token: send 'Authorization: Bearer <token>'",
                    headers={"WWW-Authenticate": "Bearer"},
                )
            return
        if no_auth:
            return
        client = request.client.host if request.client else None
        if not _is_loopback(client):
            raise HTTPException(
                401,
                "this server has no token and answers this machine only; start it with "
                "--token (or --no-auth) to serve other machines",
                headers={"WWW-Authenticate": "Bearer"},
            )

    return check


def _client(request: Request) -> str:
    return request.client.host if request.client else "unknown"


# ----------------------------------------------------------------------------- records
_RECORD_BODIES: dict[str, type[BaseModel]] = {
    "soils": _api.SoilBody,
    "tyres": _api.TyreBody,
    "tractors": _api.TractorBody,
    "robots": _api.RobotBody,
    "measurements": _api.MeasurementSet,
}


def _check_record(kind: str, data: dict[str, Any], limits: Limits, store: Store) -> str:
    """Build the library object of a record (so only valid records are saved); its name."""
    refuse_paths(data, kind[:-1])
    if kind == "soils":
        obj: Any = soil_from_dict(data, section="soil")
        return str(obj.name or obj.id or "")
    if kind == "tyres":
        obj = tyre_from_dict(data, section="tyre")
        return str(data.get("name") or obj.name or data.get("id") or data.get("size") or "")
    if kind == "tractors":
        build_tractor(store, data, None, "tractor")  # tyres: catalogue ids or "user:<id>"
        return str(data.get("name") or data.get("id") or "")
    if kind == "robots":
        from terramech.cli._robot import robot_case_from_dict

        case = robot_case_from_dict(data, where="robot")
        return str(data.get("title") or case.robot.name or "")
    n = max((len(v) for v in data["columns"].values()), default=0)
    limits.check("max_measurement_rows", n, "measurement rows")
    measurements_from_record(data, data.get("name") or "measurement set")
    return str(data.get("name") or "")


def _record_routes(router: APIRouter, kind: str, store: Store, limits: Limits) -> None:
    body_model = _RECORD_BODIES[kind]
    noun = kind[:-1]
    copyable = kind in ("soils", "tyres", "tractors")

    def create(
        body: body_model | None = Body(None),  # type: ignore[valid-type]
        copy_from: str | None = Query(
            None, description=f"a catalogue {noun} id to copy into the library"
        )
        if copyable
        else None,
    ) -> JSONResponse:
        if copy_from is not None:
            if body is not None:
                raise ParameterError(f"give a {noun} in the body or copy_from, not both")
            data = _api.copy_of_catalogue(kind, copy_from)
        elif body is None:
            raise ParameterError(f"the body must hold the {noun}'s fields (or use copy_from)")
        else:
            data = body.model_dump(exclude_none=True)
        name = _check_record(kind, data, limits, store)
        rid = store.add(kind, name, _api.jsonable(data))
        return JSONResponse(
            {"id": rid}, status_code=201, headers={"Location": f"/api/{kind}/{rid}"}
        )

    def list_records() -> list[dict[str, Any]]:
        return [r.to_dict() for r in store.list_records(kind)]

    def get_record(rid: str) -> dict[str, Any]:
        rec = store.get(kind, rid)
        if rec is None:
            raise NotFound(f"no saved {noun} with id {rid!r}")
        return rec.to_dict()

    def put_record(rid: str, body: body_model) -> dict[str, Any]:  # type: ignore[valid-type]
        data = body.model_dump(exclude_none=True)  # type: ignore[attr-defined]
        name = _check_record(kind, data, limits, store)
        if not store.update(kind, rid, name, _api.jsonable(data)):
            raise NotFound(f"no saved {noun} with id {rid!r}")
        return {"id": rid}

    def delete_record(rid: str) -> dict[str, Any]:
        if not store.delete(kind, rid):
            raise NotFound(f"no saved {noun} with id {rid!r}")
        return {"id": rid, "deleted": True}

    tag: list[Any] = [kind]
    router.add_api_route(
        f"/{kind}",
        create,
        methods=["POST"],
        status_code=201,
        tags=tag,
        summary=f"Save a {noun}" + (" (or copy one from the catalogue)" if copyable else ""),
        responses={201: {"description": "saved; the body is {'id': ...}"}},
    )
    router.add_api_route(
        f"/{kind}", list_records, methods=["GET"], tags=tag, summary=f"Every saved {noun}"
    )
    router.add_api_route(
        f"/{kind}/{{rid}}", get_record, methods=["GET"], tags=tag, summary=f"One saved {noun}"
    )
    router.add_api_route(
        f"/{kind}/{{rid}}", put_record, methods=["PUT"], tags=tag, summary=f"Replace a saved {noun}"
    )
    router.add_api_route(
        f"/{kind}/{{rid}}",
        delete_record,
        methods=["DELETE"],
        tags=tag,
        summary=f"Delete a saved {noun}",
    )


# ----------------------------------------------------------------------------- factory
def create_app(
    db_url: str | None = None,
    token: str | None = None,
    no_auth: bool = False,
    limits: Limits | None = None,
) -> FastAPI:
    """The terramech web application (the JSON API under ``/api``, ``/healthz``).

    Parameters
    ----------
    db_url : str, optional
        SQLAlchemy URL of the store (default: ``terramech.db`` in the user's data directory).
    token : str, optional
        Every ``/api`` route then needs ``Authorization: Bearer <token>`` (401 otherwise).
    no_auth : bool
        Without a token, answer every client. Without a token and without ``no_auth`` only
        clients on this machine (loopback addresses) are answered; others get 401.
    limits : Limits, optional
        What one request may ask (default :class:`~terramech.web.Limits`).
    """
    if token is not None and not token.strip():
        raise ParameterError("token must not be empty")
    if token is not None and no_auth:
        raise ParameterError("give a token or no_auth, not both")
    limits = Limits() if limits is None else limits
    store = Store(db_url)
    store.interrupt_active_jobs()
    runner = JobRunner(store, workers=limits.job_workers)

    @asynccontextmanager
    async def lifespan(_app: FastAPI) -> Any:
        yield
        runner.shutdown()
        store.close()

    app = FastAPI(
        title="terramech",
        version=__version__,
        summary="Off-road wheel, tyre and vehicle performance on deformable soil",
        description=(
            "The terramech JSON API: predictions of every registered model, the catalogue, "
            "the user's own soils, tyres, tractors, robots and measurement sets, tractor and "
            "robot budgets, soil identification, calibration, and long work as jobs whose "
            "results are saved as runs. Quantities are numbers in SI units (degrees for "
            "angles) or strings with their unit ('4kN'); each field's description gives its "
            "unit and allowed range."
        ),
        lifespan=lifespan,
        # FastAPI's /docs and /redoc pages load their scripts from a CDN; the server makes
        # no page that needs the internet (the OpenAPI document is at /openapi.json)
        docs_url=None,
        redoc_url=None,
    )
    app.state.store = store
    app.state.runner = runner
    app.state.limits = limits
    app.add_middleware(CatchAll)
    app.add_middleware(BodyLimit, max_bytes=limits.max_body_bytes)
    _install_handlers(app)
    document_errors(app)  # the error responses in /openapi.json (terramech.web._openapi)

    # /healthz pings the database on threads of its own: a sync route waits for one of the
    # 40 worker threads the API's requests share, so under load it would queue behind them
    health_threads = anyio.CapacityLimiter(2)

    @app.get("/healthz", tags=["server"], summary="Whether the server and its database answer")
    async def healthz() -> JSONResponse:
        ok = await anyio.to_thread.run_sync(store.ping, limiter=health_threads)
        return JSONResponse(
            {"status": "ok" if ok else "database unavailable", "version": __version__},
            status_code=200 if ok else 503,
        )

    # FastAPI reads the body before the route's dependencies run: the handlers of body
    # errors check the token first too (terramech.web._app._refused)
    app.state.auth = _auth(token, no_auth)
    api = APIRouter(prefix="/api", dependencies=[Depends(app.state.auth), Depends(_known_query)])

    @api.get("/models", tags=["models"], summary="The registered models")
    def list_models() -> list[dict[str, Any]]:
        from terramech.cli._app import _model_json

        return [_api.jsonable(_model_json(m)) for m in models()]

    @api.get("/catalogue/{kind}", tags=["catalogue"], summary="Every entry of a catalogue")
    def catalogue_list(kind: str) -> list[dict[str, Any]]:
        if kind not in CATALOGUE_KINDS:
            raise NotFound(f"no catalogue {kind!r} (catalogues: {', '.join(CATALOGUE_KINDS)})")
        return [_api.catalogue_entry(kind, i) for i in _api.catalogue_ids(kind)]

    @api.get("/catalogue/{kind}/{cid}", tags=["catalogue"], summary="One catalogue entry")
    def catalogue_one(kind: str, cid: str) -> dict[str, Any]:
        if kind not in CATALOGUE_KINDS:
            raise NotFound(f"no catalogue {kind!r} (catalogues: {', '.join(CATALOGUE_KINDS)})")
        return _api.catalogue_entry(kind, cid)

    @api.post(
        "/measurements/csv",
        tags=["measurements"],
        status_code=201,
        summary="Save a measurement set from a CSV body",
        openapi_extra={
            "requestBody": {
                "required": True,
                "description": "the CSV of a measurement file (docs/measurements.md): "
                "'#' comment lines, a header 'name [unit],...' (slip [%], net_traction [kN], "
                "sinkage [mm], rear_slip [-], drawbar_force [kN], ...), one line per point",
                "content": {"text/csv": {"schema": {"type": "string"}}},
            }
        },
        responses={201: {"description": "saved; {'id', 'columns', 'rows'}"}},
    )
    async def measurements_csv(
        request: Request,
        name: str = Query("", description="a readable name"),
        source: str = Query("", description="where the data came from"),
        notes: str = Query("", description="anything a user should know"),
        require: list[str] = Query(
            [], description="columns the data must have (e.g. slip; rear_slip, drawbar_force)"
        ),
    ) -> JSONResponse:
        """The CSV is read by ``terramech.analysis.read_measured_text`` (the reader of
        ``--measured`` files): units in brackets are converted to SI and checked; the set is
        saved with SI values."""
        from terramech.analysis.measurements import read_measured_text

        ctype = request.headers.get("content-type", "").split(";")[0].strip().lower()
        if ctype not in ("text/csv", "text/plain", "application/csv"):
            raise ParameterError(
                f"content-type must be text/csv for a CSV upload, got {ctype or 'none'!r} "
                "(a JSON measurement set goes to POST /api/measurements)"
            )
        try:
            text = (await request.body()).decode("utf-8")
        except UnicodeDecodeError as exc:
            raise ParameterError(f"the CSV is not UTF-8 text ({exc.reason})") from None
        n_lines = text.count("\n")
        limits.check("max_measurement_rows", max(0, n_lines - 1), "measurement rows")
        meas = read_measured_text(text, source=name or "uploaded CSV", require=require)
        data = {
            "name": name,
            "source": source,
            "notes": "\n".join([notes, *meas.comments]).strip(),
            "columns": meas.to_dict()["data"],
            "units": {},
        }
        rid = store.add("measurements", name, _api.jsonable(data))
        return JSONResponse(
            {"id": rid, "columns": list(meas.names), "rows": len(meas)},
            status_code=201,
            headers={"Location": f"/api/measurements/{rid}"},
        )

    for kind in KINDS:
        _record_routes(api, kind, store, limits)

    def _saved(kind: str, inputs: BaseModel, result: Any, save: bool) -> JSONResponse:
        name = getattr(inputs, "run_name", None)
        if name is not None and not save:
            raise ParameterError(
                f"run_name ({name!r}) names the run that is saved: give it with save: true"
            )
        content = _api.jsonable(result)
        headers = {}
        if save:
            rid = store.add_run(
                kind,
                _api.jsonable(inputs.model_dump(exclude_none=True, exclude={"run_name"})),
                content,
                version=__version__,
                name=name,
            )
            headers = {"X-Run-Id": rid, "Location": f"/api/runs/{rid}"}
        return JSONResponse(content, headers=headers)

    @api.post("/curve", tags=["predictions"], summary="One model's traction curve")
    def curve(req: _api.CurveRequest) -> JSONResponse:
        """``TractionCurve.to_dict()`` (with ``measurement_id``: ``{"curve", "measured"}``)."""
        return _saved("curve", req, _api.curve(store, req, limits), req.save)

    @api.post("/compare", tags=["predictions"], summary="Several models side by side")
    def compare(req: _api.CompareRequest) -> JSONResponse:
        """``{"models": {name: TractionCurve.to_dict()}, "skipped": {name: reason}}``."""
        return _saved("compare", req, _api.compare(store, req, limits), req.save)

    @api.post("/tractor/sweep", tags=["tractor"], summary="ASABE D497 drawbar sweep")
    def tractor_sweep(req: _api.TractorSweepRequest) -> JSONResponse:
        return JSONResponse(_api.jsonable(_api.tractor_sweep(store, req, limits)))

    @api.post("/tractor/ballast", tags=["tractor"], summary="Ballast and inflation advice")
    def tractor_ballast(req: _api.BallastRequest) -> JSONResponse:
        """``BallastAdvice.to_dict()``; with ``save``, saved as a run (X-Run-Id header)."""
        return _saved("ballast", req, _api.tractor_ballast(store, req, limits), req.save)

    @api.post("/robot/budget", tags=["robot"], summary="A robot's resistance and power budget")
    def robot_budget(req: _api.RobotBudgetRequest) -> JSONResponse:
        """``{"robot", "title", "budget"}`` and, for a case with a ``[sweep]``, ``"sweep"``
        (the wheel design sweep: best, steepest and the grid)."""
        return _saved("robot", req, _api.robot_budget(store, req, limits), req.save)

    @api.post("/identify", tags=["analysis"], summary="Soil parameters from soil tests")
    def identify(req: _api.IdentifyRequest) -> JSONResponse:
        return JSONResponse(_api.jsonable(_api.identify(store, req, limits)))

    @api.post("/calibrate", tags=["analysis"], summary="Calibrate a model to measurements")
    def calibrate(req: _api.CalibrateRequest) -> JSONResponse:
        return JSONResponse(_api.jsonable(_api.calibrate(store, req, limits)))

    @api.post("/jobs", tags=["jobs"], status_code=202, summary="Start long work as a job")
    def submit_job(
        request: Request,
        req: _api.JobRequest = Body(...),
    ) -> JSONResponse:
        client = _client(request)
        active = store.active_jobs(client)
        if active >= limits.max_jobs_per_client:
            raise TooMany(
                f"{active} job(s) of this client are queued or running; at most "
                f"{limits.max_jobs_per_client} (max_jobs_per_client): wait or cancel one"
            )
        prepared, total = _api.prepare_job(store, req, limits)
        if req.kind == "simulate":
            work = simulation_work(prepared, req)
        elif req.kind == "sweep":
            work = _api.sweep_work(prepared)
        else:
            work = _api.uncertainty_work(prepared, req)
        inputs = _api.jsonable(req.model_dump(exclude_none=True, exclude={"run_name"}))

        def run(_inputs: dict[str, Any], progress: Any) -> Any:
            return _api.jsonable(work(_inputs, progress))

        jid = runner.submit(req.kind, inputs, client, run, name=req.run_name)
        store.update_job(jid, only_active=True, total=total)
        return JSONResponse(
            {"id": jid, "status": "queued"},
            status_code=202,
            headers={"Location": f"/api/jobs/{jid}"},
        )

    @api.get("/jobs", tags=["jobs"], summary="Every job, newest first")
    def list_jobs() -> list[dict[str, Any]]:
        return [j.to_dict() for j in store.list_jobs()]

    @api.get("/jobs/{jid}", tags=["jobs"], summary="A job's status and progress")
    def get_job(jid: str) -> dict[str, Any]:
        job = store.get_job(jid)
        if job is None:
            raise NotFound(f"no job with id {jid!r}")
        return job.to_dict()

    @api.delete("/jobs/{jid}", tags=["jobs"], summary="Cancel a job")
    def cancel_job(jid: str) -> dict[str, Any]:
        job = store.get_job(jid)
        if job is None:
            raise NotFound(f"no job with id {jid!r}")
        cancelled = runner.cancel(jid)
        job = store.get_job(jid)
        assert job is not None
        return {**job.to_dict(), "cancelled": cancelled}

    runs_routes(api, store, limits)  # GET /runs (search, pages), GET/PATCH/DELETE /runs/{id}

    app.include_router(api)
    mount_ui(app)  # the browser pages at / (terramech.web._ui)
    _ = catalogue  # the catalogue module backs /api/catalogue through _api
    return app
