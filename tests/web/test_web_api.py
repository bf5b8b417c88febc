"""The JSON API over a real SQLite store: every route, its answers and its error paths."""

from __future__ import annotations

import logging
from typing import Any

import numpy as np
import pytest
from _web_helpers import SAND, WHEEL, make_client, no_traceback, robot_case

import terramech as tm
from terramech import catalogue
from terramech.cli._robot import robot_case_from_dict
from terramech.vehicle.tractor import Tractor, ballast_advice, sweep
from terramech.web._api import jsonable

CURVE = {"model": "bekker", "soil": SAND, "gear": WHEEL, "load": 4000.0, "slip": [0.1, 0.3, 0.5]}


def _curve_direct(model: str = "bekker", slip: Any = (0.1, 0.3, 0.5)) -> dict[str, Any]:
    soil = tm.Soil(**{k: v for k, v in SAND.items()})
    wheel = tm.RigidWheel(radius=0.5, width=0.3)
    return jsonable(tm.traction_curve(model, wheel, soil, 4000.0, np.asarray(slip)).to_dict())


# ----------------------------------------------------------------------------- server
def test_healthz(client: Any) -> None:
    r = client.get("/healthz")
    assert r.status_code == 200
    assert r.json() == {"status": "ok", "version": tm.__version__}


def test_openapi_documents_every_route_with_units(client: Any) -> None:
    doc = client.get("/openapi.json").json()
    paths = set(doc["paths"])
    for p in (
        "/healthz",
        "/api/models",
        "/api/catalogue/{kind}",
        "/api/catalogue/{kind}/{cid}",
        "/api/curve",
        "/api/compare",
        "/api/tractor/sweep",
        "/api/tractor/ballast",
        "/api/robot/budget",
        "/api/identify",
        "/api/calibrate",
        "/api/jobs",
        "/api/jobs/{jid}",
        "/api/runs",
        "/api/runs/{rid}",
        *(f"/api/{k}" for k in ("soils", "tyres", "tractors", "robots", "measurements")),
        *(f"/api/{k}/{{rid}}" for k in ("soils", "tyres", "tractors", "robots", "measurements")),
    ):
        assert p in paths, p
    soil = doc["components"]["schemas"]["Soil"]["properties"]
    assert "[Pa]" in soil["cohesion"]["description"]
    assert "allowed > 0 and <= 3" in soil["n"]["description"]
    assert soil["n"]["exclusiveMinimum"] == 0 and soil["n"]["maximum"] == 3
    assert client.get("/docs").status_code == 404  # no page that loads scripts from a CDN
    tractor = doc["components"]["schemas"]["Tractor"]["properties"]
    assert "[N]" in tractor["weight"]["description"]


def test_every_api_route_refuses_a_query_parameter_it_does_not_take(client: Any) -> None:
    """A misspelt query parameter (?copyfrom=, ?limt=) is 422 naming it on every route,
    never ignored as if the answer had applied it; nothing is saved or deleted."""
    import re

    before = {k: len(client.get(f"/api/{k}").json()) for k in ("soils", "runs", "jobs")}
    checked = 0
    for route, operations in client.get("/openapi.json").json()["paths"].items():
        if not route.startswith("/api/"):
            continue
        path = re.sub(r"\{[^}]+\}", "x", route)
        for method in sorted(operations):
            r = client.request(method.upper(), f"{path}?bogus_param=1")
            assert r.status_code == 422, (method, route, r.text)
            no_traceback(r)
            assert "unknown query parameter 'bogus_param'" in r.json()["detail"], r.text
            checked += 1
    assert checked >= 30  # every route of the API (GET, POST, PUT, PATCH, DELETE)
    # a route's own parameters are listed; a close misspelling is suggested
    r = client.post("/api/soils?copyfrom=norfolk-sandy-loam")
    assert r.status_code == 422
    assert r.json()["detail"] == (
        "unknown query parameter 'copyfrom'; did you mean copy_from? (allowed: copy_from)"
    )
    r = client.get("/api/models?model=bekker")
    assert r.json()["detail"] == "unknown query parameter 'model': GET /api/models takes none"
    after = {k: len(client.get(f"/api/{k}").json()) for k in ("soils", "runs", "jobs")}
    assert after == before


