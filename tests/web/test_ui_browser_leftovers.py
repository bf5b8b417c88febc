"""Browser tests of ballast runs (save, reopen here and from Results, the CSV of the advice's
tables) and of the rigid-surface pickers of the Robot and Curve pages, in Debian's Chromium
driven by Playwright against a real ``terramech serve`` (the fixtures of test_ui_browser.py).
Screenshots are kept as test artefacts."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import test_ui_browser as ui
from test_ui_browser import Watched, _open, _plotted, _shot

pytestmark = pytest.mark.slow

server, browser, page = ui.server, ui.browser, ui.page


def _wait_status(p: Any, text: str) -> None:
    p.wait_for_function(f"document.querySelector('#status').textContent.includes({text!r})")


def _api(p: Any, method: str, url: str, body: Any = None) -> Any:
    return p.evaluate(
        "async ([m, u, b]) => { const r = await fetch(u, {method: m, headers: "
        "{'Content-Type': 'application/json'}, body: b === null ? undefined : JSON.stringify(b)});"
        " return {status: r.status, run: r.headers.get('X-Run-Id'), data: await r.json()}; }",
        [method, url, body],
    )


def _sections(text: str) -> dict[str, list[list[str]]]:
    """The CSV's tables: '# title' -> [header, rows...] (no quoted commas in these)."""
    out: dict[str, list[list[str]]] = {}
    name = ""
    for line in text.splitlines():
        if line.startswith("# "):
            name = line[2:]
            out[name] = []
        elif line:
            out[name].append(line.split(","))
    return out


def test_ballast_saved_as_a_run_csv_and_reopened(
    page: Watched, server: str, tmp_path: Path, artefact_dir: Any
) -> None:
    p = page.page
    _open(p, server + "/ballast")
    p.locator("#tractor-select option[value='mf5290-bias']").wait_for(state="attached")
    p.select_option("#tractor-select", "mf5290-bias")
    p.fill("[name=drawbar]", "22kN")
    p.fill("[name=cone_index]", "600kPa")
    p.check("#save-check")
    p.fill("#run-name", "MF 5290 on the wet headland")
    p.click("#run-ballast")
    _wait_status(p, "Saved as run")
    rid = p.locator("#status").inner_text().split("Saved as run ")[1].split(".")[0]
    verdict = p.locator("#verdict").inner_text()
    run = _api(p, "GET", f"/api/runs/{rid}")
    assert run["status"] == 200 and run["data"]["kind"] == "ballast"
    assert run["data"]["inputs"]["drawbar"] == "22kN"
    advice = run["data"]["result"]
    assert advice["verdict"] == verdict
    # the saved runs list it, by the name given
    assert run["data"]["name"] == "MF 5290 on the wet headland"
    row = p.locator("#runs tbody tr", has_text="mf5290-bias")
    assert row.count() == 1 and "22kN" in row.inner_text()
    assert "MF 5290 on the wet headland" in row.inner_text()
    # the CSV: the tables shown, each with its units, the values the API saved
    with p.expect_download() as d:
        p.click("#download-csv")
    tables = _sections(Path(d.value.path()).read_text())
    assert (
        list(tables)
        == ["summary", "ballast placements", "pressure settings", "tyre sets"][: len(tables)]
    )
    head, *rows = tables["summary"]
    assert head[:2] == ["drawbar_force [N]", "slip_now [-]"]
    assert float(rows[0][0]) == advice["drawbar_force"] == 22000.0
    head, *rows = tables["ballast placements"]
    assert head[1] == "ballast [kg]" and len(rows) == len(advice["options"])
    assert len(rows) == p.locator("#options tbody tr").count()
    assert [r[0] for r in rows] == [o["placement"] for o in advice["options"]]
    head, *rows = tables["pressure settings"]
    assert head[1] == "front [Pa]" and len(rows) == len(advice["pressures"])
    assert float(rows[0][1]) == advice["pressures"][0]["front"]
    _shot(page, tmp_path, artefact_dir, "ballast-saved")
    # edit the form, then open the run: its inputs and advice come back
    p.fill("[name=drawbar]", "5kN")
    p.reload()
    p.locator("body[data-ready]").wait_for(state="attached")
    p.fill("[name=drawbar]", "5kN")
    p.locator("#runs tbody tr", has_text="mf5290-bias").locator("button", has_text="Open").click()
    _wait_status(p, "Opened run")
    assert p.input_value("[name=drawbar]") == "22kN"
    assert p.input_value("[name=cone_index]") == "600kPa"
    assert p.locator("#verdict").inner_text() == verdict
    assert _plotted(p) == 2
    # from the Results sheet: Open takes it to the Ballast page
    _open(p, server + "/results")
    p.locator("#runs tbody tr", has_text="ballast").first.locator("button", has_text="Open").click()
    p.wait_for_url(f"**/ballast?run={rid}")
    p.locator("body[data-ready]").wait_for(state="attached")
    _wait_status(p, f"Opened run {rid}")
    assert p.locator("#verdict").inner_text() == verdict
    # past 20 ballast runs the page lists the newest 20 and says where the others are
    for i in range(20):
        body = {"tractor_id": "mf5290-bias", "drawbar": f"{10 + i}kN", "cone_index": "600kPa",
                "tyre_sets": False, "save": True}  # fmt: skip
        assert _api(p, "POST", "/api/tractor/ballast", body)["status"] == 200
    _open(p, server + "/ballast")
    p.locator("#runs p.hint", has_text="The newest 20 of 21 saved ballast runs").wait_for()
    assert p.locator("#runs tbody tr").count() == 20
    assert "MF 5290 on the wet headland" not in p.locator("#runs").inner_text()  # the oldest
    _shot(page, tmp_path, artefact_dir, "ballast-runs-newest-20")
    page.clean()


