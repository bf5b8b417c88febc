"""``terramech sweep CASE.toml``: a grid or sample of operating points to Parquet or CSV.

The case format is :mod:`terramech.sweepfile`'s; the engine is
:func:`terramech.analysis.sweep.run` (interface layer).
"""

from __future__ import annotations

import shutil
import sys
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from terramech._files import check_output_path
from terramech.cli._app import CliFailure, _header, app
from terramech.cli._simulate import _progress
from terramech.errors import ParameterError

if TYPE_CHECKING:  # the analysis layer (scipy.stats, Dask) loads when sweep runs
    from terramech.analysis.sweep import SweepResult

__all__ = ["sweep_command"]


class DataFormat(StrEnum):
    """The file a sweep writes."""

    parquet = "parquet"
    csv = "csv"


def _format_of(output: Path, fmt: DataFormat | None) -> DataFormat:
    if fmt is not None:
        return fmt
    return DataFormat.csv if output.suffix.lower() == ".csv" else DataFormat.parquet


def _need_pyarrow() -> None:
    try:
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        raise ParameterError(
            "writing Parquet needs pyarrow: pip install 'terramech[analysis]' "
            "(or write CSV: -f csv, or an output ending in .csv)"
        ) from None


def _summary(res: SweepResult, case: Path, output: Path, fmt: DataFormat, kept: str) -> str:
    d = res.design
    rate = res.n_points / res.seconds if res.seconds > 0 else float("inf")
    if d.kind == "tractor":
        made = (
            f"{len(d.tractors)} tractor variant(s) x {d.cone_index.size} cone index(es) x "
            f"{d.drawbar_force.size} drawbar force(s)"
        )
    elif d.kind == "robot":
        names = sorted({k for op in d.operations for k in op})
        made = (
            f"{len(d.robots)} robot variant(s) x {len(d.soils)} terrain(s) x "
            f"{len(d.operations)} operating point(s) ({', '.join(names) or 'the case'}); "
            "one robot budget per point"
        )
    else:
        axes = (
            f"{len(d.soils)} soil(s) x {len(d.gears)} running gear x {len(d.options)} option set(s)"
        )
        made = (
            f"{axes} x {d.load.size} load(s) x {d.slip.size} slip(s)"
            if d.design == "grid"
            else f"{axes} x {d.load.size} {d.sampling['method']} sample points "
            f"(seed {d.sampling['seed']})"
        )
    rows = [
        ("sweep", d.title or case.stem),
        ("case", f"{case} (hash {d.fingerprint()[:12]})"),
        ("model", f"{d.model} ({d.design})"),
        ("points", f"{res.n_points:,}: {made}"),
        (
            "chunks",
            f"{len(res.computed)} computed, {len(res.reused)} reused from an earlier run, "
            f"in {res.where}",
        ),
        ("time", f"{res.seconds:.3g} s ({rate:,.0f} points/s)"),
    ]
    if res.n_errors:
        rows.append(
            (
                "refused",
                f"{res.n_errors:,} of {res.n_points:,} points: the model refused them; their "
                "rows hold the reason in the error column, outputs NaN",
            )
        )
        kinds: dict[str, int] = {}
        for msg, n in res.errors.items():
            kinds[msg.split(":")[0]] = kinds.get(msg.split(":")[0], 0) + n
        rows.append(("  by kind", ", ".join(f"{k} {n:,}" for k, n in kinds.items())))
        first = list(res.errors.items())[:3]
        rows += [(f"  {n:,} x", msg) for msg, n in first]
        if len(res.errors) > 3:
            rows.append(("  ...", f"{len(res.errors) - 3} more distinct messages"))
    else:
        rows.append(("refused", "none"))
    rows += [("warning", f"{msg} ({n} call(s))") for msg, n in list(res.warnings.items())[:5]]
    where = (
        "inputs, case and terramech version in its key-value metadata"
        if fmt is DataFormat.parquet
        else f"inputs, case and terramech version in {output.name}.json"
    )
    rows.append(("output", f"{output} ({fmt.value}, one row per operating point; {where})"))
    if kept:
        rows.append(("chunks kept", kept))
    return _header(rows)


@app.command("sweep")
def sweep_command(
    case: Annotated[
        Path, typer.Argument(metavar="CASE.toml", help="Sweep case file (see docs/sweeps.md).")
    ],
    output: Annotated[
        Path | None,
        typer.Option(
            "--output",
            "-o",
            metavar="FILE",
            help="Data file (default CASE.parquet here); .csv writes CSV.",
        ),
    ] = None,
    fmt: Annotated[
        DataFormat | None,
        typer.Option(
            "--format", "-f", case_sensitive=False, help="parquet or csv (default: from -o)."
        ),
    ] = None,
    workers: Annotated[
        int | None, typer.Option("--workers", metavar="N", help="On a Dask LocalCluster of N.")
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option("--scheduler", metavar="ADDRESS", help="On the Dask cluster at ADDRESS."),
    ] = None,
    processes: Annotated[
        int | None,
        typer.Option(
            "--processes", metavar="N", help="In N local processes (default 1: this one)."
        ),
    ] = None,
    resume: Annotated[
        bool,
        typer.Option("--resume", help="Continue an interrupted sweep from its chunk directory."),
    ] = False,
    chunks: Annotated[
        Path | None,
        typer.Option("--chunks", metavar="DIR", help="Chunk directory (default OUTPUT.chunks)."),
    ] = None,
    keep_chunks: Annotated[
        bool, typer.Option("--keep-chunks", help="Keep the chunk directory after success.")
    ] = False,
    show_progress: Annotated[
        bool | None,
        typer.Option(
            "--progress/--no-progress", help="Progress bar on stderr (default: on a terminal)."
        ),
    ] = None,
) -> None:
    """Run a grid or sample of operating points (case file) to Parquet or CSV."""
    if workers is not None and scheduler is not None:
        raise ParameterError("give --workers (a local Dask cluster) or --scheduler, not both")
    if processes is not None and (workers is not None or scheduler is not None):
        raise ParameterError("--processes is for local processes; --workers/--scheduler use Dask")
    for name, value in (("--workers", workers), ("--processes", processes)):
        if value is not None and value < 1:
            raise ParameterError(f"{name} must be >= 1, got {value}")
    out = output if output is not None else Path(case.stem + ".parquet")
    kind = _format_of(out, fmt)
    if kind is DataFormat.parquet:
        _need_pyarrow()
    check_output_path(out, what="--output")
    store = chunks if chunks is not None else out.with_name(out.name + ".chunks")
    from terramech.analysis.sweep import read_manifest, run
    from terramech.sweepfile import load_sweep_case  # imports the analysis layer

    design = load_sweep_case(case)
    if resume and read_manifest(store) is None:
        raise ParameterError(
            f"--resume: no sweep to resume in {store} (no manifest there); run without --resume"
        )
    interactive = sys.stderr.isatty() if show_progress is None else show_progress
    try:
        with _progress(interactive, "sweep", "points") as bar:
            res = run(
                design,
                workers=workers,
                scheduler=scheduler,
                processes=1 if processes is None else processes,
                directory=store,
                resume=resume,
                progress=bar,
            )
    except KeyboardInterrupt:
        raise CliFailure(
            f"interrupted; the finished chunks are kept in {store}: run the same command "
            "with --resume to continue"
        ) from None
    res.write(out, kind.value)
    kept = str(store) if keep_chunks else ""
    if not keep_chunks:
        shutil.rmtree(store, ignore_errors=True)
    typer.echo(_summary(res, case, out, kind, kept), nl=False)