def test_models_are_the_registry(client: Any) -> None:
    r = client.get("/api/models")
    assert r.status_code == 200
    assert [m["name"] for m in r.json()] == [m.name for m in tm.models()]
    assert all(m["reference"] for m in r.json())


# ----------------------------------------------------------------------------- catalogue
@pytest.mark.parametrize(
    ("kind", "ids"),
    [
        ("soils", catalogue.soil_ids),
        ("tyres", catalogue.tyre_ids),
        ("wheels", catalogue.wheel_ids),
        ("tractors", catalogue.tractor_ids),
        ("materials", catalogue.material_ids),
    ],
)
def test_catalogue(client: Any, kind: str, ids: Any) -> None:
    r = client.get(f"/api/catalogue/{kind}")
    assert r.status_code == 200
    assert [e["id"] for e in r.json()] == ids()
    one = client.get(f"/api/catalogue/{kind}/{ids()[0]}")
    assert one.status_code == 200 and one.json()["id"] == ids()[0]
    missing = client.get(f"/api/catalogue/{kind}/no-such-id")
    assert missing.status_code == 404
    no_traceback(missing)
    assert "no-such-id" in missing.json()["detail"] and ids()[0] in missing.json()["detail"]


def test_catalogue_entry_values(client: Any) -> None:
    got = client.get("/api/catalogue/soils/shibly2005-dry-sand").json()
    soil = catalogue.soil("shibly2005-dry-sand")
    assert got["k_phi"] == soil.k_phi and got["shear_deformation_modulus"] == 0.025


def test_unknown_catalogue(client: Any) -> None:
    r = client.get("/api/catalogue/engines")
    assert r.status_code == 404
    assert "soils, tyres, wheels, surfaces, tractors, materials" in r.json()["detail"]


# ----------------------------------------------------------------------------- records
def _tractor_fields() -> dict[str, Any]:
    from terramech.web._build import catalogue_tractor_fields

    return catalogue_tractor_fields("mf5290-bias")


def _record(kind: str) -> dict[str, Any]:
    return {
        "soils": SAND,
        "tyres": {"size": "18.4-32", "inflation_pressure": "110kPa", "name": "rear"},
        "tractors": {**_tractor_fields(), "name": "my MF"},
        "robots": robot_case(),
        "measurements": {
            "name": "rig run 1",
            "columns": {"slip": [0.1, 0.2, 0.3], "sinkage": [30.0, 32.0, None]},
            "units": {"sinkage": "mm"},
        },
    }[kind]


@pytest.mark.parametrize("kind", ["soils", "tyres", "tractors", "robots", "measurements"])
def test_crud_round_trip(client: Any, kind: str) -> None:
    data = _record(kind)
    r = client.post(f"/api/{kind}", json=data)
    assert r.status_code == 201, r.text
    rid = r.json()["id"]
    assert r.headers["location"] == f"/api/{kind}/{rid}"
    got = client.get(f"/api/{kind}/{rid}").json()
    assert got["id"] == rid and got["kind"] == kind
    for key in ("name", "title"):
        if key in data:
            assert got["data"][key] == data[key]
    assert rid in [x["id"] for x in client.get(f"/api/{kind}").json()]
    changed = {**data, "name": "renamed"} if kind != "robots" else {**data, "title": "renamed"}
    assert client.put(f"/api/{kind}/{rid}", json=changed).status_code == 200
    again = client.get(f"/api/{kind}/{rid}").json()
    assert again["name"] == "renamed"
    assert again["updated_at"] >= again["created_at"]
    assert client.delete(f"/api/{kind}/{rid}").json() == {"id": rid, "deleted": True}
    assert rid not in [x["id"] for x in client.get(f"/api/{kind}").json()]
    for method in ("get", "delete"):
        gone = getattr(client, method)(f"/api/{kind}/{rid}")
        assert gone.status_code == 404, method
        no_traceback(gone)
    assert client.put(f"/api/{kind}/{rid}", json=data).status_code == 404


