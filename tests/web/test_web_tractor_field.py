"""A tractor on tyres of the user's library ("user:<id>"), a tractor's drawbar sweep compared
with field data (``measured``/``measurement_id`` of POST /api/tractor/sweep), and measurement
sets uploaded as CSV (POST /api/measurements/csv)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from _web_helpers import no_traceback

CSV = "text/csv"


def _user_tyre(client: Any, catalogue_id: str, **changes: Any) -> str:
    fields = client.get(f"/api/catalogue/tyres/{catalogue_id}").json()
    rid = client.post("/api/tyres", params={"copy_from": catalogue_id}).json()["id"]
    if changes:
        rec = client.get(f"/api/tyres/{rid}").json()["data"]
        assert client.put(f"/api/tyres/{rid}", json={**rec, **changes}).status_code == 200
    assert fields["id"] == catalogue_id
    return str(rid)


def _sweep(client: Any, **body: Any) -> Any:
    return client.post(
        "/api/tractor/sweep",
        json={"tractor_id": "mf5290-bias", "cone_index": "1.2MPa", "step": "2kN", **body},
    )


# ----------------------------------------------------------------------------- user tyres
def test_a_copy_of_the_tractors_own_tyre_gives_the_same_sweep(client: Any) -> None:
    """The same tyre from the user's library: the same sweep as the catalogue's (the
    tractor's pressure settings set the inflation in both)."""
    tr = client.get("/api/catalogue/tractors/mf5290-bias").json()
    rear = _user_tyre(client, tr["rear_tyre"])
    base = _sweep(client).json()
    mine = _sweep(client, rear_tyre=f"user:{rear}")
    assert mine.status_code == 200, mine.text
    assert mine.json()["sweep"]["data"] == base["sweep"]["data"]


def test_another_user_tyre_changes_the_sweep_and_is_named(client: Any) -> None:
    rear = _user_tyre(client, "pirelli-tm700-510-70r32", name="Our radial rear")
    base = _sweep(client).json()
    r = _sweep(client, rear_tyre=f"user:{rear}")
    assert r.status_code == 200, r.text
    assert r.json()["tyres"]["rear"] == "Our radial rear"
    assert r.json()["sweep"]["data"]["rear_slip"] != base["sweep"]["data"]["rear_slip"]


def test_saved_tractor_on_user_tyres_is_saved_and_sweeps(client: Any) -> None:
    front = _user_tyre(client, "pirelli-tm200-14.9r24")
    rear = _user_tyre(client, "pirelli-tm700-510-70r32")
    fields = client.get("/api/catalogue/tractors/mf5290-radial").json()
    for k in ("id", "source"):
        fields.pop(k, None)
    fields.update(name="MF on my tyres", front_tyre=f"user:{front}", rear_tyre=f"user:{rear}")
    saved = client.post("/api/tractors", json=fields)
    assert saved.status_code == 201, saved.text
    tid = saved.json()["id"]
    mine = client.post(
        "/api/tractor/sweep", json={"tractor_id": tid, "cone_index": "1.2MPa", "step": "2kN"}
    )
    cat = client.post(
        "/api/tractor/sweep",
        json={"tractor_id": "mf5290-radial", "cone_index": "1.2MPa", "step": "2kN"},
    )
    assert mine.status_code == 200, mine.text
    # the catalogue tractor's tyres are these two catalogue tyres: the same machine
    assert mine.json()["sweep"]["data"] == cat.json()["sweep"]["data"]
    # the tyre deleted: the tractor no longer builds, and says why
    assert client.delete(f"/api/tyres/{rear}").status_code == 200
    gone = client.post("/api/tractor/sweep", json={"tractor_id": tid, "cone_index": "1.2MPa"})
    assert gone.status_code == 422
    assert f"user:{rear}" in gone.json()["detail"] and "no saved tyre" in gone.json()["detail"]


@pytest.mark.parametrize("ref", ["user:nope", "user:", "no-such-tyre"])
def test_unknown_tyre_of_a_tractor_is_refused(client: Any, ref: str) -> None:
    fields = client.get("/api/catalogue/tractors/mf5290-bias").json()
    fields.pop("source", None)
    fields.pop("id", None)
    r = client.post("/api/tractors", json={**fields, "rear_tyre": ref})
    assert r.status_code == 422
    no_traceback(r)
    assert ref in r.json()["detail"] or "no-such-tyre" in r.json()["detail"]
    r = _sweep(client, front_tyre=ref)
    assert r.status_code == 422
    no_traceback(r)


def test_openapi_says_a_tractor_takes_user_tyres(client: Any) -> None:
    doc = client.get("/openapi.json").json()["components"]["schemas"]
    assert "user:<id>" in doc["Tractor"]["properties"]["rear_tyre"]["description"]
    assert "user:<id>" in doc["TractorSweepRequest"]["properties"]["front_tyre"]["description"]


# ----------------------------------------------------------------------------- field data
def _field_points(client: Any, k: float) -> tuple[list[float], list[float]]:
    """Synthetic field data with a KNOWN adjustment factor: the model's own drawbar force at
    four rear slips, computed directly by the library with K = ``k``."""
    from terramech.vehicle.tractor import Tractor, solve_at_rear_slip

    tr = Tractor.from_catalogue("mf5290-bias")
    slips = np.array([0.06, 0.1, 0.14, 0.2])
    st = solve_at_rear_slip(tr, slips, 1.2e6, adjustment_factor=k)
    return slips.tolist(), np.asarray(st.drawbar_force, dtype=float).tolist()


def test_field_data_made_with_a_known_k_are_identical_and_give_that_k(client: Any) -> None:
    slips, forces = _field_points(client, 0.8)
    measured = {"columns": {"rear_slip": slips, "drawbar_force": forces}, "name": "synthetic"}
    # predicted with the same K: identical; the fitted K is the one the data were made with
    r = _sweep(client, adjustment_factor=0.8, measured=measured)
    assert r.status_code == 200, r.text
    m = r.json()["measured"]
    assert m["n"] == 4
    assert m["observed"] == pytest.approx(forces)
    assert m["predicted"] == pytest.approx(forces, rel=1e-6)
    assert m["comparison"]["mean_relative_error"] == pytest.approx(0.0, abs=1e-6)
    assert m["calibrated_k"]["estimate"] == pytest.approx(0.8, rel=1e-3)
    # predicted with K = 1: the prediction is too high, by hand: MRE = mean(|p - o| / o)
    r1 = _sweep(client, measured=measured).json()["measured"]
    p, o = np.array(r1["predicted"]), np.array(forces)
    assert np.all(p > o)
    assert r1["comparison"]["mean_relative_error"] == pytest.approx(np.mean(np.abs(p - o) / o))
    assert r1["comparison"]["rmse"] == pytest.approx(np.sqrt(np.mean((p - o) ** 2)))
    assert r1["identity_test"]["identical"] is False
    assert r1["calibrated_k"]["estimate"] == pytest.approx(0.8, rel=1e-3)


def test_field_data_from_a_csv_upload_by_id(client: Any) -> None:
    slips, forces = _field_points(client, 1.0)
    rows = "\n".join(f"{100 * s:g},{f / 1e3:.6f}" for s, f in zip(slips, forces, strict=True))
    csv = f"# drawbar test, plot 3\nrear_slip [%],drawbar_force [kN]\n{rows}\n,\n"
    up = client.post(
        "/api/measurements/csv",
        content=csv.replace("\n,\n", "\n"),
        headers={"content-type": CSV},
        params={"name": "plot 3"},
    )
    assert up.status_code == 201, up.text
    assert up.json()["columns"] == ["rear_slip", "drawbar_force"] and up.json()["rows"] == 4
    rec = client.get(f"/api/measurements/{up.json()['id']}").json()
    assert rec["name"] == "plot 3" and "plot 3" in rec["data"]["notes"]
    assert rec["data"]["columns"]["rear_slip"] == pytest.approx(slips)  # % -> fraction
    assert rec["data"]["columns"]["drawbar_force"] == pytest.approx(forces, rel=1e-6)  # kN -> N
    r = _sweep(client, measurement_id=up.json()["id"])
    assert r.status_code == 200, r.text
    assert r.json()["measured"]["identity_test"]["identical"] is True


def test_field_data_errors(client: Any) -> None:
    wheel_data = {"columns": {"slip": [0.1, 0.2, 0.3], "net_traction": [1.0, 2.0, 3.0]}}
    r = _sweep(client, measured=wheel_data)
    assert r.status_code == 422 and "rear_slip" in r.json()["detail"]
    two = {"columns": {"rear_slip": [0.1, 0.2], "drawbar_force": [1e4, 2e4]}}
    r = _sweep(client, measured=two)
    assert r.status_code == 422 and "at least 3" in r.json()["detail"]
    r = _sweep(client, measured=two, measurement_id="x")
    assert r.status_code == 422 and "not both" in r.json()["detail"]
    r = _sweep(client, measurement_id="no-such-set")
    assert r.status_code == 404
    no_traceback(r)


def test_csv_upload_errors(client: Any) -> None:
    def post(text: str, ctype: str = CSV, **params: Any) -> Any:
        return client.post(
            "/api/measurements/csv", content=text, headers={"content-type": ctype}, params=params
        )

    r = post("slip,net_traction\n0.1,3\n")  # a force without its unit
    assert r.status_code == 422 and "net_traction" in r.json()["detail"]
    r = post("slip [-],wheelspin [N]\n0.1,3\n")
    assert r.status_code == 422 and "wheelspin" in r.json()["detail"]
    r = post("slip [-],net_traction [mm]\n0.1,3\n")
    assert r.status_code == 422 and "mm" in r.json()["detail"]
    r = post("slip [%],net_traction [N]\n10,abc\n")
    assert r.status_code == 422 and "abc" in r.json()["detail"]
    r = post("net_traction [N]\n3\n", require=["slip"])
    assert r.status_code == 422 and "slip" in r.json()["detail"]
    r = post("slip [-]\n0.1\n", ctype="application/json")
    assert r.status_code == 422 and "text/csv" in r.json()["detail"]
    r = client.post(
        "/api/measurements/csv", content=b"slip [-]\n\xff\n", headers={"content-type": CSV}
    )
    assert r.status_code == 422 and "UTF-8" in r.json()["detail"]
    for resp in (r,):
        no_traceback(resp)


def test_csv_upload_row_limit() -> None:
    from _web_helpers import Limits, make_client

    with make_client("sqlite://", limits=Limits(max_measurement_rows=3)) as c:
        text = "slip [-],net_traction [N]\n" + "\n".join(f"0.{i},{i}" for i in range(1, 6))
        r = c.post("/api/measurements/csv", content=text, headers={"content-type": CSV})
        assert r.status_code == 422 and "max_measurement_rows" in r.json()["detail"]
