"""The saved-runs library: runs renamed and annotated (PATCH /api/runs/{id}), searched,
filtered and paged (GET /api/runs?q=&kind=&model=&limit=&offset=, X-Total-Count), and the
store migrations that give runs their name and note (revision 0003) and the name's
case-folded search key (revision 0004); ``run_name`` at save time."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import sqlalchemy as sa
from _web_helpers import SAND, WHEEL, make_client, no_traceback, robot_case

from terramech.store import RUN_NAME_MAX, Store, _engine, current_revision, run_name, upgrade
from terramech.web import Limits

CURVE = {"model": "bekker", "soil": SAND, "gear": WHEEL, "load": 4000.0, "slip": [0.1, 0.3]}


@pytest.fixture
def lib(db_url: str) -> Any:
    """A client over a fresh file holding five runs, saved in this order: three Bekker
    curves and a Wong-Reece curve through the API, and a robot sweep job's run written by
    the store (as the job runner writes it)."""
    with make_client(db_url, limits=Limits(max_runs_page=3)) as c:
        ids = []
        for model in ("bekker", "bekker", "bekker", "wong_reece"):
            r = c.post("/api/curve", json={**CURVE, "model": model, "save": True})
            assert r.status_code == 200, r.text
            ids.append(r.headers["x-run-id"])
        store: Store = c.app.state.store  # type: ignore[attr-defined]
        ids.append(
            store.add_run("sweep", {"kind": "sweep", "case": {"model": "robot"}}, {}, version="t")
        )
        c.ids = ids  # type: ignore[attr-defined]
        yield c


def _names(r: Any) -> list[str]:
    return [x["name"] for x in r.json()]


# ----------------------------------------------------------------------------- names
def test_saved_runs_get_a_default_name_of_kind_and_model(lib: Any) -> None:
    r = lib.get("/api/runs")
    assert r.status_code == 200
    # newest first: the sweep, the Wong-Reece curve, the three Bekker curves
    assert _names(r) == ["sweep: robot", "curve: wong_reece", "curve: bekker"]
    assert [x["id"] for x in r.json()] == lib.ids[::-1][:3]  # limit max_runs_page = 3 here
    assert all(x["note"] is None and "result" not in x for x in r.json())


def test_run_name_defaults() -> None:
    assert run_name("curve", {"model": "bekker"}) == "curve: bekker"
    assert (
        run_name("compare", {"models": ["bekker", "wong_reece"]}) == "compare: bekker, wong_reece"
    )
    assert run_name("robot", {"robot": {"title": "rover"}}) == "robot: rover"
    assert run_name("sweep", {"case": {"title": "Two wheels", "model": "bekker"}}) == (
        "sweep: Two wheels"
    )
    robot_sweep = {"case": {"model": "robot", "robot": {"title": "rover"}}}
    assert run_name("sweep", robot_sweep) == "sweep: rover"
    assert run_name("sweep", {"case": {"model": "robot", "robot": "3f2a"}}) == "sweep: robot"
    assert run_name("ballast", {"tractor_id": "mf5290-bias"}) == "ballast: mf5290-bias"
    assert run_name("simulate", {"material": "norfolk-sandy-loam"}) == (
        "simulate: norfolk-sandy-loam"
    )
    assert run_name("curve", {}) == "curve"
    assert len(run_name("curve", {"model": "x" * 500})) == RUN_NAME_MAX


def test_rename_and_note(lib: Any) -> None:
    rid = lib.ids[1]
    r = lib.patch(f"/api/runs/{rid}", json={"name": "  Plot 3, wet loam  "})
    assert r.status_code == 200, r.text
    assert r.json()["name"] == "Plot 3, wet loam" and r.json()["note"] is None  # stripped
    r = lib.patch(f"/api/runs/{rid}", json={"note": "tyre at 1.2 bar; soil after rain"})
    assert r.json()["name"] == "Plot 3, wet loam"  # the name stays when only the note changes
    run = lib.get(f"/api/runs/{rid}").json()
    assert run["name"] == "Plot 3, wet loam"
    assert run["note"] == "tyre at 1.2 bar; soil after rain"
    assert run["inputs"]["model"] == "bekker" and run["result"]["model"] == "bekker"
    assert lib.patch(f"/api/runs/{rid}", json={"note": ""}).json()["note"] is None
    longest = "n" * RUN_NAME_MAX
    assert lib.patch(f"/api/runs/{rid}", json={"name": longest}).json()["name"] == longest


def test_rename_unknown_run_is_404(lib: Any) -> None:
    r = lib.patch("/api/runs/nope", json={"name": "x"})
    assert r.status_code == 404
    assert r.json()["detail"] == "no saved run with id 'nope'"
    no_traceback(r)


@pytest.mark.parametrize(
    ("body", "field", "words"),
    [
        ({"name": ""}, "name", "at least 1 character"),
        ({"name": "   "}, "name", "at least 1 character"),
        ({"name": "x" * (RUN_NAME_MAX + 1)}, "name", f"at most {RUN_NAME_MAX} characters"),
        ({"name": 3}, "name", "valid string"),
        ({"note": "x" * 10_001}, "note", "at most 10000 characters"),
        ({"name": "a", "colour": "red"}, "colour", "not a known key"),
        ({}, "body", "give name or note"),
        ({"name": "a\x00b"}, None, "name must not contain a NUL character"),
    ],
)
def test_rename_bad_input_is_422_naming_the_field(
    lib: Any, body: dict[str, Any], field: str | None, words: str
) -> None:
    rid = lib.ids[0]
    r = lib.patch(f"/api/runs/{rid}", json=body)
    assert r.status_code == 422, r.text
    no_traceback(r)
    if field is None:
        assert words in r.json()["detail"]
    else:
        errors = r.json()["errors"]
        assert errors[0]["field"] == field
        assert words in errors[0]["message"]
    assert lib.get(f"/api/runs/{rid}").json()["name"] == "curve: bekker"  # unchanged


def test_rename_body_not_json_is_422(lib: Any) -> None:
    r = lib.patch(
        f"/api/runs/{lib.ids[0]}", content=b"name=x", headers={"content-type": "application/json"}
    )
    assert r.status_code == 422 and r.json()["errors"][0]["field"] == "body"


# ----------------------------------------------------------------------------- search
def test_search_by_name_case_insensitive_and_literal(lib: Any) -> None:
    lib.patch(f"/api/runs/{lib.ids[0]}", json={"name": "Field 100% SAND_dry"})
    r = lib.get("/api/runs", params={"q": "sand"})
    assert _names(r) == ["Field 100% SAND_dry"] and r.headers["x-total-count"] == "1"
    assert _names(lib.get("/api/runs", params={"q": "0% s"})) == ["Field 100% SAND_dry"]
    # % and _ are plain characters, not SQL wildcards
    assert lib.get("/api/runs", params={"q": "%"}).headers["x-total-count"] == "1"
    assert lib.get("/api/runs", params={"q": "d_y"}).headers["x-total-count"] == "0"
    assert lib.get("/api/runs", params={"q": "_dry"}).headers["x-total-count"] == "1"
    # text that would be SQL if it were pasted into a query is only text
    r = lib.get("/api/runs", params={"q": "' OR 1=1 --"})
    assert r.status_code == 200 and r.json() == [] and r.headers["x-total-count"] == "0"
    assert lib.get("/api/runs").headers["x-total-count"] == "5"  # the table is intact


def test_filter_by_kind_and_model(lib: Any) -> None:
    r = lib.get("/api/runs", params={"kind": "curve"})
    assert r.headers["x-total-count"] == "4" and {x["kind"] for x in r.json()} == {"curve"}
    r = lib.get("/api/runs", params={"model": "bekker"})
    assert r.headers["x-total-count"] == "3" and [x["id"] for x in r.json()] == lib.ids[2::-1]
    r = lib.get("/api/runs", params={"model": "robot"})  # a sweep's case.model
    assert [x["id"] for x in r.json()] == [lib.ids[4]]
    r = lib.get("/api/runs", params={"kind": "sweep", "model": "bekker"})  # filters combine
    assert r.json() == [] and r.headers["x-total-count"] == "0"
    assert lib.get("/api/runs", params={"kind": "robot"}).json() == []


def test_pages_newest_first_with_total(lib: Any) -> None:
    newest_first = lib.ids[::-1]
    seen: list[str] = []
    for offset in (0, 2, 4):
        r = lib.get("/api/runs", params={"limit": 2, "offset": offset})
        assert r.status_code == 200 and r.headers["x-total-count"] == "5"
        seen += [x["id"] for x in r.json()]
    assert seen == newest_first  # every run once, in order, over three pages
    r = lib.get("/api/runs", params={"limit": 2, "offset": 6})
    assert r.json() == [] and r.headers["x-total-count"] == "5"  # past the end: empty page
    r = lib.get("/api/runs", params={"limit": 0})
    assert r.json() == [] and r.headers["x-total-count"] == "5"  # only the count


@pytest.mark.parametrize(
    ("params", "field", "allowed"),
    [
        ({"limit": 4}, "limit", {"le": "3"}),  # max_runs_page = 3 on this server
        ({"limit": -1}, "limit", {"ge": "0"}),
        ({"limit": "ten"}, "limit", None),
        ({"offset": -1}, "offset", {"ge": "0"}),
        ({"offset": 10**12}, "offset", {"le": "1000000000"}),
        ({"kind": "soil"}, "kind", None),
        ({"q": "x" * (RUN_NAME_MAX + 1)}, "q", {"max_length": str(RUN_NAME_MAX)}),
        ({"model": "m" * 65}, "model", {"max_length": "64"}),
    ],
)
def test_list_bad_parameters_are_422(
    lib: Any, params: dict[str, Any], field: str, allowed: dict[str, str] | None
) -> None:
    r = lib.get("/api/runs", params=params)
    assert r.status_code == 422, r.text
    no_traceback(r)
    err = r.json()["errors"][0]
    assert err["field"] == field
    if allowed is not None:
        assert err["allowed"] == allowed


def test_list_unknown_or_repeated_parameter_is_422(lib: Any) -> None:
    # a misspelt filter must not list every run as if it matched
    r = lib.get("/api/runs", params={"name": "plot"})
    assert r.status_code == 422
    assert r.json()["detail"].startswith("unknown query parameter 'name'")
    assert "allowed: kind, limit, model, offset, q" in r.json()["detail"]
    r = lib.get("/api/runs?q=a&q=b")
    assert r.status_code == 422 and r.json()["detail"] == "q is given 2 times; give it once"


def test_every_kind_saved_is_a_kind_listed() -> None:
    import typing

    from terramech.web._api import JobRequest
    from terramech.web._runs import RUN_KINDS

    job_kinds = {
        typing.get_args(m.model_fields["kind"].annotation)[0]
        for m in typing.get_args(typing.get_args(JobRequest)[0])
    }
    assert job_kinds | {"curve", "compare", "ballast", "robot"} == set(RUN_KINDS)


def test_list_nul_in_query_is_422(lib: Any) -> None:
    r = lib.get("/api/runs", params={"q": "a\x00"})
    assert r.status_code == 422 and "q must not contain a NUL" in r.json()["detail"]


def test_openapi_documents_the_parameters_and_the_header(lib: Any) -> None:
    doc = lib.get("/openapi.json").json()
    listing = doc["paths"]["/api/runs"]["get"]
    params = {p["name"]: p for p in listing["parameters"]}
    assert set(params) == {"q", "kind", "model", "limit", "offset"}
    assert params["limit"]["schema"]["maximum"] == 3
    assert "[runs]" in params["limit"]["description"]
    assert "X-Total-Count" in listing["responses"]["200"]["headers"]
    assert {"401", "422"} <= set(listing["responses"])
    patch = doc["paths"]["/api/runs/{rid}"]["patch"]
    assert {"401", "404", "413", "422"} <= set(patch["responses"])
    body = doc["components"]["schemas"]["RunPatch"]["properties"]
    assert "1 to 200 characters" in body["name"]["description"]


# ----------------------------------------------------------------------------- store
def _old_run(db_url: str, revision: str, kind: str, **columns: str) -> None:
    """A database at ``revision`` holding one run ``'old'`` as terramech of that revision
    wrote it (its other ``columns``: the name of revision 0003)."""
    engine = _engine(db_url)
    upgrade(engine, revision)
    row = {"id": "old", "kind": kind, "inputs": "{}", "result": "[1]",
           "created_at": "2026-01-01 00:00:00", "terramech_version": "0.9", **columns}  # fmt: skip
    with engine.begin() as conn:
        conn.execute(
            sa.text(f"INSERT INTO runs ({', '.join(row)}) VALUES (:{', :'.join(row)})"), row
        )
    engine.dispose()


def test_upgrade_from_0002_names_the_old_runs(db_url: str) -> None:
    _old_run(db_url, "0002", "robot")
    store = Store(db_url)  # opening upgrades to the newest revision
    assert store.revision() == current_revision(store.engine)
    run = store.get_run("old")
    assert run is not None and run.name == "robot" and run.note is None
    assert run.result == [1] and run.terramech_version == "0.9"
    assert store.search_runs("ROB")[1] == 1
    store.close()


def test_downgrade_to_0002_and_up_again(db_url: str, tmp_path: Path) -> None:
    store = Store(db_url)
    rid = store.add_run("curve", {"model": "bekker"}, [2], version="t", name="kept")
    store.close()
    engine = _engine(db_url)
    from alembic import command

    from terramech.store import _alembic_config

    with engine.begin() as conn:
        command.downgrade(_alembic_config(conn), "0002")
    assert current_revision(engine) == "0002"
    with engine.connect() as conn:
        cols = {r[1] for r in conn.exec_driver_sql("PRAGMA table_info(runs)")}
    assert "name" not in cols and "note" not in cols
    engine.dispose()
    store = Store(db_url)
    run = store.get_run(rid)
    assert run is not None and run.result == [2] and run.name == "curve"  # named by kind
    store.close()


def test_the_migrations_build_the_tables_the_queries_describe(db_url: str) -> None:
    """terramech.store._tables (what the queries use) and the Alembic migrations (what a
    database holds) describe the same schema: Alembic's autogenerate finds nothing to do."""
    from alembic.autogenerate import compare_metadata
    from alembic.runtime.migration import MigrationContext

    from terramech.store import metadata

    store = Store(db_url)
    with store.engine.connect() as conn:
        assert compare_metadata(MigrationContext.configure(conn), metadata) == []
    store.close()