def test_saved_soil_keeps_the_values(client: Any) -> None:
    rid = client.post("/api/soils", json={**SAND, "cohesion": "1.04kPa"}).json()["id"]
    got = client.get(f"/api/soils/{rid}").json()["data"]
    assert got["cohesion"] == "1.04kPa"  # as given; the library converts on use
    direct = _curve_direct()
    used = client.post("/api/curve", json={**CURVE, "soil": None, "soil_id": rid}).json()
    assert used["data"]["net_traction"] == direct["data"]["net_traction"]


@pytest.mark.parametrize(
    ("kind", "cid"),
    [("soils", "wong-lete-sand"), ("tyres", "michelin-12.5-20-xl"), ("tractors", "mf5290-radial")],
)
def test_copy_from_catalogue(client: Any, kind: str, cid: str) -> None:
    r = client.post(f"/api/{kind}", params={"copy_from": cid})
    assert r.status_code == 201, r.text
    saved = client.get(f"/api/{kind}/{r.json()['id']}").json()
    entry = client.get(f"/api/catalogue/{kind}/{cid}").json()
    assert saved["data"]["name"] == entry["name"]
    assert saved["data"]["source"] == entry["source"]


def test_copy_from_errors(client: Any) -> None:
    r = client.post("/api/soils", params={"copy_from": "no-such-soil"})
    assert r.status_code == 404 and "no-such-soil" in r.json()["detail"]
    both = client.post("/api/soils", params={"copy_from": "wong-lete-sand"}, json=SAND)
    assert both.status_code == 422 and "not both" in both.json()["detail"]
    empty = client.post("/api/soils")
    assert empty.status_code == 422 and "copy_from" in empty.json()["detail"]


def test_catalogue_is_read_only(client: Any) -> None:
    for method in ("post", "put", "delete"):
        r = getattr(client, method)("/api/catalogue/soils/wong-lete-sand")
        assert r.status_code == 405, method


@pytest.mark.parametrize(
    ("kind", "data", "words"),
    [
        ("soils", {**SAND, "n": -1}, ["n = -1", "greater than 0"]),
        ("soils", {**SAND, "n": 4}, ["n = 4", "less than or equal to 3"]),
        ("soils", {**SAND, "colour": "red"}, ["colour", "not a known key"]),
        ("soils", {k: v for k, v in SAND.items() if k != "k_phi"}, ["k_phi is required"]),
        ("soils", {**SAND, "cohesion": "-1kPa"}, ["cohesion", ">= 0", "-1000"]),
        ("soils", {**SAND, "cohesion": "1.04 bananas"}, ["cohesion", "bananas"]),
        ("tyres", {"section_width": 0.3}, ["needs", "overall_diameter"]),
        ("tyres", {"id": "no-such-tyre"}, ["no-such-tyre"]),
        ("tractors", {**_tractor_fields(), "wheelbase": -2.0}, ["wheelbase = -2.0", "0"]),
        ("measurements", {"columns": {"slip": [1.5]}}, ["slip", "1.5"]),
        ("measurements", {"columns": {"pull": [1.0]}}, ["pull"]),
    ],
)
def test_invalid_records_are_refused(client: Any, kind: str, data: Any, words: list[str]) -> None:
    before = client.get(f"/api/{kind}").json()
    r = client.post(f"/api/{kind}", json=data)
    assert r.status_code == 422, r.text
    no_traceback(r)
    for w in words:
        assert w in r.json()["detail"], (w, r.json()["detail"])
    assert client.get(f"/api/{kind}").json() == before  # nothing was saved


