"""Ballast runs, the rigid-surface catalogue and robot sweep jobs (issue 19's leftovers)."""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import pytest
from _web_helpers import make_client, no_traceback, robot_case

from terramech import catalogue
from terramech.cli._robot import robot_case_from_dict
from terramech.vehicle.robot import robot_budget
from terramech.web._api import jsonable

BALLAST = {
    "tractor_id": "mf5290-bias",
    "cone_index": "1.2MPa",
    "drawbar": "15kN",
    "tyre_sets": False,
}


def _wait(client: Any, jid: str, timeout: float = 30.0) -> dict[str, Any]:
    t0 = time.monotonic()
    while True:
        job = client.get(f"/api/jobs/{jid}").json()
        if job["status"] in ("done", "failed", "cancelled") or time.monotonic() - t0 > timeout:
            return job  # type: ignore[no-any-return]
        time.sleep(0.05)


# ----------------------------------------------------------------------------- ballast runs
def test_ballast_save_makes_a_run_with_its_inputs_and_the_answer(client: Any) -> None:
    r = client.post("/api/tractor/ballast", json={**BALLAST, "save": True})
    assert r.status_code == 200, r.text
    rid = r.headers["x-run-id"]
    assert r.headers["location"] == f"/api/runs/{rid}"
    run = client.get(f"/api/runs/{rid}").json()
    assert run["kind"] == "ballast"
    assert run["result"] == r.json()  # exactly what was answered
    assert run["inputs"]["tractor_id"] == "mf5290-bias" and run["inputs"]["drawbar"] == "15kN"
    assert run["terramech_version"]
    listed = [x for x in client.get("/api/runs").json() if x["id"] == rid]
    assert len(listed) == 1 and listed[0]["kind"] == "ballast" and "result" not in listed[0]


def test_ballast_without_save_makes_no_run(client: Any) -> None:
    before = len(client.get("/api/runs").json())
    r = client.post("/api/tractor/ballast", json=BALLAST)
    assert r.status_code == 200 and "x-run-id" not in r.headers
    assert len(client.get("/api/runs").json()) == before


def test_ballast_refused_is_not_saved(client: Any) -> None:
    before = len(client.get("/api/runs").json())
    r = client.post("/api/tractor/ballast", json={**BALLAST, "drawbar": "-1kN", "save": True})
    assert r.status_code == 422 and "drawbar" in r.json()["detail"]
    no_traceback(r)
    r = client.post("/api/tractor/ballast", json={**BALLAST, "save": "maybe"})
    assert r.status_code == 422 and r.json()["errors"][0]["field"] == "save"
    assert len(client.get("/api/runs").json()) == before


# ----------------------------------------------------------------------------- surfaces
def test_surface_catalogue_lists_the_library_surfaces(client: Any) -> None:
    r = client.get("/api/catalogue/surfaces")
    assert r.status_code == 200
    got = r.json()
    assert [e["id"] for e in got] == catalogue.surface_ids()
    for e in got:
        s = catalogue.surface(e["id"])
        assert e["sliding_friction"] == s.sliding_friction
        assert e["peak_adhesion"] == s.peak_adhesion
        assert e["type"] == "rigid_surface" and e["source"]
    one = client.get("/api/catalogue/surfaces/wong-gravel")
    assert one.status_code == 200 and one.json()["id"] == "wong-gravel"


def test_unknown_surface_is_404_naming_the_ids(client: Any) -> None:
    r = client.get("/api/catalogue/surfaces/moon-glass")
    assert r.status_code == 404
    assert "moon-glass" in r.json()["detail"] and "wong-gravel" in r.json()["detail"]
    r = client.get("/api/catalogue/pavements")
    assert r.status_code == 404 and "surfaces" in r.json()["detail"]


def test_robot_on_a_catalogue_surface_is_the_library_budget(client: Any) -> None:
    case = robot_case()
    case.pop("sweep")
    case["terrain"] = {"surface": "wong-asphalt-concrete-dry"}
    r = client.post("/api/robot/budget", json={"robot": case})
    assert r.status_code == 200, r.text
    direct = robot_case_from_dict(case).budget().to_dict()
    assert r.json()["budget"] == jsonable(direct)


# ----------------------------------------------------------------------------- robot sweeps
def test_robot_sweep_job_is_robot_budget_at_each_point(client: Any) -> None:
    case = robot_case()
    body = {
        "kind": "sweep",
        "case": {"model": "robot", "robot": case, "slope": [0, 5, 10], "mass": ["20kg", "30kg"]},
    }
    r = client.post("/api/jobs", json=body)
    assert r.status_code == 202, r.text
    job = _wait(client, r.json()["id"])
    assert job["status"] == "done", job
    assert job["total"] == 6 and job["progress"] == 1.0
    cols = client.get(f"/api/runs/{job['run_id']}").json()["result"]["columns"]
    assert cols["slope [deg]"] == [0.0, 5.0, 10.0] * 2
    assert cols["mass [kg]"] == [20.0] * 3 + [30.0] * 3
    # each row is robot_budget called on its own at that point (an independent call)
    rc = robot_case_from_dict(case)
    for i in range(6):
        robot = rc.robot.replace(mass=cols["mass [kg]"][i])
        op = {**rc.operation, "slope": cols["slope [deg]"][i]}
        b = robot_budget(robot, rc.terrain, **op, **rc.options)
        np.testing.assert_allclose(
            cols["required_traction [N]"][i], b.required_traction, rtol=1e-12
        )
        np.testing.assert_allclose(cols["motor_power [W]"][i], b.motor_power, rtol=1e-12)


