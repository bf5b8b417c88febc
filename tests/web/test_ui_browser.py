"""The browser pages in a real headless Chromium (Debian's ``chromium``, driven by Playwright)
against a real ``terramech serve`` on a free loopback port with its SQLite file in a temporary
directory: each sheet loads; a soil copied from the catalogue is saved and found after a reload;
a curve prediction is plotted; a result edited on the Results sheet is re-run; the Tractor
sheet's tractor runs the drawbar sweep; a measured CSV uploaded on the Test sheet gets its
statistics; a 422 is shown next to its field; no page logs a console error or asks another
host for anything. Screenshots at a laptop (1366x768) and a tablet (768x1024) viewport are kept
as test artefacts.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import time
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from _web_helpers import free_port, robot_case

# a real Chromium and a real server: ~30-45 s a module, in the slow step of .ci/run
pytestmark = pytest.mark.slow

CHROMIUM = "/usr/bin/chromium"
if not Path(CHROMIUM).exists():
    pytest.skip(
        "the browser tests need Debian's Chromium: apt-get install chromium chromium-driver",
        allow_module_level=True,
    )
sync_api = pytest.importorskip(
    "playwright.sync_api", reason="the browser tests need pip install playwright"
)

SHEETS = {
    "/soils": "Soils",
    "/tractor": "Tractor",
    "/tyres": "Tyres",
    "/prediction": "Prediction",
    "/ballast": "Ballast",
    "/results": "Results",
    "/graphs": "Graphs",
    "/test": "Test",
    "/curve": "Curve",
    "/robot": "Robot",
    "/compare": "Compare",
    "/identify": "Identify",
    "/calibrate": "Calibrate",
    "/jobs": "Jobs",
}
LAPTOP = {"width": 1366, "height": 768}
TABLET = {"width": 768, "height": 1024}


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """``terramech serve`` in a subprocess on a free port; its URL."""
    tmp = tmp_path_factory.mktemp("ui")
    port = free_port()
    script = Path(sys.executable).with_name("terramech")
    cmd = [str(script)] if script.exists() else [sys.executable, "-m", "terramech.cli"]
    log = open(tmp / "server.log", "w")  # noqa: SIM115 - closed below
    env = {**os.environ, "TERRAMECH_TOKEN": ""}
    env.pop("TERRAMECH_TOKEN")
    proc = subprocess.Popen(
        [*cmd, "serve", "--port", str(port), "--db", f"sqlite:///{tmp / 'ui.db'}"],
        stdout=log,
        stderr=subprocess.STDOUT,
        env=env,
    )
    url = f"http://127.0.0.1:{port}"
    try:
        for _ in range(300):
            try:
                with urllib.request.urlopen(url + "/healthz", timeout=1) as r:
                    if r.status == 200:
                        break
            except OSError:
                if proc.poll() is not None:
                    break
                time.sleep(0.1)
        else:
            pytest.fail("terramech serve did not answer /healthz in 30 s")
        if proc.poll() is not None:
            pytest.fail("terramech serve exited: " + (tmp / "server.log").read_text())
        yield url
    finally:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
        log.close()


class Watched:
    """A page whose console errors, page errors and requests to other hosts are recorded."""

    def __init__(self, page: Any, base: str) -> None:
        self.page = page
        self.errors: list[str] = []
        self.foreign: list[str] = []

        def console(m: Any) -> None:
            if m.type == "error":
                self.errors.append(f"console {m.type}: {m.text}")

        page.on("console", console)
        page.on("pageerror", lambda e: self.errors.append(f"page error: {e}"))
        page.on(
            "request",
            lambda r: (
                None if r.url.startswith((base, "data:", "blob:")) else self.foreign.append(r.url)
            ),
        )

    def clean(self, refused: bool = False) -> None:
        """No console errors (with ``refused``: but the browser's own line for a 4xx answer
        the test asked for) and no request to another host."""
        errors = self.errors
        if refused:
            errors = [e for e in errors if not re.search(r"status of 4\d\d", e)]
        assert errors == [], errors
        assert self.foreign == [], self.foreign


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        yield b
        b.close()


@pytest.fixture
def page(browser: Any, server: str) -> Iterator[Watched]:
    context = browser.new_context(viewport=LAPTOP, accept_downloads=True)
    context.set_default_timeout(20_000)
    w = Watched(context.new_page(), server)
    yield w
    context.close()


def _shot(w: Watched, tmp_path: Path, artefact_dir: Any, name: str) -> Path:
    path = tmp_path / f"{name}.png"
    w.page.evaluate("window.scrollTo(0, 0)")  # the sticky header at the top of the shot
    w.page.screenshot(path=str(path), full_page=True)
    artefact_dir.keep(path)
    return path


def _open(p: Any, url: str) -> None:
    """Go to a page and wait until its script has loaded what it shows."""
    p.goto(url)
    p.locator("body[data-ready]").wait_for(state="attached")


def _status(w: Watched) -> str:
    return str(w.page.locator("#status").inner_text())


def _every_sheet(page: Watched, server: str, tmp_path: Path, artefact_dir: Any, size: str) -> None:
    p = page.page
    viewport = {"laptop": LAPTOP, "tablet": TABLET}[size]
    p.set_viewport_size(viewport)
    for path, title in {"/": "terramech", **SHEETS}.items():
        _open(p, server + path)
        assert p.locator("h1").inner_text().startswith(title)
        # nothing wider than the viewport (a tablet scrolls down, not sideways)
        width = p.evaluate("document.documentElement.scrollWidth")
        assert width <= viewport["width"], (path, size, width)
        _shot(page, tmp_path, artefact_dir, f"{size}-{(path.strip('/') or 'index')}")
    page.clean()


def test_every_sheet_loads_at_laptop_size(
    page: Watched, server: str, tmp_path: Path, artefact_dir: Any
) -> None:
    _every_sheet(page, server, tmp_path, artefact_dir, "laptop")


@pytest.mark.slow
def test_every_sheet_loads_at_tablet_size(
    page: Watched, server: str, tmp_path: Path, artefact_dir: Any
) -> None:
    _every_sheet(page, server, tmp_path, artefact_dir, "tablet")


def test_tablet_curve_page_fits_and_plots(
    page: Watched, server: str, tmp_path: Path, artefact_dir: Any
) -> None:
    """At 768x1024: no sideways scrolling, touch-sized buttons, and the plot fits the width."""
    p = page.page
    p.set_viewport_size(TABLET)
    _open(p, server + "/curve")
    p.locator("#model-select option[value='bekker']").wait_for(state="attached")
    p.select_option("#model-select", "bekker")
    p.select_option("#soil-select", "shibly2005-dry-sand")
    p.select_option("#gear-select", "")
    p.fill("[name=load]", "3kN, 4kN")  # two loads: a line each in every panel
    p.click("#run-curve")
    traces = _plotted(p)
    panels = p.evaluate("document.querySelectorAll('#y-select option:checked').length")
    assert panels >= 1 and traces == 2 * panels
    names = p.evaluate("document.querySelector('#plot').data.map(t => t.name)")
    assert any("3000 N" in n for n in names) and any("4000 N" in n for n in names)
    assert p.evaluate("document.documentElement.scrollWidth") <= TABLET["width"]
    heights = p.evaluate(
        "[...document.querySelectorAll('button')].filter(b => b.offsetParent)"
        ".map(b => b.getBoundingClientRect().height)"
    )
    assert min(heights) >= 44
    plot_width = p.evaluate("document.querySelector('#plot').getBoundingClientRect().width")
    assert 600 <= plot_width <= TABLET["width"]
    _shot(page, tmp_path, artefact_dir, "tablet-curve-plot")
    page.clean()


def test_soil_from_the_catalogue_saved_edited_and_found_after_reload(
    page: Watched, server: str, tmp_path: Path, artefact_dir: Any
) -> None:
    p = page.page
    _open(p, server + "/soils")
    p.locator("#catalogue-select option[value='wong-lete-sand']").wait_for(state="attached")
    p.select_option("#catalogue-select", "wong-lete-sand")
    p.click("#copy-button")
    p.wait_for_function("document.querySelector('#status').textContent.includes('Copied')")
    assert p.input_value("#editor [name=name]") == "LETE sand (Wong)"
    # units next to the inputs
    assert p.locator("[data-field=cohesion] .unit").inner_text() == "Pa"
    # a bad value: the 422 is shown next to its field
    p.fill("#editor [name=n]", "4")
    p.click("#save-button")
    err = p.locator("[data-field=n] .err")
    err.wait_for()
    assert "n" in err.inner_text() and "3" in err.inner_text()
    p.fill("#editor [name=n]", "0.79")
    p.fill("#editor [name=name]", "My LETE sand")
    p.click("#save-button")
    p.wait_for_function("document.querySelector('#status').textContent.includes('Saved')")
    p.reload()
    p.locator("body[data-ready]").wait_for(state="attached")
    p.locator("#records td", has_text="My LETE sand").wait_for()
    assert p.input_value("#editor [name=n]") == "0.79"
    _shot(page, tmp_path, artefact_dir, "soils-saved")
    page.clean(refused=True)


def _plotted(p: Any) -> int:
    p.wait_for_function(
        "document.querySelector('#plot').data && document.querySelector('#plot').data.length > 0"
    )
    return int(p.evaluate("document.querySelector('#plot').data.length"))


def test_curve_prediction_plotted_then_edited_and_rerun_on_results(
    page: Watched, server: str, tmp_path: Path, artefact_dir: Any
) -> None:
    p = page.page
    _open(p, server + "/curve")
    p.locator("#model-select option[value='wong_reece']").wait_for(state="attached")
    p.select_option("#model-select", "wong_reece")
    p.select_option("#soil-select", "shibly2005-dry-sand")
    p.select_option("#gear-select", "")
    # bad slip range first: the library's message next to the field
    p.fill("[name=slip_to]", "1.5")
    p.click("#run-curve")
    p.locator("#form-error").wait_for()
    assert "slip" in p.locator("#form-error").inner_text()
    p.fill("[name=slip_to]", "0.6")
    p.fill("[name=slip_step]", "0.1")
    p.check("#save-check")
    p.click("#run-curve")
    assert _plotted(p) >= 1
    assert "saved as run" in _status(page)
    x = p.evaluate("document.querySelector('#plot').data[0].x")
    assert x[0] == pytest.approx(-0.2) and x[-1] == pytest.approx(0.6) and len(x) == 9
    _shot(page, tmp_path, artefact_dir, "curve-plot")
    # the downloads: CSV (a header with units, one row a slip), JSON (the curve), PNG (the plot)
    with p.expect_download() as got:
        p.click("#download-csv")
    lines = Path(got.value.path()).read_text().splitlines()
    assert lines[0].startswith("slip [-],") and "net_traction [N]" in lines[0]
    assert len(lines) == 1 + 9
    with p.expect_download() as got:
        p.click("#download-json")
    saved = json.loads(Path(got.value.path()).read_text())
    assert saved["model"] == "wong_reece" and len(saved["data"]["slip"]) == 9
    with p.expect_download() as got:
        p.click("#download-png")
    assert got.value.suggested_filename.endswith(".png")
    assert Path(got.value.path()).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    _open(p, server + "/results")
    cells = p.locator(".slip-cell")
    cells.first.wait_for()
    assert cells.count() == 9
    before = p.locator("#data-table tbody tr").count()
    cells.nth(8).fill("0.7")
    p.click("#rerun")
    p.wait_for_function("document.querySelector('#status').textContent.startsWith('Re-run')")
    assert p.locator("#data-table tbody tr").count() == before
    assert p.input_value(".slip-cell >> nth=8") == "0.7"
    # the saved run is listed
    assert p.locator("#runs tbody tr").count() >= 1
    _shot(page, tmp_path, artefact_dir, "results-rerun")

    _open(p, server + "/graphs")
    assert _plotted(p) >= 1
    xs = p.evaluate("document.querySelector('#plot').data[0].x")
    assert xs[-1] == pytest.approx(0.7)
    page.clean(refused=True)


def test_soil_and_tyre_entered_run_saved_and_found_after_reload(
    page: Watched, server: str, tmp_path: Path, artefact_dir: Any
) -> None:
    """The issue's first browser story: a soil and a tyre entered, a prediction run and
    plotted, the run saved, the page reloaded and the run found and reopened."""
    p = page.page
    _open(p, server + "/soils")
    p.locator("#catalogue-select option[value='wong-lete-sand']").wait_for(state="attached")
    p.select_option("#catalogue-select", "wong-lete-sand")
    p.click("#copy-button")
    p.wait_for_function("document.querySelector('#status').textContent.includes('Copied')")
    p.fill("#editor [name=name]", "Field sand")
    p.fill("#editor [name=shear_deformation_modulus]", "25mm")
    p.click("#save-button")
    p.wait_for_function("document.querySelector('#status').textContent.includes('Saved')")

    _open(p, server + "/tyres")
    p.locator("#catalogue-select option[value='michelin-12.5-20-xl']").wait_for(state="attached")
    p.select_option("#catalogue-select", "michelin-12.5-20-xl")
    p.click("#copy-button")
    p.wait_for_function("document.querySelector('#status').textContent.includes('Copied')")
    assert p.locator("[data-field=inflation_pressure] .unit").inner_text() == "Pa"
    p.fill("#editor [name=name]", "Our Michelin at 1.4 bar")
    p.fill("#editor [name=inflation_pressure]", "1.4bar")
    p.click("#save-button")
    p.wait_for_function("document.querySelector('#status').textContent.includes('Saved')")

    _open(p, server + "/curve")
    p.locator("#gear-select option", has_text="Our Michelin").wait_for(state="attached")
    p.select_option("#model-select", "flexible_on_soft")
    p.select_option("#soil-select", label="Field sand (mine)")
    p.select_option("#gear-select", label="Our Michelin at 1.4 bar (mine)")
    assert p.locator("[data-field='gear.radius']").is_hidden()  # a tyre: no wheel radius
    p.fill("[name=slip_from]", "0")
    p.fill("[name=slip_to]", "0.5")
    p.fill("[name=slip_step]", "0.1")
    assert p.locator("#run-name").is_hidden()  # the run's name shows with the checkbox
    p.check("#save-check")
    p.fill("#run-name", "  Michelin on our loam, 1.4 bar ")
    p.click("#run-curve")
    assert _plotted(p) >= 1
    rolled = p.evaluate("JSON.parse(localStorage.getItem('tm.result')).response.parameters")
    assert rolled["running_gear"]["inflation_pressure"] == pytest.approx(1.4e5)
    assert rolled["soil"]["shear_deformation_modulus"] == pytest.approx(0.025)
    assert "saved as run" in _status(page)
    run_id = _status(page).split("saved as run ")[1].rstrip(".")

    # a fresh browser (nothing in its storage) finds the run on the Results sheet
    p.evaluate("localStorage.clear()")
    _open(p, server + "/results")
    p.reload()
    p.locator("body[data-ready]").wait_for(state="attached")
    row = p.locator("#runs tbody tr", has_text="Michelin on our loam, 1.4 bar").first
    row.wait_for()
    assert "flexible_on_soft" in row.inner_text()  # the model column
    row.locator("button", has_text="Open").click()
    p.wait_for_function(f"document.querySelector('#status').textContent.includes('{run_id}')")
    assert p.input_value("#inputs [name=model]") == "flexible_on_soft"
    assert p.locator("#data-table tbody tr").count() == 6  # slips 0 to 0.5 by 0.1
    _shot(page, tmp_path, artefact_dir, "results-saved-run")
    page.clean()


def test_tractor_sheet_then_drawbar_sweep(
    page: Watched, server: str, tmp_path: Path, artefact_dir: Any
) -> None:
    p = page.page
    _open(p, server + "/tractor")
    p.locator("#catalogue-select option[value='mf5290-bias']").wait_for(state="attached")
    p.select_option("#catalogue-select", "mf5290-bias")
    p.click("#copy-button")
    p.wait_for_function("document.querySelector('#status').textContent.includes('Copied')")
    assert p.locator("[data-field=weight] .unit").inner_text() == "N"
    p.fill("#editor [name=name]", "Our MF 5290")
    p.click("#save-button")
    p.wait_for_function("document.querySelector('#status').textContent.includes('Saved')")

    _open(p, server + "/prediction")
    p.locator("#tractor-select option", has_text="Our MF 5290").wait_for(state="attached")
    assert "Our MF 5290" in p.locator("#tractor-select option:checked").inner_text()
    p.fill("[name=cone_index]", "-1")
    p.click("#run-sweep")
    err = p.locator("[data-field=cone_index] .err")
    err.wait_for()
    assert "cone_index" in err.inner_text() and "-1" in err.inner_text()
    p.fill("[name=cone_index]", "1.2MPa")
    p.fill("[name=step]", "2kN")
    p.click("#run-sweep")
    p.wait_for_function("document.querySelector('#status').textContent.startsWith('Done')")
    assert "rear slip" in p.locator("#summary").inner_text()
    _shot(page, tmp_path, artefact_dir, "prediction-sweep")
    _open(p, server + "/graphs")
    assert _plotted(p) >= 1
    page.clean(refused=True)


def test_measured_csv_on_the_test_sheet_gets_the_statistics(
    page: Watched, server: str, tmp_path: Path, artefact_dir: Any
) -> None:
    p = page.page
    csv = tmp_path / "field.csv"
    csv.write_text("slip,net_traction\n0.1,300\n0.2,550\n0.3,700\n0.4,800\n")
    _open(p, server + "/test")
    p.set_input_files("#csv-file", str(csv))
    p.wait_for_function("document.querySelector('#csv-text').value.includes('net_traction')")
    p.click("#compare-button")
    p.locator("#stats tbody tr").wait_for()
    text = p.locator("#stats").inner_text()
    assert "net_traction" in text and "identical" in text
    assert _plotted(p) == 2  # measured and predicted
    _shot(page, tmp_path, artefact_dir, "test-statistics")
    # a CSV without a slip column: told so, nothing sent
    p.fill("#csv-text", "load,net_traction\n1,2\n")
    p.click("#compare-button")
    assert "slip" in p.locator("#form-error").inner_text()
    page.clean(refused=True)


def test_robot_budget(page: Watched, server: str, tmp_path: Path, artefact_dir: Any) -> None:
    p = page.page
    _open(p, server + "/robot")
    p.click("#run-budget")
    p.locator("#budget tbody tr").first.wait_for()
    assert "required traction" in p.locator("#budget").inner_text()
    assert _plotted(p) == 3  # the resistance bars, available and required traction
    _shot(page, tmp_path, artefact_dir, "robot-budget")
    page.clean()


def _post(server: str, path: str, body: dict[str, Any]) -> Any:
    req = urllib.request.Request(
        server + path, data=json.dumps(body).encode(), headers={"content-type": "application/json"}
    )
    with urllib.request.urlopen(req, timeout=30) as r:
        return r.headers, json.loads(r.read())


def _get(server: str, path: str) -> Any:
    with urllib.request.urlopen(server + path, timeout=30) as r:
        return r.headers, json.loads(r.read())


def test_saved_runs_renamed_searched_and_paged(
    page: Watched, server: str, tmp_path: Path, artefact_dir: Any
) -> None:
    """Twelve saved runs on the Results sheet: ten a page, Next and Previous with "page N of
    M"; the newest renamed in place (an empty name refused beside the field), then found by
    searching part of its new name in other letter case; a search that matches nothing says
    so."""
    p = page.page
    ids = []
    for load in range(12):
        curve = {
            "model": "bekker",
            "soil_id": "shibly2005-dry-sand",
            "load": 2000 + 100 * load,
            "gear": {"kind": "rigid_wheel", "radius": 0.5, "width": 0.3},
            "slip": [0.1, 0.2],
        }
        headers, _ = _post(server, "/api/curve", {**curve, "save": True})
        ids.append(headers["x-run-id"])
    total = int(_get(server, "/api/runs?limit=0")[0]["x-total-count"])  # other tests' runs too
    assert total >= 12
    pages = (total + 9) // 10
    _open(p, server + "/results")
    pager = p.locator("#runs-page")
    p.wait_for_function("document.querySelector('#runs-page').textContent.startsWith('Page 1')")
    assert pager.inner_text() == f"Page 1 of {pages} · runs 1-10 of {total}"
    assert p.locator("#runs tbody tr").count() == 10
    assert p.locator("#runs-prev").is_disabled() and not p.locator("#runs-next").is_disabled()
    p.click("#runs-next")
    p.wait_for_function("document.querySelector('#runs-page').textContent.startsWith('Page 2')")
    assert pager.inner_text() == f"Page 2 of {pages} · runs 11-{min(20, total)} of {total}"
    assert p.locator("#runs tbody tr").count() == min(10, total - 10)
    p.click("#runs-prev")
    p.wait_for_function("document.querySelector('#runs-page').textContent.startsWith('Page 1')")

    newest = p.locator("#runs tbody tr").first
    assert "curve: bekker" in newest.inner_text()
    newest.locator("button", has_text="Rename").click()
    name = newest.locator("input[name=name]")
    name.fill("   ")
    newest.locator("button", has_text="Save the name").click()
    err = newest.locator(".err")
    err.wait_for()
    assert err.inner_text() == "the name must not be empty"
    name.fill("Plot 7, wet loam after rain")
    newest.locator("input[name=note]").fill("tyre at 1.2 bar")
    newest.locator("button", has_text="Save the name").click()
    p.wait_for_function("document.querySelector('#status').textContent.startsWith('Renamed')")
    assert _get(server, f"/api/runs/{ids[-1]}")[1]["name"] == "Plot 7, wet loam after rain"

    p.fill("#runs-q", "PLOT 7")
    p.wait_for_function("document.querySelector('#runs-page').textContent.endsWith('of 1')")
    assert pager.inner_text() == "Page 1 of 1 · runs 1-1 of 1"
    row = p.locator("#runs tbody tr")
    assert row.count() == 1
    assert (
        "Plot 7, wet loam after rain" in row.inner_text() and "tyre at 1.2 bar" in row.inner_text()
    )
    assert p.locator("#runs-next").is_disabled()
    _shot(page, tmp_path, artefact_dir, "results-runs-renamed-and-searched")
    p.set_viewport_size(TABLET)
    assert p.evaluate("document.documentElement.scrollWidth") <= TABLET["width"]
    _shot(page, tmp_path, artefact_dir, "results-runs-tablet")
    p.fill("#runs-q", "no such run zzz")
    p.locator("#runs p.hint", has_text="No saved run matches").wait_for()
    assert pager.inner_text() == ""
    page.clean(refused=True)


def test_robot_sweep_job_from_the_form(
    page: Watched, server: str, tmp_path: Path, artefact_dir: Any
) -> None:
    """The Jobs page's robot sweep form: the example robot case over slopes x masses; a
    bad slope refused beside its field; the job runs and its run opens with its rows."""
    p = page.page
    saved = {**robot_case(), "title": "Saved rover"}
    _, rec = _post(server, "/api/robots", saved)
    _open(p, server + "/jobs")
    p.select_option("#job-kind", "robot")
    # a saved robot is offered; picking it hides the robot case's fields
    p.select_option("#robot-pick", rec["id"])
    assert p.locator("#robot-case-box").is_hidden()
    p.select_option("#robot-pick", "")
    assert p.locator("#robot-box").is_visible() and p.locator("#job-json-box").is_hidden()
    assert p.locator("#robot-sweep-form [data-field=slope] .unit").inner_text() == "deg"
    assert p.locator("#robot-sweep-form [data-field=speed] .unit").inner_text() == "m/s"
    assert p.locator("#robot-case-box").is_visible()  # no saved robot picked: the fields
    p.fill("#robot-sweep-form [name=slope]", "0:20:abc")
    p.click("#start-job")
    p.locator("#form-error").wait_for()
    assert "slope" in p.locator("#form-error").inner_text()
    p.fill("#robot-sweep-form [name=slope]", "0:20:10")
    p.fill("#robot-sweep-form [name=mass]", "20, 30")
    p.fill("#robot-sweep-form [name=title]", "Rover on slopes")
    p.click("#start-job")
    p.wait_for_function("document.querySelector('#status').textContent.startsWith('Started job')")
    job = _status(page).split("Started job ")[1].rstrip(".")
    done = p.locator(f"#jobs tbody tr[data-id='{job}'][data-status='done']")
    done.wait_for(timeout=60_000)
    done.locator("button", has_text="Open the run").click()
    p.locator("#run-summary tbody tr").first.wait_for()
    assert "6 operating points" in p.locator("#run-summary").inner_text()  # 3 slopes x 2 masses
    text = p.locator("#run-summary").inner_text()
    assert "motor power" in text and "margin" in text
    run_id = p.locator("#run-title").inner_text().split()[1].rstrip(":")
    run = _get(server, f"/api/runs/{run_id}")[1]
    assert run["name"] == "sweep: Rover on slopes"
    assert run["inputs"]["case"]["slope"] == "0:20:10" and run["inputs"]["case"]["mass"] == [20, 30]
    assert run["result"]["columns"]["slope [deg]"] == [0.0, 10.0, 20.0, 0.0, 10.0, 20.0]
    # plotted: margin and motor power against slope, a line per mass
    assert _plotted(p) == 4
    names = p.evaluate("document.querySelector('#plot').data.map((t) => t.name)")
    assert names[:2] == ["mass 20 kg", "mass 30 kg"]
    _shot(page, tmp_path, artefact_dir, "jobs-robot-sweep")
    p.set_viewport_size(TABLET)  # on a tablet: nothing wider than the screen, once the plot
    # has followed the window (Plotly's responsive resize waits a moment)
    p.wait_for_function(f"document.documentElement.scrollWidth <= {TABLET['width']}", timeout=5000)
    _shot(page, tmp_path, artefact_dir, "jobs-robot-sweep-tablet")
    page.clean(refused=True)


def test_token_asked_once_and_sent(browser: Any, tmp_path: Path) -> None:
    """With a token the pages ask for it once and send it as a Bearer header."""
    import threading

    import uvicorn

    from terramech.web import create_app

    port = free_port()
    app = create_app(db_url=f"sqlite:///{tmp_path / 't.db'}", token="s3cret")
    srv = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="warning"))
    thread = threading.Thread(target=srv.run, daemon=True)
    thread.start()
    url = f"http://127.0.0.1:{port}"
    try:
        for _ in range(300):
            if srv.started:
                break
            time.sleep(0.05)
        context = browser.new_context(viewport=LAPTOP)
        p = context.new_page()
        sent: list[str | None] = []
        p.on(
            "request",
            lambda r: sent.append(r.headers.get("authorization")) if "/api/" in r.url else None,
        )
        p.goto(url + "/soils")
        p.locator("#token-form").wait_for()
        p.fill("#token-input", "s3cret")
        p.click("#token-form button")
        p.locator("#catalogue-select option").first.wait_for(state="attached")
        assert p.evaluate("sessionStorage.getItem('terramech-token')") == "s3cret"
        p.goto(url + "/curve")  # the same tab: not asked again
        p.locator("#model-select option").first.wait_for(state="attached")
        assert p.locator("#token-form").is_hidden()
        assert sent[0] is None and sent[-1] == "Bearer s3cret"
        context.close()
    finally:
        srv.should_exit = True
        thread.join(10)