def test_robot_case_file_paths_refused(client: Any) -> None:
    case = robot_case()
    case["terrain"] = {"soil": "/etc/passwd"}
    r = client.post("/api/robots", json=case)
    assert r.status_code == 422 and "file path" in r.json()["detail"]
    case["terrain"] = {"soil": {"file": "soil.toml"}}
    r = client.post("/api/robots", json=case)
    assert r.status_code == 422 and "terrain.soil.file" in r.json()["detail"]
    case["terrain"] = {"soil": {"id": "wong-lete-sand", "n": 1.0}}  # id + overrides: fine
    assert client.post("/api/robots", json=case).status_code == 201


# ----------------------------------------------------------------------------- curve
def test_curve_is_the_library_curve(client: Any) -> None:
    r = client.post("/api/curve", json=CURVE)
    assert r.status_code == 200, r.text
    assert r.json() == _curve_direct()
    assert "x-run-id" not in r.headers


def test_curve_with_units_catalogue_ids_and_slip_range(client: Any) -> None:
    body = {
        "model": "wong_reece",
        "soil_id": "shibly2005-dry-sand",
        "gear": {"kind": "rigid_wheel", "radius": "500mm", "width": "30cm"},
        "load": "4kN",
        "slip": "-0.5:0.9:0.05",
    }
    got = client.post("/api/curve", json=body).json()
    case = tm.casefile.default_case()  # the packaged default case is this very case
    assert got["data"]["net_traction"] == jsonable(case.run().to_dict())["data"]["net_traction"]


def test_curve_tyre_gear_and_load_family(client: Any) -> None:
    body = {
        "model": "shmulevich_osetinsky",
        "soil_id": "shmulevich2003-tilled",
        "gear": {"kind": "tyre", "id": "michelin-12.5-20-xl", "inflation_pressure": "1.4bar"},
        "load": ["3.53kN", "5kN"],
        "slip": [0.1, 0.2],
    }
    got = client.post("/api/curve", json=body)
    assert got.status_code == 200, got.text
    tyre = catalogue.tyre("michelin-12.5-20-xl", inflation_pressure=1.4e5)
    direct = tm.traction_curve(
        "shmulevich_osetinsky",
        tyre,
        catalogue.soil("shmulevich2003-tilled"),
        np.array([3530.0, 5000.0])[:, None],
        np.array([0.1, 0.2]),
    )
    assert got.json()["data"]["net_traction"] == jsonable(direct.to_dict())["data"]["net_traction"]


def test_curve_saved_as_a_run(client: Any) -> None:
    r = client.post("/api/curve", json={**CURVE, "save": True})
    rid = r.headers["x-run-id"]
    run = client.get(f"/api/runs/{rid}").json()
    assert run["kind"] == "curve" and run["terramech_version"] == tm.__version__
    assert run["inputs"]["soil"] == SAND and run["inputs"]["load"] == 4000.0
    assert run["result"] == r.json()
    listed = client.get("/api/runs").json()
    assert listed[0]["id"] == rid and "result" not in listed[0]  # newest first
    assert client.delete(f"/api/runs/{rid}").status_code == 200
    assert client.get(f"/api/runs/{rid}").status_code == 404
    assert client.delete(f"/api/runs/{rid}").status_code == 404


def test_curve_with_a_measurement_set(client: Any) -> None:
    direct = _curve_direct()
    # the model's own values as "measurements": every statistic of a perfect agreement
    mid = client.post(
        "/api/measurements",
        json={"columns": {"slip": [0.1, 0.3, 0.5], "net_traction": direct["data"]["net_traction"]}},
    ).json()["id"]
    got = client.post("/api/curve", json={**CURVE, "measurement_id": mid}).json()
    assert got["curve"] == direct
    stats = got["measured"]["net_traction"]["comparison"]
    assert stats["rmse"] == pytest.approx(0.0, abs=1e-9)
    assert stats["mean_relative_error"] == pytest.approx(0.0, abs=1e-12)
    missing = client.post("/api/curve", json={**CURVE, "measurement_id": "nope"})
    assert missing.status_code == 404