def test_rigid_surfaces_on_the_robot_and_curve_pages(
    page: Watched, server: str, tmp_path: Path, artefact_dir: Any
) -> None:
    p = page.page
    _open(p, server + "/robot")
    opt = p.locator("#terrain-select option[value='surface:wong-asphalt-concrete-dry']")
    opt.wait_for(state="attached")
    assert "Asphalt and concrete, dry" in opt.inner_text()
    assert (
        p.locator("#terrain-select optgroup[label='Catalogue rigid surfaces'] option").count() == 8
    )
    p.select_option("#terrain-select", "surface:wong-asphalt-concrete-dry")
    p.uncheck("#sweep-check")
    p.click("#run-budget")
    _wait_status(p, "Computed the budget")
    shown = p.locator("#budget").inner_text()
    assert "rigid_on_rigid" in shown  # a rigid wheel on a rigid surface
    # the case sent names the surface, and the API gives the same budget for it
    with p.expect_download() as d:
        p.click("#download-json")
    sent = json.loads(Path(d.value.path()).read_text())
    assert sent["inputs"]["terrain"] == {"surface": "wong-asphalt-concrete-dry"}
    api = _api(p, "POST", "/api/robot/budget", {"robot": sent["inputs"]})
    assert api["status"] == 200 and api["data"]["budget"] == sent["result"]["budget"]
    assert api["data"]["budget"]["model"] == "rigid_on_rigid"
    # a robot run saved through the API (of a saved robot) opens from the Results sheet
    rid = _api(p, "POST", "/api/robots", {**sent["inputs"], "title": "Rover on asphalt"})
    saved = _api(p, "POST", "/api/robot/budget", {"robot_id": rid["data"]["id"], "save": True})
    run = saved["run"]
    assert run
    _open(p, server + "/results")
    p.locator("#runs tbody tr", has_text="robot").first.locator("button", has_text="Open").click()
    p.wait_for_url(f"**/robot?run={run}")
    _wait_status(p, f"Opened run {run}")
    assert "Rover on asphalt" in p.locator("#budget-title").inner_text()
    assert p.input_value("#terrain-select") == "surface:wong-asphalt-concrete-dry"
    _shot(page, tmp_path, artefact_dir, "robot-rigid-surface")
    # the Curve page: a rigid wheel on gravel with rigid_on_rigid
    _open(p, server + "/curve")
    p.locator("#model-select option[value='rigid_on_rigid']").wait_for(state="attached")
    p.select_option("#model-select", "rigid_on_rigid")
    p.locator("#soil-select option[value='wong-gravel']").wait_for(state="attached")
    p.select_option("#soil-select", "wong-gravel")
    p.select_option("#gear-select", "")
    p.fill("[name=load]", "4000")
    p.fill("[name=slip_from]", "0")
    p.fill("[name=slip_to]", "0.5")
    p.fill("[name=slip_step]", "0.1")
    p.click("#run-curve")
    assert _plotted(p) >= 1
    body = {
        "model": "rigid_on_rigid",
        "soil_id": "wong-gravel",
        "gear": {"kind": "rigid_wheel", "radius": float(p.input_value("[name=radius]")),
                 "width": float(p.input_value("[name=width]"))},
        "load": 4000,
        "slip": "0:0.5:0.1",
    }  # fmt: skip
    api = _api(p, "POST", "/api/curve", body)
    assert api["status"] == 200
    y = p.evaluate("document.querySelector('#plot').data[0].y")
    want = np.ravel(api["data"]["data"]["net_traction"])
    assert np.asarray(y, dtype=float) == pytest.approx(want, rel=1e-12)
    _shot(page, tmp_path, artefact_dir, "curve-rigid-surface")
    page.clean()
