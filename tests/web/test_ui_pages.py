"""The browser pages without a browser: each answers 200 with its heading and navigation,
loads only this server's files, and Plotly.js comes from the installed plotly package."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("jinja2", reason="the browser pages need pip install 'terramech[web]'")
plotly = pytest.importorskip("plotly", reason="the browser pages need pip install 'terramech[web]'")

PAGES = {
    "/": "terramech",
    "/soils": "Soils",
    "/tractor": "Tractor",
    "/tyres": "Tyres",
    "/prediction": "Prediction",
    "/results": "Results",
    "/graphs": "Graphs",
    "/test": "Test",
    "/curve": "Curve",
    "/robot": "Robot",
    "/ballast": "Ballast",
    "/jobs": "Jobs",
}


@pytest.mark.parametrize("path", list(PAGES))
def test_page_answers_with_its_heading_and_the_sheets(client: Any, path: str) -> None:
    r = client.get(path)
    assert r.status_code == 200
    assert r.headers["content-type"].startswith("text/html")
    assert re.search(rf"<h1>{PAGES[path]}\b", r.text)
    for sheet in ("Soils", "Tractor", "Tyres", "Prediction", "Results", "Graphs", "Test"):
        assert f">{sheet}</a>" in r.text
    # every script and stylesheet is this server's own (no CDN)
    for src in re.findall(r'(?:src|href)="([^"]+)"', r.text):
        assert not re.match(r"(https?:)?//", src), src


def test_plotly_served_from_the_installed_package(client: Any) -> None:
    r = client.get("/ui/plotly.min.js")
    assert r.status_code == 200
    assert r.headers["content-type"].startswith("text/javascript")
    bundled = Path(plotly.__file__).parent / "package_data" / "plotly.min.js"
    assert r.content == bundled.read_bytes()
    # the pages that plot load it; the others do not
    assert '<script src="/ui/plotly.min.js">' in client.get("/curve").text
    assert "plotly.min.js" not in client.get("/soils").text


def test_static_files_and_a_missing_one(client: Any) -> None:
    assert client.get("/ui/static/app.js").status_code == 200
    assert client.get("/ui/static/app.css").status_code == 200
    assert client.get("/ui/static/nothing.js").status_code == 404
    assert client.get("/ui/static/../_ui.py").status_code == 404


def test_robot_page_holds_the_example_case(client: Any) -> None:
    text = client.get("/robot").text
    assert "ding2015-lunar-soil" in text


def test_pages_need_no_token_but_the_api_does(tmp_path: Path) -> None:
    from _web_helpers import make_client

    with make_client(f"sqlite:///{tmp_path / 's.db'}", token="t0ken") as c:
        assert c.get("/soils").status_code == 200
        assert c.get("/api/soils").status_code == 401
        assert c.get("/api/soils", headers={"Authorization": "Bearer t0ken"}).status_code == 200


def test_pages_not_in_the_openapi_document(client: Any) -> None:
    paths = client.get("/openapi.json").json()["paths"]
    assert not [p for p in paths if not p.startswith(("/api", "/healthz"))]