@pytest.mark.parametrize(
    ("change", "status", "words"),
    [
        ({"slip": [0.1, 1.5]}, 422, ["slip", "1.5", "1"]),
        ({"model": "no_such_model"}, 422, ["no_such_model", "bekker"]),
        ({"model": "continuum"}, 422, ["terramech simulate"]),
        ({"load": -5.0}, 422, ["load", "-5"]),
        ({"load": "4 parsecs"}, 422, ["parsecs"]),
        ({"options": {"bulldozing": "maybe"}}, 422, ["bulldozing"]),
        ({"options": {"warp_speed": 9}}, 422, ["warp_speed"]),
        ({"soil": None}, 422, ["soil_id", "soil"]),
        ({"soil_id": "wong-lete-sand"}, 422, ["soil_id", "one of them"]),
        ({"soil": None, "soil_id": "no-such-soil"}, 422, ["no-such-soil"]),
        ({"soil": None, "soil_id": "../../etc/passwd"}, 422, ["file path"]),
        ({"soil": None, "soil_id": "my.toml"}, 422, ["file path"]),
        ({"gear": {"kind": "hovercraft"}}, 422, ["gear", "hovercraft"]),
        ({"gear": {"kind": "rigid_wheel", "radius": 0, "width": 0.3}}, 422, ["radius", "0"]),
        ({"gear": None, "gear_id": "no-such-tyre"}, 422, ["no-such-tyre", "michelin"]),
        ({"soil": {**SAND, "k_phi": None, "n": "x"}}, 422, ["soil.n", "'x'"]),
        (
            {"soil": {k: v for k, v in SAND.items() if k != "shear_deformation_modulus"}},
            422,
            ["shear_deformation_modulus", "bekker"],
        ),
    ],
)
def test_curve_errors(client: Any, change: dict[str, Any], status: int, words: list[str]) -> None:
    body = {**CURVE, **change}
    body = {k: v for k, v in body.items() if v is not None}
    r = client.post("/api/curve", json=body)
    assert r.status_code == status, r.text
    no_traceback(r)
    for w in words:
        assert w in r.json()["detail"], (w, r.json()["detail"])


def test_curve_validation_error_lists_field_value_and_range(client: Any) -> None:
    r = client.post("/api/curve", json={**CURVE, "soil": {**SAND, "friction_angle": 95}})
    (err,) = r.json()["errors"]
    assert err["field"] == "soil.friction_angle"
    assert err["value"] == 95
    assert err["allowed"] == {"lt": "90.0"}


def test_load_the_soil_cannot_carry(client: Any) -> None:
    soft = {**SAND, "k_c": 10.0, "k_phi": 1000.0, "cohesion": 0.0}
    small = {"kind": "rigid_wheel", "radius": 0.1, "width": 0.05}
    r = client.post("/api/curve", json={**CURVE, "soil": soft, "gear": small, "load": 5e4})
    assert r.status_code == 422
    no_traceback(r)
    assert "load" in r.json()["detail"] or "sink" in r.json()["detail"]


def test_internal_errors_are_json_without_traceback(
    db_url: str, caplog: pytest.LogCaptureFixture
) -> None:
    with make_client(db_url) as c:

        def broken() -> None:
            raise RuntimeError("a bug")

        c.app.add_api_route("/api/broken", broken)  # type: ignore[attr-defined]
        with caplog.at_level(logging.ERROR, logger="terramech.web"):
            r = c.get("/api/broken")
    assert r.status_code == 500
    assert r.json() == {"detail": "internal error (logged by the server)"}
    assert "a bug" not in r.text
    assert any("a bug" in (rec.exc_text or "") for rec in caplog.records)  # logged