def test_robot_sweep_job_of_a_saved_robot(client: Any) -> None:
    rid = client.post("/api/robots", json=robot_case()).json()["id"]
    body = {"kind": "sweep", "case": {"model": "robot", "robot": rid, "speed": [0.2, 0.4]}}
    r = client.post("/api/jobs", json=body)
    assert r.status_code == 202, r.text
    job = _wait(client, r.json()["id"])
    assert job["status"] == "done", job
    cols = client.get(f"/api/runs/{job['run_id']}").json()["result"]["columns"]
    assert cols["speed [m s^-1]"] == [0.2, 0.4]


@pytest.mark.parametrize(
    ("robot", "status", "words"),
    [
        (None, 422, ("case.robot", "saved robot's id")),
        (7, 422, ("case.robot = 7", "robot case's fields")),
        ("nope", 404, ("no saved robot", "nope")),
        ("robots/lrv.toml", 422, ("file",)),
        ({**robot_case(), "robot": {"mass": "-3kg"}}, 422, ("mass",)),
    ],
)
def test_robot_sweep_job_refusals(
    client: Any, robot: Any, status: int, words: tuple[str, ...]
) -> None:
    case: dict[str, Any] = {"model": "robot", "slope": [0, 5]}
    if robot is not None:
        case["robot"] = robot
    r = client.post("/api/jobs", json={"kind": "sweep", "case": case})
    assert r.status_code == status, r.text
    no_traceback(r)
    for w in words:
        assert w in r.json()["detail"], r.json()["detail"]


def test_robot_sweep_job_over_the_sweep_limit(tmp_path: Any) -> None:
    from _web_helpers import Limits

    with make_client(f"sqlite:///{tmp_path / 's.db'}", limits=Limits(max_sweep_points=4)) as c:
        case = {"model": "robot", "robot": robot_case(), "slope": "0:10:1"}
        r = c.post("/api/jobs", json={"kind": "sweep", "case": case})
        assert r.status_code == 422
        assert "max_sweep_points" in r.json()["detail"] and "11" in r.json()["detail"]


# ----------------------------------------------------------------------------- simulation
def _tiny() -> dict[str, Any]:
    from test_web_robot_simulate import TINY

    return dict(TINY)


def test_cancelled_simulation_process_is_gone_at_once(db_url: str) -> None:
    import multiprocessing

    # 1,440 particles and 4,102 steps: about a minute here
    long = {**_tiny(), "bed": [6.0, 0.15], "roll_distance": 5.0}
    with make_client(db_url) as c:
        jid = c.post("/api/jobs", json=long).json()["id"]
        t0 = time.monotonic()
        while not multiprocessing.active_children() and time.monotonic() - t0 < 20:
            time.sleep(0.05)
        assert multiprocessing.active_children(), "the simulation runs in a process"
        time.sleep(0.3)
        t1 = time.monotonic()
        assert c.delete(f"/api/jobs/{jid}").json()["status"] == "cancelled"
        while multiprocessing.active_children() and time.monotonic() - t1 < 5:
            time.sleep(0.02)
        assert not multiprocessing.active_children()
        assert time.monotonic() - t1 < 2.0  # POLL_S (0.2 s) and the terminate
        assert c.get(f"/api/jobs/{jid}").json()["status"] == "cancelled"


def _tiny_size(**change: Any) -> tuple[Any, dict[str, Any]]:
    from terramech.web._limits import Limits
    from terramech.web._simulate import SimulateJob, prepare_simulation

    req = SimulateJob(**{**_tiny(), **change})
    size, _ = prepare_simulation(req, Limits())
    return req, size


def test_a_simulation_refused_in_its_process_fails_the_job_with_the_message() -> None:
    from terramech.errors import TerramechError
    from terramech.web._simulate import simulation_work

    req, size = _tiny_size()
    size = {**size, "load": -5.0}  # past the checks before queueing: refused by the run
    with pytest.raises(TerramechError, match="load"):
        simulation_work(size, req)({}, lambda done, total: None)


def test_a_simulation_process_whose_server_is_gone_ends() -> None:
    import multiprocessing

    from terramech.web._simulate import _simulation_process

    # about a minute to run whole: it ends at its first progress call
    req, size = _tiny_size(bed=[6.0, 0.15], roll_distance=5.0)
    mine, theirs = multiprocessing.Pipe(duplex=False)
    mine.close()  # the server is gone: the first progress send breaks the pipe
    t0 = time.monotonic()
    _simulation_process(size, req, theirs)  # returns (no exception, no result computed)
    assert time.monotonic() - t0 < 5.0


def test_nested_schemas_name_the_keys_a_case_file_requires(db_url: str) -> None:
    # the Robot page marks required fields from this extension; it must be the file schema's
    # own required keys (terramech.schema), not a list kept in the page
    from terramech import schema

    with make_client(db_url) as c:
        schemas = c.get("/openapi.json").json()["components"]["schemas"]
    for model, table in (("RobotFields", schema.ROBOT), ("WheelDesignSweepFields", schema.SWEEP)):
        got = schemas[model]["x-required-in-file"]
        assert got == [f.name for f in table.fields if f.required]
        assert "required" not in schemas[model]  # nested: a catalogue entry may supply them
        assert got and set(got) <= set(schemas[model]["properties"])
