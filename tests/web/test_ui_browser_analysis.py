"""Browser tests of the pages over the analysis routes (Compare, Identify, Calibrate, Jobs), a
tractor on the user's own tyres (Tractor and Prediction sheets) and tractor field data on the
Test sheet, in Debian's Chromium driven by Playwright against a real ``terramech serve``
(the fixtures of test_ui_browser.py). Screenshots are kept as test artefacts."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import test_ui_browser as ui
from test_ui_browser import Watched, _open, _plotted, _shot

# a real Chromium and a real server: ~30-45 s a module, in the slow step of .ci/run
pytestmark = pytest.mark.slow

# the fixtures of the browser tests: a real terramech serve, Chromium, a watched page
server, browser, page = ui.server, ui.browser, ui.page


def _wait_status(p: Any, text: str) -> None:
    p.wait_for_function(f"document.querySelector('#status').textContent.includes({text!r})")


def test_tractor_on_my_tyre_then_sweep_with_field_data_on_the_test_sheet(
    page: Watched, server: str, tmp_path: Path, artefact_dir: Any
) -> None:
    p = page.page
    # a tyre of my own (the radial rear tyre of the catalogue, renamed)
    _open(p, server + "/tyres")
    p.locator("#catalogue-select option[value='pirelli-tm700-510-70r32']").wait_for(
        state="attached"
    )
    p.select_option("#catalogue-select", "pirelli-tm700-510-70r32")
    p.click("#copy-button")
    _wait_status(p, "Copied")
    p.fill("#editor [name=name]", "Our rear radial")
    p.click("#save-button")
    _wait_status(p, "Saved")
    # the Tractor sheet offers it for the rear axle
    _open(p, server + "/tractor")
    p.locator("#catalogue-select option[value='mf5290-bias']").wait_for(state="attached")
    p.select_option("#catalogue-select", "mf5290-bias")
    p.click("#copy-button")
    _wait_status(p, "Copied")
    assert p.input_value("#editor [name=rear_tyre]") == "pirelli-tm95-18.4-32"
    p.select_option("#editor [name=rear_tyre]", label="Our rear radial (mine)")
    p.fill("#editor [name=name]", "MF on our radial")
    p.click("#save-button")
    _wait_status(p, "Saved")
    p.reload()
    p.locator("body[data-ready]").wait_for(state="attached")
    p.locator("#records td", has_text="MF on our radial").wait_for()
    assert p.input_value("#editor [name=rear_tyre]").startswith("user:")
    _shot(page, tmp_path, artefact_dir, "tractor-user-tyre")
    # the Prediction sheet runs it (and offers my tyres as replacements)
    _open(p, server + "/prediction")
    p.locator("#tractor-select option", has_text="MF on our radial").wait_for(state="attached")
    p.select_option("#tractor-select", label="MF on our radial (mine)")
    assert p.locator("#front-tyre-select option", has_text="Our rear radial").count() == 1
    p.fill("[name=step]", "2kN")
    p.click("#run-sweep")
    _wait_status(p, "Done")
    assert "Our rear radial" in p.locator("#summary").inner_text()
    # field data of that tractor on the Test sheet: known K = 0.8 (computed by the library)
    from terramech.vehicle.tractor import Tractor, solve_at_rear_slip

    slips = np.array([0.06, 0.1, 0.14, 0.2])
    tr = Tractor.from_catalogue("mf5290-bias")  # the points need not be of this tractor
    forces = solve_at_rear_slip(tr, slips, 1.2e6, adjustment_factor=0.8).drawbar_force
    csv = tmp_path / "field.csv"
    rows = "\n".join(f"{100 * s:g},{f / 1e3:.4f}" for s, f in zip(slips, forces, strict=True))
    csv.write_text("rear_slip [%],drawbar_force [kN]\n" + rows + "\n")
    _open(p, server + "/test")
    p.select_option("#compare-with", "sweep")
    assert "drawbar sweep" in p.locator("#prediction-note").inner_text()
    p.set_input_files("#csv-file", str(csv))
    p.wait_for_function("document.querySelector('#csv-text').value.includes('drawbar_force')")
    p.click("#compare-button")
    p.locator("#stats tbody tr").wait_for()
    text = p.locator("#stats").inner_text()
    assert "drawbar_force" in text and "Leite" in text and "Adjustment factor K" in text
    assert _plotted(p) == 3  # the sweep, the predicted points, the measured points
    _shot(page, tmp_path, artefact_dir, "test-tractor-field-data")
    # a CSV without drawbar_force: told so
    p.fill("#csv-text", "rear_slip,speed\n0.1,2\n")
    p.click("#compare-button")
    assert "drawbar_force" in p.locator("#form-error").inner_text()
    page.clean()


def test_compare_several_models(
    page: Watched, server: str, tmp_path: Path, artefact_dir: Any
) -> None:
    p = page.page
    _open(p, server + "/compare")
    p.locator("#models-select option[value='bekker']").wait_for(state="attached")
    p.select_option("#models-select", ["bekker", "wong_reece"])
    p.select_option("#soil-select", "shibly2005-dry-sand")
    p.select_option("#gear-select", "")
    p.click("#run-compare")
    assert _plotted(p) == 2
    names = p.evaluate("document.querySelector('#plot').data.map(t => t.name)")
    assert sorted(names) == ["bekker", "wong_reece"]
    x = p.evaluate("document.querySelector('#plot').data[0].x")
    assert x[0] == pytest.approx(0.0) and x[-1] == pytest.approx(0.8)
    p.select_option("#y-select", "sinkage")
    p.wait_for_function(
        "document.querySelector('#plot').layout.yaxis.title.text.includes('sinkage')"
    )
    _shot(page, tmp_path, artefact_dir, "compare")
    # every model that takes a rigid wheel: some run, some may be skipped with a reason
    p.select_option("#models-select", [])
    p.click("#run-compare")
    _wait_status(p, "Compared")
    assert int(p.evaluate("document.querySelector('#plot').data.length")) >= 3
    page.clean()


def _bevameter_csv(path: Path) -> Path:
    """Plate sinkage readings of KNOWN Bekker parameters (k_c = 990, k_phi = 1.5e6, n = 1.1)
    with 1 % multiplicative noise (seeded)."""
    rng = np.random.default_rng(3)
    lines = ["plate_width,sinkage,pressure"]
    for b in (0.1, 0.2):
        for z in np.linspace(0.01, 0.06, 6):
            p = (990 / b + 1.5e6) * z**1.1 * (1 + 0.01 * rng.standard_normal())
            lines.append(f"{b},{z:.4f},{p:.1f}")
    path.write_text("\n".join(lines) + "\n")
    return path


def test_identify_a_soil_from_a_bevameter_csv_and_save_it(
    page: Watched, server: str, tmp_path: Path, artefact_dir: Any
) -> None:
    p = page.page
    _open(p, server + "/identify")
    p.select_option("#kind-select", "bevameter")
    p.set_input_files("#csv-file", str(_bevameter_csv(tmp_path / "plates.csv")))
    p.wait_for_function("document.querySelector('#csv-text').value.includes('pressure')")
    p.click("#run-identify")
    p.locator("#estimates tbody tr").first.wait_for()
    rows = p.locator("#estimates tbody tr")
    assert rows.count() == 3
    k_phi = rows.filter(has_text="k_phi").locator("td").nth(1).inner_text()
    assert float(k_phi) == pytest.approx(1.5e6, rel=0.1)  # the value the data were made with
    assert _plotted(p) == 4  # measured and fitted, two plates
    _shot(page, tmp_path, artefact_dir, "identify-bevameter")
    # saved to my soils on top of a catalogue soil (for cohesion and friction angle)
    p.fill("#save-name", "Plot 7 plates")
    p.select_option("#base-select", "wong-lete-sand")
    p.click("#save-soil")
    _wait_status(p, "Saved soil")
    _open(p, server + "/soils")
    p.locator("#records td", has_text="Plot 7 plates").wait_for()
    # a column in a unit that is not SI: said so, nothing sent
    _open(p, server + "/identify")
    p.fill("#csv-text", "plate_width,sinkage [mm],pressure\n0.1,10,2000\n")
    p.click("#run-identify")
    assert "sinkage" in p.locator("#form-error").inner_text()
    page.clean()


def test_calibrate_a_model_to_pasted_measurements(
    page: Watched, server: str, tmp_path: Path, artefact_dir: Any
) -> None:
    """Measurements made by the library's Bekker model with k_phi = 1.2e6 (KNOWN); the page
    starts from the dry sand's 1.528e6 and fits k_phi back."""
    import terramech as tm

    soil = tm.catalogue.soil("shibly2005-dry-sand").replace(k_phi=1.2e6)
    slips = np.array([0.1, 0.2, 0.3, 0.4, 0.5])
    curve = tm.traction_curve(
        "bekker", tm.RigidWheel(radius=0.5, width=0.3), soil, 4000, slip=slips
    )
    csv = "slip,net_traction [N]\n" + "\n".join(
        f"{s},{f:.3f}" for s, f in zip(slips, curve.net_traction, strict=True)
    )
    p = page.page
    _open(p, server + "/calibrate")
    p.locator("#model-select option[value='bekker']").wait_for(state="attached")
    p.select_option("#model-select", "bekker")
    p.select_option("#soil-select", "shibly2005-dry-sand")
    p.select_option("#gear-select", "")
    p.fill("[name=fit]", "k_phi")
    p.fill("#csv-text", csv)
    p.click("#run-calibrate")
    p.locator("#estimates tbody tr").first.wait_for()
    est = p.locator("#estimates table").first.locator("tbody tr td").nth(2).inner_text()
    assert float(est) == pytest.approx(1.2e6, rel=1e-3)
    assert _plotted(p) == 2  # measured points and the calibrated curve
    _shot(page, tmp_path, artefact_dir, "calibrate")
    page.clean()


