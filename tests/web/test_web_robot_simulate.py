"""Robot wheel-design sweeps on /api/robot/budget and continuum simulations as jobs."""

from __future__ import annotations

import time
import warnings
from typing import Any

import numpy as np
import pytest
from _web_helpers import Limits, make_client, no_traceback, robot_case

import terramech as tm
from terramech.cli._robot import robot_case_from_dict
from terramech.web._api import jsonable


def _wait(client: Any, jid: str, until: tuple[str, ...], timeout: float = 30.0) -> dict[str, Any]:
    t0 = time.monotonic()
    while True:
        job = client.get(f"/api/jobs/{jid}").json()
        if job["status"] in until or time.monotonic() - t0 > timeout:
            return job  # type: ignore[no-any-return]
        time.sleep(0.02)


# ----------------------------------------------------------------------------- robot sweep
def _feasible_case() -> dict[str, Any]:
    """The example rover on a gentler target, so that some designs are feasible."""
    case = robot_case()
    case["operation"]["slope"] = "0deg"
    case["sweep"] = {
        "diameters": "0.2:0.6:0.1",
        "widths": [0.05, 0.1, 0.2],
        "grouser_heights": [0, "10mm"],
        "target_gradeability": "3deg",
    }
    return case


def test_robot_budget_runs_the_cases_wheel_sweep(client: Any) -> None:
    case = _feasible_case()
    r = client.post("/api/robot/budget", json={"robot": case})
    assert r.status_code == 200, r.text
    body = r.json()
    direct = robot_case_from_dict(case)
    sw = direct.run_sweep()
    assert sw is not None
    out = body["sweep"]
    assert body["budget"] == jsonable(direct.budget().to_dict())
    assert out["designs"] == 5 * 3 * 2 == int(sw.feasible.size)
    assert out["feasible_designs"] == int(np.sum(sw.feasible)) > 0
    assert np.asarray(out["motor_power"]).shape == (5, 3, 2)
    assert out["gradeability"] == jsonable(sw.gradeability)
    assert out["diameters"] == pytest.approx([0.2, 0.3, 0.4, 0.5, 0.6])
    assert out["grouser_heights"] == [0.0, 0.01]
    # the best is the feasible design of least motor power on the grid the API returned
    feas = np.asarray(out["feasible"], dtype=bool)
    power = np.where(feas, np.asarray(out["motor_power"], dtype=float), np.inf)
    i, j, k = np.unravel_index(int(np.argmin(power)), power.shape)
    assert out["best"]["diameter"] == pytest.approx(out["diameters"][i])
    assert out["best"]["width"] == pytest.approx(out["widths"][j])
    assert out["best"]["grouser_height"] == pytest.approx(out["grouser_heights"][k])
    assert out["best"]["motor_power"] == pytest.approx(power[i, j, k])
    assert out["steepest"]["gradeability"] == pytest.approx(np.max(out["gradeability"]))
    assert out["units"]["motor_power"] == "W" and out["target_gradeability"] == 3.0


def test_robot_budget_without_sweep(client: Any) -> None:
    case = _feasible_case()
    r = client.post("/api/robot/budget", json={"robot": case, "run_sweep": False})
    assert r.status_code == 200 and "sweep" not in r.json()
    del case["sweep"]
    r = client.post("/api/robot/budget", json={"robot": case})
    assert r.status_code == 200 and "sweep" not in r.json()


def test_robot_sweep_over_the_limit_is_refused(db_url: str) -> None:
    with make_client(db_url, limits=Limits(max_sweep_points=10)) as c:
        r = c.post("/api/robot/budget", json={"robot": _feasible_case()})
    assert r.status_code == 422
    no_traceback(r)
    assert "max_sweep_points = 10" in r.json()["detail"] and "30" in r.json()["detail"]


def test_robot_sweep_bad_axis_is_refused(client: Any) -> None:
    case = _feasible_case()
    case["sweep"]["widths"] = [-0.1, 0.2]
    r = client.post("/api/robot/budget", json={"robot": case})
    assert r.status_code == 422
    no_traceback(r)
    assert "widths" in r.json()["detail"]


def test_robot_budget_saved_as_a_run(client: Any) -> None:
    case = _feasible_case()
    r = client.post("/api/robot/budget", json={"robot": case, "save": True})
    assert r.status_code == 200
    rid = r.headers["x-run-id"]
    run = client.get(f"/api/runs/{rid}").json()
    assert run["kind"] == "robot" and run["terramech_version"] == tm.__version__
    assert run["inputs"]["robot"]["sweep"]["widths"] == [0.05, 0.1, 0.2]
    assert run["result"] == r.json()


