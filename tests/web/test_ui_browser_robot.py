"""Browser tests of the Robot form (budget, wheel design sweep, save and reopen), the Ballast
page and continuum simulations on the Jobs page, in Debian's Chromium driven by Playwright
against a real ``terramech serve`` (the fixtures of test_ui_browser.py). Screenshots are kept
as test artefacts."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
import test_ui_browser as ui
from test_ui_browser import Watched, _open, _plotted, _shot

# a real Chromium and a real server: in the slow step of .ci/run
pytestmark = pytest.mark.slow

server, browser, page = ui.server, ui.browser, ui.page


def _wait_status(p: Any, text: str) -> None:
    p.wait_for_function(f"document.querySelector('#status').textContent.includes({text!r})")


def _no_sideways_scroll(p: Any) -> None:
    width = p.evaluate("document.documentElement.scrollWidth")
    assert width <= p.viewport_size["width"], width


def test_robot_form_budget_sweep_save_and_reopen(
    page: Watched, server: str, tmp_path: Path, artefact_dir: Any
) -> None:
    p = page.page
    _open(p, server + "/robot")
    # the example case fills the form, each field with its unit and meaning
    assert p.input_value("#robot-form [name=mass]") == "30kg"
    assert p.input_value("#robot-form [name=axle_positions]") == "0m, 0.5m"
    assert p.input_value("#wheel-form [name=radius]") == "100mm"
    assert p.input_value("#terrain-select") == "soil:ding2015-lunar-soil"
    assert p.input_value("#operation-form [name=slope]") == "15deg"
    assert p.is_checked("#sweep-check")
    mass = p.locator("#robot-form [data-field=mass]")
    assert mass.locator(".unit").inner_text() == "kg"
    assert "allowed > 0" in mass.locator(".desc").inner_text()
    assert p.locator("#operation-form [data-field=speed] .unit").inner_text() == "m/s"
    # a refusal next to its field: a negative mass
    p.fill("#robot-form [name=mass]", "-3kg")
    p.click("#run-budget")
    p.locator("#robot-form [data-field=mass].invalid").wait_for()
    assert "mass must be > 0" in p.locator("#robot-form [data-field=mass] .err").inner_text()
    assert "Not computed (422)" in p.locator("#form-error").inner_text()
    # a gentle slope and a sweep with feasible designs; two grouser heights
    p.fill("#robot-form [name=mass]", "30kg")
    p.fill("#operation-form [name=slope]", "0deg")
    p.fill("#sweep-form [name=diameters]", "0.2:0.6:0.05")
    p.fill("#sweep-form [name=widths]", "0.05:0.2:0.025")
    p.fill("#sweep-form [name=grouser_heights]", "0, 10mm")
    p.fill("#sweep-form [name=target_gradeability]", "3deg")
    p.fill("#case-form [name=title]", "Rover, level ground")
    p.check("#save-check")
    p.click("#run-budget")
    _wait_status(p, "saved as run")
    assert p.locator("#robot-form .invalid").count() == 0
    assert "Rover, level ground" in p.locator("#budget-title").inner_text()
    budget = p.locator("#budget").inner_text()
    assert "required traction" in budget and "motor power" in budget
    assert p.locator("#wheels thead th").count() == 4  # quantity, two axles, unit
    assert "axle 1 (rear)" in p.locator("#wheels").inner_text()
    assert _plotted(p) == 3  # the resistance bars, available and required traction
    # the wheel design map: pale and solid fills, the target line, the best design
    p.wait_for_function("document.querySelector('#sweep-plot').data")
    names = p.evaluate("document.querySelector('#sweep-plot').data.map(t => t.name)")
    assert "feasible" in names and any(n.startswith("gradeability 3") for n in names)
    assert any(n.startswith("least power") for n in names)
    summary = p.locator("#sweep-summary").inner_text()
    assert "9 diameters x 7 widths x 2 grouser heights" in summary
    assert "least motor power" in summary and "no design" not in summary
    assert p.locator("#grouser-select option").count() == 2
    _no_sideways_scroll(p)
    _shot(page, tmp_path, artefact_dir, "robot-budget-and-sweep")
    # downloads: the budget CSV, the designs CSV and the JSON
    with p.expect_download() as d:
        p.click("#download-csv")
    text = Path(d.value.path()).read_text()
    assert text.startswith("quantity,value,unit\n") and "motor_power," in text
    with p.expect_download() as d:
        p.click("#download-sweep-csv")
    rows = Path(d.value.path()).read_text().strip().splitlines()
    assert rows[0].startswith("diameter [m],width [m]") and len(rows) == 1 + 9 * 7 * 2
    with p.expect_download() as d:
        p.click("#download-json")
    saved = json.loads(Path(d.value.path()).read_text())
    assert saved["result"]["sweep"]["designs"] == 126
    # save the robot, reload, reopen it and the run
    p.click("#save-robot")
    _wait_status(p, "Saved robot")
    p.reload()
    p.locator("body[data-ready]").wait_for(state="attached")
    p.click("#example-robot")
    assert p.input_value("#operation-form [name=slope]") == "15deg"
    p.locator("#robot-select option", has_text="Rover, level ground").wait_for(state="attached")
    p.select_option("#robot-select", label="Rover, level ground (mine)")
    p.click("#load-robot")
    _wait_status(p, "Opened robot")
    assert p.input_value("#operation-form [name=slope]") == "0deg"
    assert p.input_value("#sweep-form [name=grouser_heights]") == "0, 10mm"
    row = p.locator("#runs tr", has_text="Rover, level ground").first
    row.locator("button", has_text="Open").click()
    _wait_status(p, "Opened run")
    assert "Rover, level ground" in p.locator("#budget-title").inner_text()
    p.wait_for_function("document.querySelector('#sweep-plot').data")
    # on a tablet: the tables stack, the plots fit, nothing scrolls sideways
    p.set_viewport_size(ui.TABLET)
    p.wait_for_timeout(300)  # Plotly's responsive relayout
    _no_sideways_scroll(p)
    _shot(page, tmp_path, artefact_dir, "robot-tablet")
    page.clean(refused=True)


def test_robot_form_on_my_soil_and_a_catalogue_wheel(
    page: Watched, server: str, tmp_path: Path, artefact_dir: Any
) -> None:
    p = page.page
    # a soil of my own from the Soils sheet
    _open(p, server + "/soils")
    p.locator("#catalogue-select option[value='ding2015-lunar-soil']").wait_for(state="attached")
    p.select_option("#catalogue-select", "ding2015-lunar-soil")
    p.click("#copy-button")
    _wait_status(p, "Copied")
    p.fill("#editor [name=name]", "Our regolith")
    p.click("#save-button")
    _wait_status(p, "Saved")
    _open(p, server + "/robot")
    p.select_option("#terrain-select", label="Our regolith (mine)")
    p.select_option("#wheel-select", "wheel:sojourner-wheel")
    # the catalogue wheel's values show as placeholders; the fields typed override them
    for name in ("radius", "width", "grouser_height"):
        p.fill(f"#wheel-form [name={name}]", "")
    assert "catalogue" in p.get_attribute("#wheel-form [name=radius]", "placeholder")
    p.uncheck("#sweep-check")
    assert p.locator("#sweep-form").is_hidden()
    p.click("#run-budget")
    _wait_status(p, "Computed the budget")
    assert p.locator("#sweep-card").is_hidden()
    assert "rigid_on_soft" in p.locator("#budget").inner_text()
    _shot(page, tmp_path, artefact_dir, "robot-my-soil-catalogue-wheel")
    page.clean()


def test_ballast_page(page: Watched, server: str, tmp_path: Path, artefact_dir: Any) -> None:
    p = page.page
    _open(p, server + "/ballast")
    p.locator("#tractor-select option[value='mf5290-bias']").wait_for(state="attached")
    p.select_option("#tractor-select", "mf5290-bias")
    # refused next to its field
    p.fill("[name=drawbar]", "-5kN")
    p.click("#run-ballast")
    p.locator("[data-field=drawbar].invalid").wait_for()
    # a pull that needs ballast on a soft field
    p.fill("[name=drawbar]", "22kN")
    p.fill("[name=cone_index]", "600kPa")
    p.click("#run-ballast")
    _wait_status(p, "Done")
    verdict = p.locator("#verdict").inner_text()
    assert "above 0.15: add about" in verdict and "kg" in verdict
    assert p.locator("#options tbody tr").count() >= 1
    assert p.locator("#pressures tbody tr").count() >= 1
    assert _plotted(p) == 2
    # the same advice as the API gives
    body = {"tractor_id": "mf5290-bias", "drawbar": "22kN", "cone_index": "600kPa"}
    api = p.evaluate(
        "async (b) => (await (await fetch('/api/tractor/ballast', {method: 'POST',"
        " headers: {'Content-Type': 'application/json'}, body: JSON.stringify(b)})).json())",
        body,
    )
    assert api["verdict"] == verdict
    _no_sideways_scroll(p)
    _shot(page, tmp_path, artefact_dir, "ballast")
    with p.expect_download() as d:
        p.click("#download-json")
    assert json.loads(Path(d.value.path()).read_text())["verdict"] == verdict
    page.clean(refused=True)


def test_jobs_page_runs_a_continuum_simulation(
    page: Watched, server: str, tmp_path: Path, artefact_dir: Any
) -> None:
    p = page.page
    _open(p, server + "/jobs")
    p.select_option("#job-kind", "simulate")
    assert p.locator("#job-json-box").is_hidden()
    assert p.input_value("#sim-form [name=material]") == "norfolk-sandy-loam"
    assert p.locator("#sim-form [data-field=radius] .unit").inner_text() == "m"
    assert "max_simulation_particles" in p.locator("#sim-note").inner_text()
    # refused before it is queued: a bed too short for the roll, and a grid over the limit
    p.fill("#sim-form [name=bed_length]", "0.2m")
    p.fill("#sim-form [name=bed_depth]", "0.2m")
    p.click("#start-job")
    p.locator("#sim-form [data-field=bed_length].invalid").wait_for()
    p.fill("#sim-form [name=bed_length]", "")
    p.fill("#sim-form [name=bed_depth]", "")
    p.fill("#sim-form [name=dx]", "2mm")
    p.click("#start-job")
    p.wait_for_function(
        "document.querySelector('#form-error').textContent.includes('max_simulation_particles')"
    )
    # the form's small run (1,551 particles, 1,075 steps)
    p.fill("#sim-form [name=dx]", "30mm")
    p.click("#start-job")
    _wait_status(p, "Started job")
    done = p.locator("#jobs tbody tr[data-status=done]", has_text="simulate").first
    done.wait_for(timeout=120_000)
    assert "1075 / 1075" in done.inner_text()
    done.locator("button", has_text="Open the run").click()
    _wait_status(p, "Opened run")
    assert "simulate" in p.locator("#run-title").inner_text()
    summary = p.locator("#run-summary").inner_text()
    assert "net traction NT" in summary and "1551 particles" in summary
    assert _plotted(p) == 7
    _no_sideways_scroll(p)
    _shot(page, tmp_path, artefact_dir, "jobs-simulation-run")
    page.clean(refused=True)
