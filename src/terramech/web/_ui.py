"""The browser pages: the sheets of the tractor-study workbook, a curve page and a robot page.

Server-rendered Jinja2 pages with a little vanilla JavaScript (``ui/static/app.js``) that calls
the JSON API under ``/api``. Plotly.js is served from the installed ``plotly`` package, so no
page loads anything from another host.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from fastapi import APIRouter, HTTPException, Request
from fastapi.responses import FileResponse, HTMLResponse
from fastapi.staticfiles import StaticFiles

from terramech import __version__

_HERE = Path(__file__).parent / "ui"

#: (path, template, title, what the page is for); the navigation follows this order
PAGES: tuple[tuple[str, str, str, str], ...] = (
    ("/soils", "soils.html", "Soils", "characterise the terrain"),
    ("/tractor", "tractor.html", "Tractor", "weights and operating parameters"),
    ("/tyres", "tyres.html", "Tyres", "specify the wheels"),
    ("/prediction", "prediction.html", "Prediction", "run the drawbar performance"),
    ("/ballast", "ballast.html", "Ballast", "ballast and tyre pressures for a working pull"),
    ("/results", "results.html", "Results", "the computed data; edit and re-run"),
    ("/graphs", "graphs.html", "Graphs", "plot the variables of interest"),
    ("/test", "test.html", "Test", "measured data against the prediction"),
    ("/curve", "curve.html", "Curve", "one wheel or tyre, any model"),
    ("/robot", "robot.html", "Robot", "a robot's traction and power budget"),
    ("/compare", "compare.html", "Compare", "several models on one case"),
    ("/identify", "identify.html", "Identify", "soil parameters from your soil tests"),
    ("/calibrate", "calibrate.html", "Calibrate", "fit a model to your measurements"),
    ("/jobs", "jobs.html", "Jobs", "long work: sweeps, uncertainty, simulations"),
)


_PLOT_PAGES = (
    "graphs",
    "test",
    "curve",
    "robot",
    "ballast",
    "compare",
    "identify",
    "calibrate",
    "jobs",
)


def _robot_example() -> str:
    """The example robot case of the robot case file format, as JSON."""
    import json
    import tomllib

    from terramech import schema

    return json.dumps(tomllib.loads(schema._ROBOT_EXAMPLE), indent=2)


def _robot_sweep_fields() -> list[dict[str, str]]:
    """The axes of a robot sweep (``terramech.schema.ROBOT_SWEEP``) for the Jobs page's
    form: name, unit ("-" for a ratio) and meaning."""
    from terramech import schema

    return [
        {"name": f.name, "unit": f.shown_unit or f.unit or "-", "description": f.description}
        for f in schema.ROBOT_SWEEP.fields
        if f.kind == "axis"
    ]


def _plotly_js() -> Path:
    try:
        import plotly
    except ImportError as exc:  # pragma: no cover - exercised where the extra is missing
        raise RuntimeError(
            "the browser pages need Plotly.js from the plotly package: pip install 'terramech[web]'"
        ) from exc
    return Path(plotly.__file__).parent / "package_data" / "plotly.min.js"


def ui_router() -> APIRouter:
    """The router of the browser pages (``/`` and one path per sheet) and their files."""
    from fastapi.templating import Jinja2Templates

    templates = Jinja2Templates(directory=str(_HERE / "templates"))
    router = APIRouter(include_in_schema=False)
    nav = [{"path": p, "title": t, "what": w} for p, _, t, w in PAGES]

    def page(template: str, title: str, what: str) -> Any:
        name = template.removesuffix(".html")
        context: dict[str, Any] = {
            "nav": nav,
            "title": title,
            "what": what,
            "version": __version__,
            "page": name,
            "plots": name in _PLOT_PAGES,
        }
        if name in ("robot", "jobs"):
            context["robot_example"] = _robot_example()
        if name == "jobs":
            context["robot_sweep_fields"] = _robot_sweep_fields()

        def show(request: Request) -> HTMLResponse:
            limits = getattr(request.app.state, "limits", None)  # the Jobs page says them
            return templates.TemplateResponse(request, template, {**context, "limits": limits})

        return show

    router.add_api_route("/", page("index.html", "terramech", "the workbook"), methods=["GET"])
    for path, template, title, what in PAGES:
        router.add_api_route(path, page(template, title, what), methods=["GET"])

    @router.get("/ui/plotly.min.js")
    def plotly_js() -> FileResponse:
        path = _plotly_js()
        if not path.is_file():  # pragma: no cover - a broken plotly install
            raise HTTPException(404, "plotly.min.js is not in the installed plotly package")
        return FileResponse(path, media_type="text/javascript")

    return router


def mount_ui(app: Any) -> None:
    """Register the browser pages and their static files on ``app``."""
    try:
        import jinja2  # noqa: F401
    except ImportError as exc:  # pragma: no cover - exercised where the extra is missing
        raise ImportError(
            "the browser pages need Jinja2 and plotly: pip install 'terramech[web]'"
        ) from exc
    _plotly_js()
    app.include_router(ui_router())
    app.mount("/ui/static", StaticFiles(directory=str(_HERE / "static")), name="ui-static")