# ----------------------------------------------------------------------------- simulate
#: a tiny 2D run (144 particles, 154 steps: under a second here)
TINY = {
    "kind": "simulate",
    "material": "norfolk-sandy-loam",
    "load": "500N",
    "slip": 0.2,
    "beta_policy": "raw",
    "radius": 0.15,
    "width": "200mm",
    "speed": 1.0,
    "dx": 0.05,
    "bed": [0.6, 0.15],
    "headroom": 0.1,
    "roll_distance": 0.1,
    "settle_time": 0.02,
    "load_time": 0.05,
    "speed_time": 0.02,
    "solver": "reference",
}


def test_simulate_job_saves_the_run_with_its_inputs(client: Any) -> None:
    r = client.post("/api/jobs", json=TINY)
    assert r.status_code == 202, r.text
    job = _wait(client, r.json()["id"], ("done", "failed"))
    assert job["status"] == "done", job
    assert job["progress"] == 1.0 and job["done"] == job["total"] == 154
    run = client.get(f"/api/runs/{job['run_id']}").json()
    assert run["kind"] == "simulate" and run["terramech_version"] == tm.__version__
    assert run["inputs"]["load"] == "500N" and run["inputs"]["soil_model"] == "drucker-prager"
    res = run["result"]
    # the size planned before queueing is the size the simulation made
    assert res["planned"]["particles"] == res["parameters"]["particles"] == 144
    assert res["planned"]["steps"] == res["parameters"]["steps"] == 154
    # the same run called directly (the numpy reference is deterministic)
    from terramech.continuum.wheel import simulate_wheel

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        direct = simulate_wheel(
            "norfolk-sandy-loam", load=500.0, slip=0.2, kind="drucker-prager",
            beta_policy="raw", radius=0.15, width=0.2, speed=1.0, dx=0.05, bed=(0.6, 0.15),
            headroom=0.1, roll_distance=0.1, settle_time=0.02, load_time=0.05,
            speed_time=0.02, solver="reference",
        )  # fmt: skip
        st = direct.steady_state()
    nt = res["steady_state"]["net_traction"]
    assert nt["mean"] == pytest.approx(float(st["net_traction"][0]), rel=1e-12)
    assert nt["unit"] == "N"
    assert res["history"]["time"][-1] == pytest.approx(float(direct.history["time"][-1]))
    assert len(res["history"]["net_traction"]) == direct.history["time"].size  # under 600
    # this short roll is not steady, and the result says so
    assert {w["category"] for w in res["warnings"]} >= {"SteadyStateWarning"}
    assert res["steady_state_reached"] is False


@pytest.mark.parametrize(
    ("limit", "value", "words"),
    [
        ("max_simulation_particles", 100, "particles of the soil bin: 144"),
        ("max_simulation_steps", 100, "time steps of the simulation: 154"),
    ],
)
def test_simulate_job_over_a_limit_is_refused(
    db_url: str, limit: str, value: int, words: str
) -> None:
    with make_client(db_url, limits=Limits(**{limit: value})) as c:
        r = c.post("/api/jobs", json=TINY)
        assert r.status_code == 422
        no_traceback(r)
        assert words in r.json()["detail"] and f"{limit} = {value}" in r.json()["detail"]
        assert c.get("/api/jobs").json() == []  # nothing was queued


def test_default_limits_refuse_an_hours_long_simulation(client: Any) -> None:
    body = {**TINY, "dx": "5mm", "roll_distance": "5m", "bed": None}
    r = client.post("/api/jobs", json=body)
    assert r.status_code == 422
    assert "max_simulation_particles = 50,000" in r.json()["detail"]


@pytest.mark.parametrize(
    ("change", "words"),
    [
        ({"radius": "-1m"}, "radius"),
        ({"dx": 0}, "dx"),
        ({"slip": 1.5}, "slip"),
        ({"load": "0N"}, "load"),
        ({"material": "moon-cheese"}, "moon-cheese"),
        ({"checkpoint": "/tmp/x.npz"}, "checkpoint"),
        ({"soil_model": "elastic"}, "soil_model"),
        ({"bed": [0.2, 0.15]}, "bed"),
        # no 2D beta calibrated against 3D for this material: refused before it is queued
        ({"beta_policy": "calibrated", "material": "decatur-clay-loam"}, "beta_policy"),
    ],
)
def test_simulate_job_bad_input(client: Any, change: dict[str, Any], words: str) -> None:
    r = client.post("/api/jobs", json={**TINY, **change})
    assert r.status_code == 422, r.text
    no_traceback(r)
    assert words in r.json()["detail"]