# ----------------------------------------------------------------------------- compare
def test_compare_default_models(client: Any) -> None:
    body = {"soil": SAND, "gear": WHEEL, "load": 4000.0, "slip": [0.1, 0.3]}
    got = client.post("/api/compare", json=body).json()
    expected = [
        m.name
        for m in tm.models()
        if m.name != "continuum" and tm.RigidWheel in m.running_gear and tm.Soil in m.terrain
    ]
    assert sorted([*got["models"], *got["skipped"]]) == sorted(expected)
    assert got["models"]["bekker"] == _curve_direct(slip=(0.1, 0.3))


def test_compare_named_models_with_options(client: Any) -> None:
    body = {
        "soil": SAND,
        "gear": WHEEL,
        "load": 4000.0,
        "slip": [0.1, 0.3],
        "models": ["bekker", "wong_reece"],
        "options": {"wong_reece": {"c1": 0.3}},
        "save": True,
    }
    r = client.post("/api/compare", json=body)
    assert list(r.json()["models"]) == ["bekker", "wong_reece"]
    assert r.json()["models"]["wong_reece"]["parameters"]["options"]["c1"] == 0.3
    assert client.get(f"/api/runs/{r.headers['x-run-id']}").json()["kind"] == "compare"


def test_compare_errors(client: Any) -> None:
    base = {"soil": SAND, "gear": WHEEL, "load": 4000.0}
    r = client.post("/api/compare", json={**base, "models": ["bekker", "nope"]})
    assert r.status_code == 422 and "nope" in r.json()["detail"]
    r = client.post("/api/compare", json={**base, "options": {"brixius": {}}})
    assert r.status_code == 422 and "brixius" in r.json()["detail"]
    no_k = {k: v for k, v in SAND.items() if k != "shear_deformation_modulus"}
    r = client.post("/api/compare", json={**base, "soil": no_k, "models": ["bekker"]})
    assert r.status_code == 422 and "shear_deformation_modulus" in r.json()["detail"]


# ----------------------------------------------------------------------------- tractor
def test_tractor_sweep_is_the_library_sweep(client: Any) -> None:
    r = client.post(
        "/api/tractor/sweep", json={"tractor_id": "mf5290-bias", "cone_index": "1.2MPa"}
    )
    assert r.status_code == 200, r.text
    direct = sweep(Tractor.from_catalogue("mf5290-bias"), 1.2e6, step=500.0)
    assert r.json()["sweep"] == jsonable(direct.state.to_dict())
    assert r.json()["stop_reason"] == direct.stop_reason


def test_tractor_sweep_of_a_saved_tractor(client: Any) -> None:
    tid = client.post("/api/tractors", params={"copy_from": "mf5290-bias"}).json()["id"]
    saved = client.post("/api/tractor/sweep", json={"tractor_id": tid, "cone_index": 1.2e6})
    cat = client.post("/api/tractor/sweep", json={"tractor_id": "mf5290-bias", "cone_index": 1.2e6})
    assert saved.json()["sweep"] == cat.json()["sweep"]


def test_tractor_errors(client: Any) -> None:
    r = client.post("/api/tractor/sweep", json={"tractor_id": "nope", "cone_index": 1.2e6})
    assert r.status_code == 422 and "mf5290-bias" in r.json()["detail"]
    r = client.post("/api/tractor/sweep", json={"tractor_id": "mf5290-bias"})
    assert r.status_code == 422 and "cone_index is required" in r.json()["detail"]
    r = client.post(
        "/api/tractor/sweep", json={"tractor_id": "mf5290-bias", "cone_index": 1e6, "step": 0}
    )
    assert r.status_code == 422 and "step" in r.json()["detail"]
    r = client.post(
        "/api/tractor/sweep",
        json={"tractor_id": "mf5290-bias", "cone_index": 1e6, "pressure": "xx"},
    )
    assert r.status_code == 422 and "xx" in r.json()["detail"]
    no_traceback(r)