# ----------------------------------------------------------------------------- run_name
def test_run_name_given_at_save_names_the_run(lib: Any) -> None:
    r = lib.post("/api/curve", json={**CURVE, "save": True, "run_name": "  Plot 3, after rain "})
    assert r.status_code == 200, r.text
    run = lib.get(f"/api/runs/{r.headers['x-run-id']}").json()
    assert run["name"] == "Plot 3, after rain"  # the spaces around it removed
    # the name is not an input of the computation: the inputs are what ran it
    assert "run_name" not in run["inputs"] and run["inputs"]["model"] == "bekker"
    case = {k: v for k, v in CURVE.items() if k != "model"}
    r = lib.post(
        "/api/compare", json={**case, "models": ["bekker"], "save": True, "run_name": "two"}
    )
    assert r.status_code == 200, r.text
    assert lib.get(f"/api/runs/{r.headers['x-run-id']}").json()["name"] == "two"
    # without a run_name the name is made from the inputs, as before
    r = lib.post("/api/curve", json={**CURVE, "save": True})
    assert lib.get(f"/api/runs/{r.headers['x-run-id']}").json()["name"] == "curve: bekker"


def test_run_name_on_the_ballast_and_robot_routes(lib: Any) -> None:
    ballast = {"tractor_id": "mf5290-bias", "cone_index": "1.2MPa", "drawbar": "15kN",
               "tyre_sets": False}  # fmt: skip
    for route, body, name in (
        ("/api/tractor/ballast", ballast, "MF 5290, heavy plough"),
        ("/api/robot/budget", {"robot": robot_case(), "run_sweep": False}, "rover, 10 deg"),
    ):
        r = lib.post(route, json={**body, "save": True, "run_name": name})
        assert r.status_code == 200, r.text
        run = lib.get(f"/api/runs/{r.headers['x-run-id']}").json()
        assert run["name"] == name and "run_name" not in run["inputs"]