def test_simulate_job_cancel_is_prompt(db_url: str) -> None:
    # 1,440 particles and 4,102 steps: about a minute here, reporting every ~10 steps
    long = {**TINY, "bed": [6.0, 0.15], "roll_distance": 5.0}
    with make_client(db_url) as c:
        jid = c.post("/api/jobs", json=long).json()["id"]
        job = _wait(c, jid, ("done", "failed"), timeout=0.0)
        t0 = time.monotonic()
        while job["done"] in (None, 0) and time.monotonic() - t0 < 30:
            time.sleep(0.05)
            job = c.get(f"/api/jobs/{jid}").json()
        assert job["status"] == "running" and 0 < job["done"] < job["total"] == 4102
        assert 0 < job["progress"] < 1
        t1 = time.monotonic()
        r = c.delete(f"/api/jobs/{jid}")
        assert r.json()["cancelled"] is True and r.json()["status"] == "cancelled"
        # the one worker is free again at once: a tiny run queued after it finishes
        nxt = c.post("/api/jobs", json=TINY).json()["id"]
        done = _wait(c, nxt, ("done", "failed"), timeout=20.0)
        assert done["status"] == "done"
        assert time.monotonic() - t1 < 6.0
        final = c.get(f"/api/jobs/{jid}").json()
        assert final["status"] == "cancelled" and final["run_id"] is None


# ----------------------------------------------------------------------------- ballast
def test_ballast_refuses_a_drawbar_not_above_zero_by_its_name(client: Any) -> None:
    body = {"tractor_id": "mf5290-bias", "cone_index": "1.2MPa", "drawbar": "-5kN"}
    r = client.post("/api/tractor/ballast", json=body)
    assert r.status_code == 422
    no_traceback(r)
    assert r.json()["detail"].startswith("drawbar must be > 0 N, got -5000")


def test_jobs_page_states_the_simulation_limits(db_url: str) -> None:
    limits = Limits(max_simulation_particles=1234, max_simulation_steps=56789)
    with make_client(db_url, limits=limits) as c:
        text = c.get("/jobs").text
    assert "1,234 particles and 56,789 time steps" in text


def test_simulate_job_calibrated_beta_on_another_grid_says_so(client: Any) -> None:
    # the calibration was made at dx 20 mm; this run's 50 mm grid is outside it
    r = client.post("/api/jobs", json={**TINY, "beta_policy": "calibrated"})
    assert r.status_code == 202, r.text
    job = _wait(client, r.json()["id"], ("done", "failed"))
    assert job["status"] == "done", job
    res = client.get(f"/api/runs/{job['run_id']}").json()["result"]
    assert res["beta_policy"] == "calibrated"
    grid = [w for w in res["warnings"] if w["category"] == "OutOfRangeWarning"]
    assert grid and "dx 50 mm is outside that calibration" in grid[0]["message"]


def test_simulate_job_default_bed_planned_as_the_run_makes_it(client: Any) -> None:
    # bed left out: simulate_wheel's default bed (0.5 m x 0.5 m here: 400 particles)
    r = client.post("/api/jobs", json={**TINY, "bed": None})
    job = _wait(client, r.json()["id"], ("done", "failed"))
    assert job["status"] == "done", job
    res = client.get(f"/api/runs/{job['run_id']}").json()["result"]
    assert res["planned"]["bed"] == res["parameters"]["bed"] == [0.5, 0.5]
    assert res["planned"]["particles"] == res["parameters"]["particles"] == 400
    assert res["planned"]["steps"] == res["parameters"]["steps"] == job["total"]


def test_regression_simulate_job_defaults_size() -> None:
    # the defaults (Block's wheel, dx 20 mm, a 2 m roll as terramech simulate) fit the
    # default limits: 17,000 particles (3.4 m x 0.5 m at 10 mm spacing), 28,575 steps
    from terramech.web._simulate import SimulateJob, simulation_size

    size = simulation_size(SimulateJob(kind="simulate", load=5000.0, slip=0.2))
    assert size["bed"] == (3.4, 0.5)
    assert (size["particles"], size["steps"]) == (17_000, 28_575)
    limits = Limits()
    assert size["particles"] <= limits.max_simulation_particles
    assert size["steps"] <= limits.max_simulation_steps