def test_ballast_is_the_library_advice(client: Any) -> None:
    body = {
        "tractor_id": "mf5290-bias",
        "cone_index": "1.2MPa",
        "drawbar": "15kN",
        "tyre_sets": False,
    }
    r = client.post("/api/tractor/ballast", json=body)
    assert r.status_code == 200, r.text
    tr = Tractor.from_catalogue("mf5290-bias")
    direct = ballast_advice(
        tr,
        1.2e6,
        15e3,
        pressure_settings=catalogue.tractor("mf5290-bias")["pressure_settings"],
        tyre_sets=False,
    )
    assert r.json() == jsonable(direct.to_dict())
    bad = client.post("/api/tractor/ballast", json={**body, "ballast_step": "-1kg"})
    assert bad.status_code == 422 and "ballast_step" in bad.json()["detail"]


# ----------------------------------------------------------------------------- robot
def test_robot_budget(client: Any) -> None:
    case = robot_case()
    direct = jsonable(robot_case_from_dict(case).budget().to_dict())
    r = client.post("/api/robot/budget", json={"robot": case})
    assert r.status_code == 200, r.text
    assert r.json()["budget"] == direct
    rid = client.post("/api/robots", json=case).json()["id"]
    assert client.post("/api/robot/budget", json={"robot_id": rid}).json()["budget"] == direct
    missing = client.post("/api/robot/budget", json={"robot_id": "nope"})
    assert missing.status_code == 404
    bad = client.post("/api/robot/budget", json={"robot": {**case, "robot": {"mass": -1}}})
    assert bad.status_code == 422 and "mass" in bad.json()["detail"]


# ----------------------------------------------------------------------------- analysis
def test_identify_bevameter_recovers_known_values(client: Any) -> None:
    # readings of Bekker's law p = (k_c / b + k_phi) z^n with k_c = 1 kN m^-2.1,
    # k_phi = 1.5 MN m^-3.1, n = 1.1 on two plates; the fit must give them back
    k_c, k_phi, n = 1.0e3, 1.5e6, 1.1
    b, z = np.meshgrid([0.05, 0.1], np.linspace(0.01, 0.05, 6))
    p = (k_c / b + k_phi) * z**n
    data = {
        "plate_width": b.ravel().tolist(),
        "sinkage": z.ravel().tolist(),
        "pressure": p.ravel().tolist(),
    }
    r = client.post("/api/identify", json={"kind": "bevameter", "data": data})
    assert r.status_code == 200, r.text
    est = r.json()["estimates"]
    assert est["k_c"]["estimate"] == pytest.approx(k_c, rel=1e-6)
    assert est["k_phi"]["estimate"] == pytest.approx(k_phi, rel=1e-6)
    assert est["n"]["estimate"] == pytest.approx(n, rel=1e-6)


def test_identify_shear_and_cone_errors(client: Any) -> None:
    r = client.post("/api/identify", json={"kind": "shear", "data": {"displacement": [0.1]}})
    assert r.status_code == 422
    no_traceback(r)
    r = client.post("/api/identify", json={"kind": "sonar", "data": {}})
    assert r.status_code == 422 and "kind" in r.json()["detail"]
    r = client.post(
        "/api/identify", json={"kind": "cone", "data": {"depth": [0.1, 0.2]}, "coverage": 1.5}
    )
    assert r.status_code == 422 and "coverage = 1.5" in r.json()["detail"]