def test_run_name_of_a_job_names_the_run_it_saves(lib: Any) -> None:
    import time

    case = {"model": "bekker", "soil": ["shibly2005-dry-sand"],
            "wheel": [{"radius": 0.5, "width": 0.3}], "load": "2kN:4kN:1kN",
            "slip": "0:0.2:0.1"}  # fmt: skip
    r = lib.post("/api/jobs", json={"kind": "sweep", "case": case, "run_name": "Löss, 3 loads"})
    assert r.status_code == 202, r.text
    t0 = time.monotonic()
    while (job := lib.get(f"/api/jobs/{r.json()['id']}").json())["status"] not in (
        "done",
        "failed",
    ):
        assert time.monotonic() - t0 < 30.0, job
        time.sleep(0.05)
    assert job["status"] == "done", job
    run = lib.get(f"/api/runs/{job['run_id']}").json()
    assert run["name"] == "Löss, 3 loads" and "run_name" not in run["inputs"]
    assert "run_name" not in job["inputs"]
    assert _names(lib.get("/api/runs", params={"q": "LÖSS"})) == ["Löss, 3 loads"]


@pytest.mark.parametrize(
    ("body", "field", "words"),
    [
        ({"save": True, "run_name": "   "}, "run_name", "at least 1 character"),
        ({"save": True, "run_name": "x" * (RUN_NAME_MAX + 1)}, "run_name", "at most 200"),
        ({"save": True, "run_name": 7}, "run_name", "valid string"),
        ({"save": True, "run_name": "a\x00b"}, "run_name", "NUL character"),
        ({"run_name": "not saved"}, None, "give it with save: true"),
    ],
)
def test_run_name_bad_input_is_422_and_saves_nothing(
    lib: Any, body: dict[str, Any], field: str | None, words: str
) -> None:
    before = lib.get("/api/runs").headers["x-total-count"]
    r = lib.post("/api/curve", json={**CURVE, **body})
    assert r.status_code == 422, r.text
    no_traceback(r)
    if field is None:
        assert "run_name" in r.json()["detail"] and words in r.json()["detail"]
    else:
        assert r.json()["errors"][0]["field"] == field
        assert words in r.json()["errors"][0]["message"]
    assert lib.get("/api/runs").headers["x-total-count"] == before


