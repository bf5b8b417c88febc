"""Helpers of the web API tests: a real app over a real SQLite file (no mocks)."""

from __future__ import annotations

import socket
import sys
import tomllib
import warnings
from pathlib import Path
from typing import Any

with warnings.catch_warnings():  # newer Starlette suggests httpx2 for its TestClient
    warnings.filterwarnings("ignore", message=".*httpx2.*")
    from starlette.testclient import TestClient

from terramech import schema
from terramech.web import Limits, create_app

LOCAL = ("127.0.0.1", 50000)  # a client on this machine (the default serves only those)

SAND = {  # the values of shibly2005-dry-sand (Wong's LLL dry sand with a Janosi K)
    "k_c": 990.0,
    "k_phi": 1528430.0,
    "n": 1.1,
    "cohesion": 1040.0,
    "friction_angle": 28.0,
    "shear_deformation_modulus": 0.025,
    "name": "test sand",
}
WHEEL = {"kind": "rigid_wheel", "radius": 0.5, "width": 0.3}


def free_port() -> int:
    """A TCP port on the loopback interface that nothing listens on now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def terramech_command() -> list[str]:
    """The ``terramech`` console script of this interpreter (or ``python -m terramech.cli``)."""
    exe = Path(sys.executable).with_name("terramech")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "terramech.cli"]


def make_client(db_url: str, **kwargs: Any) -> TestClient:
    """A TestClient of a new app on ``db_url`` (a loopback client unless ``client=``)."""
    client = kwargs.pop("client", LOCAL)
    return TestClient(create_app(db_url=db_url, **kwargs), client=client)


def robot_case() -> dict[str, Any]:
    """The example robot case of the robot case file format, as JSON."""
    return tomllib.loads(schema._ROBOT_EXAMPLE)


def no_traceback(response: Any) -> None:
    """An error response is JSON with a detail and nothing of a traceback."""
    assert "Traceback" not in response.text
    assert 'File "' not in response.text
    body = response.json()
    assert isinstance(body["detail"], str) and body["detail"]


__all__ = ["LOCAL", "SAND", "WHEEL", "Limits", "TestClient", "make_client", "robot_case"]
