"""``terramech serve``: the JSON API on uvicorn (interface layer; see docs/web.md)."""

from __future__ import annotations

import ipaddress
import os
from typing import Annotated

import typer

from terramech.cli._app import PROG, app
from terramech.errors import ParameterError

__all__ = ["check_bind", "serve_command"]


def _loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def check_bind(host: str, token: str | None, no_auth: bool) -> None:
    """Refuse to serve other machines without a token (or an explicit ``--no-auth``)."""
    if token is not None and no_auth:
        raise ParameterError("give --token or --no-auth, not both")
    if token is not None and not token.strip():
        raise ParameterError("--token must not be empty")
    if not _loopback(host) and token is None and not no_auth:
        raise ParameterError(
            f"--host {host} serves other machines: give --token T (or set TERRAMECH_TOKEN) "
            "so that every /api request must carry 'Authorization: Bearer T', or say "
            "--no-auth to serve without one"
        )


def _limits(items: list[str] | None) -> dict[str, int]:
    out: dict[str, int] = {}
    for text in items or []:
        key, sep, value = text.partition("=")
        if not sep:
            raise ParameterError(f"--limit takes NAME=N, got {text!r}")
        try:
            out[key.strip()] = int(value)
        except ValueError:
            raise ParameterError(
                f"--limit {key.strip()} must be an integer, got {value!r}"
            ) from None
    return out


@app.command("serve")
def serve_command(
    host: Annotated[
        str,
        typer.Option(
            "--host", metavar="ADDRESS", help="Address to bind; other than loopback needs --token."
        ),
    ] = "127.0.0.1",
    port: Annotated[
        int, typer.Option("--port", metavar="PORT", min=0, max=65535, help="TCP port.")
    ] = 8000,
    db: Annotated[
        str | None,
        typer.Option(
            "--db",
            metavar="URL",
            help="SQLAlchemy URL of the store (sqlite:///path.db, postgresql+psycopg://...); "
            "default: terramech.db in the user's data directory.",
        ),
    ] = None,
    token: Annotated[
        str | None,
        typer.Option(
            "--token",
            metavar="T",
            envvar="TERRAMECH_TOKEN",
            show_envvar=True,
            help="Every /api request must send 'Authorization: Bearer T'.",
        ),
    ] = None,
    no_auth: Annotated[
        bool, typer.Option("--no-auth", help="Serve other machines without a token.")
    ] = False,
    limit: Annotated[
        list[str] | None,
        typer.Option(
            "--limit",
            metavar="NAME=N",
            help="Change a limit (repeatable): max_body_bytes, max_slip_points, "
            "max_curve_points, max_models, max_sweep_points, max_samples, "
            "max_measurement_rows, max_jobs_per_client, max_calibration_evaluations, "
            "max_simulation_particles, max_simulation_steps, max_runs_page, job_workers.",
        ),
    ] = None,
) -> None:
    """Serve the JSON API (FastAPI on uvicorn); its OpenAPI document is at /openapi.json."""
    check_bind(host, token, no_auth)
    try:
        import uvicorn

        from terramech.web import Limits, create_app
    except ImportError as exc:
        raise ParameterError(
            f"terramech serve needs the web extra ({exc.name or exc}): pip install 'terramech[web]'"
        ) from None
    limits = Limits.from_mapping(_limits(limit))
    web_app = create_app(db_url=db, token=token, no_auth=no_auth, limits=limits)
    store = web_app.state.store
    where = store.url if store.dialect == "sqlite" else store.engine.url.render_as_string()
    auth = "token" if token else ("none (--no-auth)" if no_auth else "this machine only")
    typer.echo(
        f"{PROG}: serving http://{host}:{port}/ (OpenAPI /openapi.json; database {where}; "
        f"auth: {auth})",
        err=True,
    )
    uvicorn.run(
        web_app,
        host=host,
        port=port,
        log_level=os.environ.get("TERRAMECH_LOG_LEVEL", "info"),
        timeout_graceful_shutdown=5,
    )