# ----------------------------------------------------------------------------- case folding
@pytest.mark.parametrize(
    ("name", "query"),
    [
        ("Äcker nach Regen", "äCKER"),  # Latin-1 letters, which SQLite's own lower() keeps
        ("Straße 4", "STRASSE"),  # a letter whose case-folding is two letters
        ("ΣΊΣΥΦΟΣ", "σίσυφος"),  # Greek, final sigma included
        ("Поле 7", "поле"),  # Cyrillic
    ],
)
def test_search_folds_case_past_ascii(lib: Any, name: str, query: str) -> None:
    rid = lib.ids[1]
    assert lib.patch(f"/api/runs/{rid}", json={"name": name}).status_code == 200
    r = lib.get("/api/runs", params={"q": query})
    assert [x["id"] for x in r.json()] == [rid] and r.headers["x-total-count"] == "1"


def test_upgrade_from_0003_keys_the_old_runs(db_url: str) -> None:
    _old_run(db_url, "0003", "curve", name="Äcker, Straße")
    store = Store(db_url)  # opening upgrades to 0004
    assert store.revision() == "0004"
    assert [r.id for r in store.search_runs("äcker, strasse")[0]] == ["old"]
    assert store.get_run("old").name == "Äcker, Straße"  # type: ignore[union-attr]
    store.close()