def test_calibrate_recovers_a_planted_k_phi(client: Any) -> None:
    # "measurements" computed with k_phi = 2.0e6; the calibration starts from 1.53e6
    truth = tm.Soil(**{**SAND, "k_phi": 2.0e6})
    slip = np.linspace(0.05, 0.6, 8)
    curve = tm.traction_curve("bekker", tm.RigidWheel(radius=0.5, width=0.3), truth, 4000.0, slip)
    measured = {"columns": {"slip": slip.tolist(), "sinkage": curve.sinkage.tolist()}}
    body = {
        "model": "bekker",
        "soil": SAND,
        "gear": WHEEL,
        "load": 4000.0,
        "measured": measured,
        "fit": ["k_phi"],
    }
    r = client.post("/api/calibrate", json=body)
    assert r.status_code == 200, r.text
    assert r.json()["parameters"]["k_phi"]["estimate"] == pytest.approx(2.0e6, rel=1e-4)
    mid = client.post("/api/measurements", json=measured).json()["id"]
    body2 = {**body, "measured": None, "measurement_id": mid}
    r2 = client.post("/api/calibrate", json={k: v for k, v in body2.items() if v is not None})
    assert r2.json()["parameters"]["k_phi"]["estimate"] == pytest.approx(2.0e6, rel=1e-4)


def test_calibrate_errors(client: Any) -> None:
    body = {"model": "bekker", "soil": SAND, "gear": WHEEL, "load": 4000.0, "fit": ["k_phi"]}
    r = client.post("/api/calibrate", json=body)
    assert r.status_code == 422 and "measurement_id" in r.json()["detail"]
    r = client.post(
        "/api/calibrate",
        json={
            **body,
            "measured": {"columns": {"slip": [0.1, 0.2], "sinkage": [0.01, 0.02]}},
            "fit": ["flux_capacitance"],
        },
    )
    assert r.status_code == 422 and "flux_capacitance" in r.json()["detail"]
    no_traceback(r)


def test_body_that_is_not_json(client: Any) -> None:
    headers = {"content-type": "application/json"}
    r = client.post("/api/curve", content="not json", headers=headers)
    assert r.status_code == 422
    assert r.json()["detail"].startswith("the body is not valid JSON")
    r = client.post("/api/curve", content="[1, 2]", headers=headers)
    assert r.status_code == 422 and "body = [1, 2]" in r.json()["detail"]
    # JSON's NaN and Infinity extensions reach the library's checks, never a model
    nan = '{"model": "bekker", "soil_id": "shibly2005-dry-sand", "gear_id": "lunokhod-1-wheel"'
    r = client.post("/api/curve", content=nan + ', "load": NaN}', headers=headers)
    assert r.status_code == 422 and "load must be a finite number" in r.json()["detail"]
    r = client.post(
        "/api/soils",
        content='{"k_c": 990, "k_phi": Infinity, "n": 1.1, "cohesion": 1040, "friction_angle": 28}',
        headers=headers,
    )
    assert r.status_code == 422 and "k_phi must be finite" in r.json()["detail"]


# ----------------------------------------------------------------------------- fuzzing
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

_number = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False, width=32),
    st.integers(-10, 10),
    st.sampled_from(["1kPa", "5 bananas", "", "-3mm", "1e999 N"]),
    st.none(),
)


@settings(
    max_examples=40,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(
    soil=st.fixed_dictionaries(
        {
            k: _number
            for k in (
                "k_c",
                "k_phi",
                "n",
                "cohesion",
                "friction_angle",
                "shear_deformation_modulus",
            )
        }
    ),
    radius=_number,
    width=_number,
    load=_number,
    slip=st.one_of(
        st.none(),
        st.lists(st.floats(-5, 5, width=32), max_size=5),
        st.sampled_from(["0:1:0.1", "1:0:0.1", "a:b:c", "0:0.5:0"]),
    ),
    model=st.sampled_from(["bekker", "wong_reece", "rigid_on_soft", "brixius", "nope"]),
)
def test_fuzz_curve_never_500(
    client: Any, soil: Any, radius: Any, width: Any, load: Any, slip: Any, model: str
) -> None:
    body = {
        "model": model,
        "soil": {k: v for k, v in soil.items() if v is not None},
        "gear": {"kind": "rigid_wheel", "radius": radius, "width": width},
        "load": load,
        "slip": slip,
    }
    r = client.post("/api/curve", json=body)
    assert r.status_code in (200, 422), r.text
    if r.status_code == 422:
        no_traceback(r)
