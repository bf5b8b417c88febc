"""What one request may ask of the server, so that no request exhausts the machine."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from terramech.errors import ParameterError

__all__ = ["Limits", "TooLarge", "TooMany"]


@dataclass(frozen=True)
class Limits:
    """The server's limits (``create_app(limits=...)``, ``terramech serve --limit KEY=N``).

    Attributes
    ----------
    max_body_bytes : int
        Largest request body [bytes] (413 above it).
    max_slip_points : int
        Most slip values of one curve [-] (422).
    max_curve_points : int
        Most operating points (loads x slips) of one curve or one model of a comparison [-].
    max_models : int
        Most models of one comparison [-].
    max_sweep_points : int
        Most operating points of one sweep job [-].
    max_samples : int
        Most samples of one uncertainty job [-].
    max_measurement_rows : int
        Most rows of one measurement set or identification/calibration data set [-].
    max_jobs_per_client : int
        Most queued or running jobs of one client address [-] (429 above it).
    max_calibration_evaluations : int
        Most model evaluations of one calibration [-] (a calibration fitting more parameters
        than this allows is refused).
    max_simulation_particles : int
        Most material points of one continuum simulation job [-] (the soil bin's
        particles: bed length x depth / (dx / particles_per_cell)^2).
    max_simulation_steps : int
        Most time steps of one continuum simulation job [-] (the schedule's end time over
        the time step cfl dx / c); with the particles, what bounds its length.
    max_runs_page : int
        Most saved runs one ``GET /api/runs`` lists [-] (its ``limit``; 422 above it).
    job_workers : int
        Worker threads running jobs [-].
    """

    max_body_bytes: int = 1 << 20
    max_slip_points: int = 2001
    max_curve_points: int = 100_000
    max_models: int = 20
    max_sweep_points: int = 50_000
    max_samples: int = 4096
    max_measurement_rows: int = 20_000
    max_jobs_per_client: int = 2
    max_calibration_evaluations: int = 2000
    max_simulation_particles: int = 50_000
    max_simulation_steps: int = 500_000
    max_runs_page: int = 1000
    job_workers: int = 1

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ParameterError(f"limit {f.name} must be an integer >= 1, got {value!r}")

    @classmethod
    def from_mapping(cls, values: dict[str, Any]) -> Limits:
        """Limits with some values changed; an unknown name lists the known ones."""
        from terramech._validation import reject_unknown

        reject_unknown("limit", values, [f.name for f in dataclasses.fields(cls)])
        return cls(**values)

    def check(self, name: str, value: int, what: str) -> None:
        """Raise :class:`TooLarge` if ``value`` exceeds the limit ``name``."""
        cap = getattr(self, name)
        if value > cap:
            raise TooLarge(f"{what}: {value:,} is more than this server allows ({name} = {cap:,})")


class TooLarge(ParameterError):
    """A request asks for more than a limit allows (HTTP 422, naming the limit)."""


class TooMany(ParameterError):
    """A client has as many active jobs as it may (HTTP 429)."""
