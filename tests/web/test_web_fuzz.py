"""Property-based fuzzing of the JSON API from its own OpenAPI document (schemathesis).

Every operation of ``/openapi.json`` is called in-process (ASGI) with requests schemathesis
generates from the schema: valid ones (positive) and, where an operation has parameters or a
body, invalid ones (negative). The app runs with its token on (the token is sent) over a fresh
SQLite file. Checks (schemathesis names):

- ``not_a_server_error``: no 5xx, and (our own check) no traceback in any response;
- ``status_code_conformance``: every status code answered is documented;
- ``content_type_conformance``, ``response_schema_conformance``,
  ``response_headers_conformance``: the body and headers are what the document says;
- ``negative_data_rejection``: a request that violates the schema is refused with a 4xx;
- ``ignored_auth``: the same request without the token (or with a wrong one) gets 401.

Not enabled: ``positive_data_acceptance`` (a schema-valid body may still be refused by the
library with a 422, e.g. a soil the wheel sinks through, or both ``soil_id`` and ``soil``),
and the stateful checks (``use_after_free``, ``ensure_resource_availability``), which need
links between operations the document does not declare.

The default suite runs a few derandomized examples per operation (a few seconds); the slow
test runs many more. What fuzzing found is pinned by the plain tests at the end.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

schemathesis = pytest.importorskip(
    "schemathesis", reason="the fuzz tests need pip install 'terramech[test]' (schemathesis)"
)

from _web_helpers import SAND, WHEEL, make_client, no_traceback  # noqa: E402
from hypothesis import HealthCheck, Phase, given, settings  # noqa: E402
from hypothesis.errors import Unsatisfiable  # noqa: E402
from schemathesis.checks import not_a_server_error  # noqa: E402
from schemathesis.specs.openapi import checks as oc  # noqa: E402

from terramech.web import Limits, create_app  # noqa: E402

TOKEN = "fuzz-token"
AUTH = {"Authorization": f"Bearer {TOKEN}"}
# small limits: a generated request may ask for the most a limit allows
FUZZ_LIMITS = Limits(
    max_slip_points=50,
    max_curve_points=500,
    max_models=4,
    max_sweep_points=200,
    max_samples=64,
    max_measurement_rows=200,
    max_calibration_evaluations=50,
    # a generated continuum job stays a few seconds at most (the server's shutdown waits for it)
    max_simulation_particles=2_000,
    max_simulation_steps=2_000,
)


def no_traceback_check(_ctx: Any, response: Any, _case: Any) -> bool:
    """No response shows a Python traceback (the server logs them; it does not answer them)."""
    text = response.content.decode("utf-8", "replace")
    assert "Traceback (most recent call last)" not in text, "a traceback in the response"
    assert 'File "/' not in text, "a source file path in the response"
    return True


CHECKS = [
    not_a_server_error,
    no_traceback_check,
    oc.status_code_conformance,
    oc.content_type_conformance,
    oc.response_schema_conformance,
    oc.response_headers_conformance,
    oc.negative_data_rejection,
    oc.ignored_auth,
]


@pytest.fixture(scope="module")
def api(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Any]:
    """The schema of an app with its token on, over a fresh SQLite file."""
    db = tmp_path_factory.mktemp("fuzz") / "fuzz.db"
    app = create_app(db_url=f"sqlite:///{db}", token=TOKEN, limits=FUZZ_LIMITS)
    try:
        yield schemathesis.openapi.from_asgi("/openapi.json", app)
    finally:
        app.state.runner.shutdown()
        app.state.store.close()


def _has_inputs(op: Any) -> bool:
    definition = op.definition.raw
    return bool(definition.get("parameters")) or "requestBody" in definition


def fuzz(schema: Any, positive: int, negative: int) -> tuple[list[str], Counter[str]]:
    """Run every operation; the failures (one line each, with a curl to reproduce) and the
    number of requests made per operation."""
    failures: list[str] = []
    calls: Counter[str] = Counter()
    for result in schema.get_all_operations():
        op = result.ok()
        modes = [(schemathesis.GenerationMode.POSITIVE, positive)]
        if _has_inputs(op):
            modes.append((schemathesis.GenerationMode.NEGATIVE, negative))
        for mode, n in modes:
            _run_operation(op, mode, n, failures, calls)
    return failures, calls


def _run_operation(op: Any, mode: Any, n: int, failures: list[str], calls: Counter[str]) -> None:
    # no shrinking: a failure is recorded with its request, not minimised
    @settings(
        max_examples=n,
        derandomize=True,
        database=None,
        deadline=None,
        phases=[Phase.explicit, Phase.generate],
        suppress_health_check=list(HealthCheck),
    )
    @given(case=op.as_strategy(mode))
    def run(case: Any) -> None:
        calls[op.label] += 1
        try:
            case.call_and_validate(headers=AUTH, checks=CHECKS)
        except BaseExceptionGroup as group:
            for f in group.exceptions:
                title = getattr(f, "title", type(f).__name__)
                message = " ".join(str(getattr(f, "message", f)).split())[:300]
                failures.append(
                    f"{op.label} [{mode.value}] {title}: {message}\n    "
                    + case.as_curl_command(headers=AUTH)[:400]
                )
        except AssertionError as exc:
            failures.append(f"{op.label} [{mode.value}]: {exc}")

    try:
        run()
    except Unsatisfiable:
        # nothing of this operation can be made invalid (e.g. one free string in the
        # path): schemathesis gives up on negative data, which is not a failure
        assert mode is schemathesis.GenerationMode.NEGATIVE, op.label


def _report(failures: list[str]) -> str:
    head = failures[:15]
    more = f"\n... and {len(failures) - 15} more" if len(failures) > 15 else ""
    return f"{len(failures)} failure(s):\n" + "\n".join(head) + more


@pytest.mark.filterwarnings("ignore::terramech.errors.OutOfRangeWarning")  # generated soils
def test_fuzz_every_operation_a_few_examples(api: Any) -> None:
    failures, calls = fuzz(api, positive=3, negative=2)
    assert not failures, _report(failures)
    labels = [r.ok().label for r in api.get_all_operations()]
    assert len(labels) >= 40  # every route of the API is in the document (44 at writing)
    assert all(calls[label] >= 1 for label in labels), [x for x in labels if not calls[x]]


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore::terramech.errors.OutOfRangeWarning")
def test_fuzz_every_operation_deeper(api: Any) -> None:
    failures, calls = fuzz(api, positive=25, negative=15)
    print(f"\n{sum(calls.values())} requests over {len(calls)} operations")
    assert not failures, _report(failures)
    assert sum(calls.values()) > 20 * 44


# ----------------------------------------------------------------------------- what it found
@pytest.fixture(scope="module")
def tclient(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Any]:
    url = f"sqlite:///{tmp_path_factory.mktemp('fuzzfound') / 'store.db'}"
    with make_client(url, token=TOKEN) as c:
        yield c


def test_openapi_documents_the_error_body_and_codes(tclient: Any) -> None:
    """Found by fuzzing: every 422 violated the documented schema (FastAPI's
    ``{"detail": [...]}``; the server answers ``{"detail": str, "errors": [...]}``), and 401,
    404, 413, 429 and 503 were not documented."""
    doc = tclient.get("/openapi.json").json()
    error = doc["components"]["schemas"]["Error"]
    assert error["properties"]["detail"]["type"] == "string"
    assert "HTTPValidationError" not in doc["components"]["schemas"]
    assert doc["components"]["securitySchemes"]["token"]["scheme"] == "bearer"
    ref = {"$ref": "#/components/schemas/Error"}
    for path, item in doc["paths"].items():
        for method, op in item.items():
            codes = op["responses"]
            where = f"{method.upper()} {path}"
            if path.startswith("/api"):
                assert codes["401"]["content"]["application/json"]["schema"] == ref, where
                assert op["security"] == [{"token": []}], where
            if "requestBody" in op:
                for code in ("413", "422"):
                    assert codes[code]["content"]["application/json"]["schema"] == ref, where
            if "{" in path:
                assert "404" in codes, where
    assert "429" in doc["paths"]["/api/jobs"]["post"]["responses"]
    assert "503" in doc["paths"]["/healthz"]["get"]["responses"]
    # and a real 422 has that shape
    curve = {"model": "bekker", "soil": SAND, "gear": WHEEL, "load": 4e3, "slip": [0.2]}
    r = tclient.post("/api/curve", json={**curve, "slip": [2.0]}, headers=AUTH)
    assert r.status_code == 422 and isinstance(r.json()["detail"], str)
    assert "slip" in r.json()["detail"]
    r = tclient.post("/api/curve", json={**curve, "soil": {**SAND, "n": -1}}, headers=AUTH)
    assert r.status_code == 422
    body = r.json()
    assert isinstance(body["detail"], str) and "soil.n = -1" in body["detail"]
    assert all({"field", "message"} <= set(e) for e in body["errors"])


def test_a_body_that_is_not_utf8_is_a_422_naming_the_body(tclient: Any) -> None:
    """Found by fuzzing: a JSON body that is not UTF-8 was a bare 400 'There was an error
    parsing the body' (undocumented, naming nothing)."""
    for raw in (b"\x8a-d\xe9\xff\x1d\xaa", b"\xff\xfe\x00"):
        r = tclient.post(
            "/api/curve", content=raw, headers={**AUTH, "content-type": "application/json"}
        )
        assert r.status_code == 422, r.text
        no_traceback(r)
        assert r.json()["detail"].startswith("the body is not valid JSON (not UTF-8 text")
        assert r.json()["errors"][0]["field"] == "body"


@pytest.mark.parametrize(
    "raw", [b"{", b"\x8a-d\xe9\xff", b'{"model": 3}'], ids=["bad-json", "not-utf8", "invalid"]
)
def test_a_body_error_without_the_token_is_401(tclient: Any, raw: bytes) -> None:
    """FastAPI reads and validates the body before the route's token check: without the
    token, a malformed body was answered 422 (or 400), not 401."""
    r = tclient.post("/api/curve", content=raw, headers={"content-type": "application/json"})
    assert r.status_code == 401, r.text
    assert r.headers["www-authenticate"] == "Bearer"
    assert "token" in r.json()["detail"]
    wrong = {"Authorization": "Bearer nope", "content-type": "application/json"}
    assert tclient.post("/api/soils", content=raw, headers=wrong).status_code == 401


def test_a_body_error_from_another_machine_without_a_token_is_401(tmp_path: Path) -> None:
    with make_client(f"sqlite:///{tmp_path / 's.db'}", client=("10.0.0.5", 1234)) as c:
        r = c.post("/api/curve", content=b"{", headers={"content-type": "application/json"})
        assert r.status_code == 401 and "answers this machine only" in r.json()["detail"]
