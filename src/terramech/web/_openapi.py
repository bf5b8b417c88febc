"""The OpenAPI document's error responses: what the server really answers on an error.

FastAPI documents a 422 of its own shape (``{"detail": [ValidationError, ...]}``) and no
other error. This server answers every error with ``{"detail": "<one readable line>"}`` (a
validation error adds ``"errors"``: one entry per field with its value and the allowed
range), and also answers 401 (token), 404 (an unknown id in the path, in copy_from or a
saved record's id in a body), 413 (body too large), 429 (too many jobs) and 503
(``/healthz`` when the database does not answer); the ``/api`` routes need the bearer
token. Found by fuzzing the API from its schema with schemathesis (tests/web/test_web_fuzz.py):
every 422 violated the documented schema and the other codes were undocumented.
"""

from __future__ import annotations

from typing import Any

__all__ = ["document_errors"]

ERROR_SCHEMA: dict[str, Any] = {
    "title": "Error",
    "type": "object",
    "description": "An error: one readable line; a validation error also lists its fields.",
    "required": ["detail"],
    "properties": {
        "detail": {"type": "string", "description": "what is wrong, in one line"},
        "errors": {
            "type": "array",
            "description": "a validation error (422): one entry per field",
            "items": {
                "type": "object",
                "required": ["field", "message"],
                "properties": {
                    "field": {"type": "string", "description": "the field, e.g. soil.n"},
                    "message": {"type": "string", "description": "field, value and reason"},
                    "value": {"description": "the value given"},
                    "allowed": {
                        "type": "object",
                        "description": "the allowed range or values (e.g. ge, le)",
                        "additionalProperties": {"type": "string"},
                    },
                },
            },
        },
    },
}

_REF = {"$ref": "#/components/schemas/Error"}
_DESCRIPTIONS = {
    "401": "missing or wrong token (or a non-loopback client of a server without a token)",
    "404": "no such id (in the path, copy_from, or a saved record's id in the body)",
    "413": "request body too large (max_body_bytes)",
    "422": "bad input: names the field, the value and the allowed range",
    "429": "too many queued or running jobs of this client (max_jobs_per_client)",
}
_HEALTH = {
    "type": "object",
    "required": ["status", "version"],
    "properties": {"status": {"type": "string"}, "version": {"type": "string"}},
}


def _error_response(code: str) -> dict[str, Any]:
    return {"description": _DESCRIPTIONS[code], "content": {"application/json": {"schema": _REF}}}


def _amend(doc: dict[str, Any]) -> dict[str, Any]:
    components = doc.setdefault("components", {})
    components.setdefault("schemas", {})["Error"] = ERROR_SCHEMA
    components.setdefault("securitySchemes", {})["token"] = {
        "type": "http",
        "scheme": "bearer",
        "description": "the server's token (terramech serve --token or TERRAMECH_TOKEN); a "
        "server started without one answers clients on its own machine only",
    }
    for path, item in doc.get("paths", {}).items():
        for method, op in item.items():
            if not isinstance(op, dict) or "responses" not in op:
                continue
            responses = op["responses"]
            if path == "/healthz":
                responses["200"] = {
                    "description": "the server and its database answer",
                    "content": {"application/json": {"schema": _HEALTH}},
                }
                responses["503"] = {
                    "description": "the database does not answer",
                    "content": {"application/json": {"schema": _HEALTH}},
                }
                continue
            codes = []
            if path.startswith("/api"):
                codes.append("401")
                op["security"] = [{"token": []}]
            if "requestBody" in op:
                codes.append("413")
            if "requestBody" in op or op.get("parameters"):
                codes.append("422")
            names = {p.get("name") for p in op.get("parameters", [])}
            if "{" in path or "copy_from" in names or "requestBody" in op:
                codes.append("404")
            if path == "/api/jobs" and method == "post":
                codes.append("429")
            for code in codes:
                responses[code] = _error_response(code)
    schemas = doc["components"]["schemas"]
    text = repr(doc["paths"])
    for unused in ("HTTPValidationError", "ValidationError"):
        if unused in schemas and f"#/components/schemas/{unused}'" not in text:
            del schemas[unused]
    return doc


def document_errors(app: Any) -> None:
    """Make ``app.openapi()`` document the error responses this server gives."""
    plain = app.openapi

    def openapi() -> dict[str, Any]:
        if app.openapi_schema is None:
            app.openapi_schema = _amend(plain())
        return app.openapi_schema

    app.openapi = openapi