def test_jobs_start_progress_cancel_and_open_the_run(
    page: Watched, server: str, tmp_path: Path, artefact_dir: Any
) -> None:
    p = page.page
    _open(p, server + "/jobs")
    p.select_option("#job-kind", "uncertainty")
    p.click("#start-job")
    _wait_status(p, "Started job")
    done = p.locator("#jobs tbody tr[data-status=done]").first
    done.wait_for()
    done.locator("button", has_text="Open the run").click()
    _wait_status(p, "Opened run")
    assert _plotted(p) == 4  # the band's two edges, the median, the nominal curve
    assert "uncertainty" in p.locator("#run-title").inner_text()
    _shot(page, tmp_path, artefact_dir, "jobs-uncertainty-run")
    # a long job cancelled while it runs
    long = (
        '{"kind": "uncertainty", "model": "wong_reece", "soil_id": "shibly2005-dry-sand",'
        ' "gear": {"kind": "rigid_wheel", "radius": 0.5, "width": 0.3}, "load": 4000,'
        ' "slip": "-0.5:0.9:0.01", "spread": {"k_phi": ["lognormal", 0.2]}, "samples": 4000}'
    )
    p.fill("#job-json", long)
    p.click("#start-job")
    _wait_status(p, "Started job")
    active = p.locator("#jobs tbody tr", has=p.locator("button", has_text="Cancel")).first
    active.locator("button", has_text="Cancel").click()
    _wait_status(p, "Cancelled job")
    p.locator("#jobs tbody tr[data-status=cancelled]").first.wait_for()
    # the sweep example runs too and its run opens as a table
    p.select_option("#job-kind", "sweep")
    p.click("#start-job")
    _wait_status(p, "Started job")
    p.wait_for_function("document.querySelectorAll('#jobs tbody tr[data-status=done]').length >= 2")
    p.locator("#jobs tbody tr[data-status=done]").first.locator("button").click()
    _wait_status(p, "Opened run")
    assert "sweep" in p.locator("#run-title").inner_text()
    assert p.locator("#run-summary tbody tr").count() == 50
    _shot(page, tmp_path, artefact_dir, "jobs-list")
    page.clean()
