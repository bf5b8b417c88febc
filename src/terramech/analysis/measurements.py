"""Measured data: read a CSV of your own measurements and compare a prediction with it.

Analysis layer. A measurement file is a CSV whose columns are named after the quantities of a
:class:`~terramech.curve.TractionCurve` (``slip``, ``net_traction``, ``gross_traction``,
``torque``, ``sinkage``, ``motion_resistance``, ``tractive_efficiency``, ``rolling_radius``,
``slip_index``, ...), or of a tractor's drawbar sweep (``rear_slip``, ``drawbar_force``,
``front_slip``, ``speed``, ...), each with its unit in brackets::

    # soil bin, rigid wheel R = 0.5 m, b = 0.3 m, W = 3 kN
    slip [%],net_traction [kN],sinkage [mm],torque [kN m]
    5,0.21,38.5,0.52
    10,0.48,40.1,0.63

Any unit `pint <https://pint.readthedocs.io>`_ reads is accepted (``[lbf]``, ``[kgf]``,
``[in]``, ``[ft lbf]``) and its dimension is checked against the quantity's; dimensionless
quantities take ``[-]`` (a fraction) or ``[%]``. Lines starting with ``#`` are comments; an
empty cell is a value that was not measured (that point is left out of that quantity's
statistics). :func:`read_measured` returns the values in SI; :func:`compare_measured` puts a
curve beside them at the measured slips, with the mean relative error, RMSE, R^2 and the
Leite & Oliveira (2002) identity test of :mod:`terramech.analysis.stats`.

Examples
--------
>>> import numpy as np, terramech as tm
>>> from terramech.analysis.measurements import compare_measured, measurements_from_columns
>>> soil = tm.catalogue.soil("wong-lete-sand").replace(shear_deformation_modulus=0.025)
>>> wheel = tm.RigidWheel(radius=0.5, width=0.3)
>>> slips = np.array([0.05, 0.1, 0.2, 0.3, 0.4])
>>> pred = tm.traction_curve("bekker", wheel, soil, 3e3, slip=slips)
>>> meas = measurements_from_columns({"slip": slips, "net_traction": 1.1 * pred.net_traction})
>>> agreement = compare_measured(meas, pred)["net_traction"]
>>> round(agreement.comparison.mean_relative_error, 6)  # |y - 1.1 y| / (1.1 y) = 1/11
0.090909
>>> agreement.identity.identical
False
"""

from __future__ import annotations

import csv
import functools
import io
import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from terramech._validation import close_matches
from terramech.analysis.stats import Comparison, IdentityTest, compare, identity_test
from terramech.curve import QUANTITIES, TractionCurve
from terramech.errors import ParameterError
from terramech.vehicle.tractor import STATE_COLUMNS

if TYPE_CHECKING:  # pragma: no cover
    import pint

__all__ = [
    "CURVE_QUANTITIES",
    "MEASURABLE",
    "TRACTOR_QUANTITIES",
    "Agreement",
    "MeasuredComparison",
    "Measurements",
    "compare_measured",
    "measurements_from_columns",
    "read_measured",
    "read_measured_text",
]

#: Quantities of a wheel's traction curve a measurement file may carry: name -> SI unit.
CURVE_QUANTITIES: dict[str, str] = {k: u for k, (u, _) in QUANTITIES.items()}

#: Quantities of a tractor's drawbar sweep (:data:`terramech.vehicle.tractor.STATE_COLUMNS`).
TRACTOR_QUANTITIES: dict[str, str] = dict(STATE_COLUMNS)

#: Every column name a measurement file may have -> SI unit; ``motion_resistance_<part>``
#: (a part of the motion resistance, e.g. ``motion_resistance_bulldozing``) [N] as well.
MEASURABLE: dict[str, str] = {**CURVE_QUANTITIES, **TRACTOR_QUANTITIES}

#: Columns that say where a point was taken rather than what was measured there.
CONDITIONS = ("slip", "load", "rear_slip")

#: Relative tolerance within which a measured load is taken as the predicted load.
LOAD_TOLERANCE = 0.01

_DIMENSIONLESS = {"": 1.0, "-": 1.0, "1": 1.0, "dimensionless": 1.0, "%": 0.01, "percent": 0.01}
_HEADER = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_ ]*?)\s*(?:\[([^\]]*)\])?\s*$")
# Only unit names, exponents and the operators * / ^ reach pint (nothing pint would have to
# evaluate at length).
_UNIT_TEXT = re.compile(r"^[A-Za-z_µμΩ°][A-Za-z0-9_µμΩ°\s*/^().·-]{0,39}$")
#: Reference unit -> what a quantity of its dimension is (for error messages).
_DIMENSION_WORDS = {
    "m": "a length",
    "N": "a force",
    "N m": "a torque (or energy)",
    "m/s": "a speed",
    "W": "a power",
    "L/h": "a volume flow",
    "kg": "a mass",
    "Pa": "a pressure",
    "s": "a time",
}


def _si_unit_of(name: str) -> str | None:
    if name in MEASURABLE:
        return MEASURABLE[name]
    if name.startswith("motion_resistance_") and len(name) > len("motion_resistance_"):
        return "N"
    return None


@functools.cache
def _registry() -> pint.UnitRegistry:
    import pint

    return pint.UnitRegistry()


def _words(dim: Any) -> str:
    if not dim:
        return "dimensionless"
    ureg = _registry()
    for unit, word in _DIMENSION_WORDS.items():
        if ureg.get_dimensionality(unit) == dim:
            return word
    return f"of dimension {dim}"


def unit_factor(unit: str, si_unit: str, what: str) -> float:
    """The factor that turns a value in ``unit`` into ``si_unit`` (the quantity's SI unit).

    Parameters
    ----------
    unit : str
        The unit as written in a header: ``"kN"``, ``"mm"``, ``"%"``, ``"lbf"``, ``"-"``.
    si_unit : str
        The quantity's SI unit (a value of :data:`MEASURABLE`); ``"-"`` for dimensionless.
    what : str
        What is being read (for the error message).

    Raises
    ------
    ParameterError
        pint cannot read the unit, or its dimension is not the quantity's.

    Examples
    --------
    >>> unit_factor("kN", "N", "net_traction"), unit_factor("%", "-", "slip")
    (1000.0, 0.01)
    >>> unit_factor("mm", "N", "net_traction")
    Traceback (most recent call last):
    ...
    terramech.errors.ParameterError: net_traction: unit 'mm' is a length; ... a force [N]
    """
    u = unit.strip()
    if si_unit in ("-", ""):
        if u in _DIMENSIONLESS:
            return _DIMENSIONLESS[u]
        raise ParameterError(
            f"{what}: unit {unit!r} does not fit a dimensionless quantity; give it as a "
            "fraction [-] or in percent [%]"
        )
    if u in ("", "-"):
        raise ParameterError(
            f"{what} needs its unit in brackets, e.g. '{what} [{si_unit}]' (a bare number "
            "could be in any unit)"
        )
    if not _UNIT_TEXT.match(u):
        raise ParameterError(f"{what}: cannot read the unit {unit!r}")
    import pint

    ureg = _registry()
    try:
        q = ureg.Quantity(1.0, ureg.parse_units(u.replace("·", "*")))
        target = ureg.Quantity(1.0, ureg.parse_units(si_unit))
    except (pint.errors.PintError, ValueError, TypeError, AttributeError, SyntaxError) as exc:
        detail = " ".join(str(exc).split())
        raise ParameterError(f"{what}: cannot read the unit {unit!r} ({detail})") from None
    if q.dimensionality != target.dimensionality:
        raise ParameterError(
            f"{what}: unit {unit!r} is {_words(q.dimensionality)}; {what} is "
            f"{_words(target.dimensionality)} [{si_unit}]"
        )
    factor = float(q.to(target.units).magnitude)
    if not math.isfinite(factor) or factor == 0.0:
        raise ParameterError(f"{what}: cannot use the unit {unit!r}")
    return factor


# ======================================================================== the data
@dataclass(frozen=True)
class Measurements:
    """Measured values in SI, one array per column (see :func:`read_measured`).

    Attributes
    ----------
    columns : dict of str to ndarray
        Quantity -> values in SI (:data:`MEASURABLE` gives the unit); NaN where a cell was
        left empty.
    units : dict of str to str
        Quantity -> the unit the file gave it in.
    source : str
        Where the data came from (the file name).
    comments : tuple of str
        The file's ``#`` comment lines (without the ``#``).
    """

    columns: dict[str, NDArray[np.float64]]
    units: dict[str, str] = field(default_factory=dict)
    source: str = ""
    comments: tuple[str, ...] = ()

    def __getitem__(self, name: str) -> NDArray[np.float64]:
        return self.columns[name]

    def __contains__(self, name: object) -> bool:
        return name in self.columns

    def __len__(self) -> int:
        return int(next(iter(self.columns.values())).size) if self.columns else 0

    @property
    def names(self) -> list[str]:
        """The columns, in the file's order."""
        return list(self.columns)

    @property
    def quantities(self) -> list[str]:
        """The measured quantities (every column but the conditions slip, rear slip, load)."""
        return [n for n in self.columns if n not in CONDITIONS]

    def to_dict(self) -> dict[str, Any]:
        """JSON-safe: SI units, one list per column (``None`` where not measured)."""
        return {
            "source": self.source,
            "units": {n: _si_unit_of(n) for n in self.columns},
            "units_in_file": dict(self.units),
            "data": {
                n: [None if not math.isfinite(v) else float(v) for v in a]
                for n, a in self.columns.items()
            },
            "comments": list(self.comments),
        }


def _allowed_text() -> str:
    return (
        "wheel-curve quantities: "
        + ", ".join(CURVE_QUANTITIES)
        + ", motion_resistance_<part>; tractor quantities: "
        + ", ".join(k for k in TRACTOR_QUANTITIES if k not in CURVE_QUANTITIES)
    )


def _check_slip(name: str, values: NDArray[np.float64], where: str, factor: float) -> None:
    bad = np.flatnonzero(values > 1.0)
    if bad.size:
        v = float(values[bad[0]])
        written = f" ({v / factor:g} %)" if factor == 0.01 else ""
        raise ParameterError(
            f"{where}{name} must be at most 1 (ASAE S296 travel reduction, a fraction; "
            f"'{name} [%]' for percent), got {v:g}{written} on data row {bad[0] + 1}"
        )


def measurements_from_columns(
    columns: Mapping[str, ArrayLike],
    *,
    units: Mapping[str, str] | None = None,
    source: str = "",
    comments: Iterable[str] = (),
) -> Measurements:
    """:class:`Measurements` from arrays (SI unless ``units`` says otherwise per column).

    Parameters
    ----------
    columns : mapping of str to array_like
        Quantity name (a key of :data:`MEASURABLE` or ``motion_resistance_<part>``) ->
        values, all of one length; NaN marks a value not measured.
    units : mapping of str to str, optional
        Unit of a column, as in a file header (``{"sinkage": "mm"}``); default SI.
    source : str
        Where the data came from.
    comments : iterable of str

    Raises
    ------
    ParameterError
        An unknown name (the message lists the allowed ones), a unit of the wrong dimension,
        columns of different lengths, infinite values, or a slip above 1.
    """
    where = f"{source}: " if source else ""
    units = dict(units or {})
    out: dict[str, NDArray[np.float64]] = {}
    length = None
    for name, values in columns.items():
        si = _si_unit_of(name)
        if si is None:
            hint = close_matches(name, MEASURABLE, n=3)
            tip = f" (did you mean {', '.join(hint)}?)" if hint else ""
            raise ParameterError(
                f"{where}unknown measured quantity {name!r}{tip}; allowed: {_allowed_text()}"
            )
        factor = unit_factor(units[name], si, f"{where}{name}") if name in units else 1.0
        arr = np.ravel(np.asarray(values, dtype=float)) * factor
        if np.any(np.isinf(arr)):
            raise ParameterError(f"{where}{name} has an infinite value")
        if length is None:
            length = arr.size
        elif arr.size != length:
            raise ParameterError(
                f"{where}columns must have one length: {name} has {arr.size}, not {length}"
            )
        if name in ("slip", "rear_slip", "front_slip"):
            _check_slip(name, arr, where, factor)
        if name in CONDITIONS and np.any(np.isnan(arr)):
            raise ParameterError(
                f"{where}{name} is where a point was measured: it needs a value on every row"
            )
        if name == "load" and np.any(arr <= 0):
            raise ParameterError(f"{where}load must be > 0 [N] on every row")
        arr.setflags(write=False)
        out[name] = arr
    if not out or not length:
        raise ParameterError(f"{where}no measured values")
    return Measurements(
        columns=out,
        units={n: units.get(n, _si_unit_of(n) or "-") for n in out},
        source=source,
        comments=tuple(comments),
    )


def read_measured(path: str | Path, *, require: Iterable[str] = ()) -> Measurements:
    """Read a measurement CSV: columns named after quantities, units in brackets.

    Parameters
    ----------
    path : str or Path
        The CSV file. Lines starting with ``#`` are comments. The first other line holds
        the headers, ``name [unit]`` (``slip [%]``, ``sinkage [mm]``, ``net_traction [kN]``,
        ``torque [kN m]``, ``drawbar_force [lbf]``); a name is a key of :data:`MEASURABLE`
        or ``motion_resistance_<part>``; spaces in names are read as underscores. A
        dimensionless quantity may leave out the unit (a fraction); any other needs one.
        Each further line is one measured point; an empty cell is a value not measured.
    require : iterable of str
        Columns the caller needs (e.g. ``("slip",)``).

    Returns
    -------
    Measurements
        The values in SI.

    Raises
    ------
    ParameterError
        Unknown column (the message lists the allowed names), a unit pint does not know or
        of the wrong dimension, a repeated column, a missing required column, a row with too
        few or too many cells, or a value that is not a number.

    Examples
    --------
    >>> import tempfile, os
    >>> d = tempfile.mkdtemp(); f = os.path.join(d, "bin.csv")
    >>> _ = open(f, "w").write("slip [%],sinkage [mm],net_traction [kN]\\n10,40,0.5\\n20,45,\\n")
    >>> m = read_measured(f)
    >>> m["slip"], m["sinkage"], m["net_traction"]
    (array([0.1, 0.2]), array([0.04 , 0.045]), array([500.,  nan]))
    """
    p = Path(path)
    return read_measured_text(p.read_text(encoding="utf-8-sig"), source=str(p), require=require)


def read_measured_text(
    text: str, *, source: str = "measured data", require: Iterable[str] = ()
) -> Measurements:
    """Read the text of a measurement CSV (what :func:`read_measured` reads from a file).

    For CSV that did not come from a file: an upload to ``terramech serve``, a string in a
    notebook. The format and the checks are those of :func:`read_measured`.

    Parameters
    ----------
    text : str
        The CSV: ``#`` comment lines, a header line ``name [unit], ...``, one line per point.
    source : str
        Where the text came from (named in error messages and kept as ``source``).
    require : iterable of str
        Columns the caller needs.

    Returns
    -------
    Measurements
        The values in SI.

    Raises
    ------
    ParameterError
        As :func:`read_measured`.

    Examples
    --------
    >>> m = read_measured_text("# rig 2\\nrear_slip [%],drawbar_force [kN]\\n8,12.5\\n12,16\\n")
    >>> m["rear_slip"], m["drawbar_force"], m.comments
    (array([0.08, 0.12]), array([12500., 16000.]), ('rig 2',))
    """
    src = source
    text = text.removeprefix("\ufeff")
    comments, lines = [], []
    for ln in text.splitlines():
        s = ln.strip()
        if not s:
            continue
        if s.startswith("#"):
            comments.append(s[1:].strip())
        else:
            lines.append(ln)
    rows = list(csv.reader(io.StringIO("\n".join(lines))))
    if len(rows) < 2:
        raise ParameterError(f"{src}: needs a header line and at least one data line")
    names: list[str] = []
    units: dict[str, str] = {}
    for h in rows[0]:
        m = _HEADER.match(h)
        if not m:
            raise ParameterError(
                f"{src}: cannot read column header {h!r} (use 'name [unit]', e.g. 'sinkage [mm]')"
            )
        name = m.group(1).strip().replace(" ", "_").lower()
        if name in names:
            raise ParameterError(f"{src}: column {name!r} appears twice")
        names.append(name)
        units[name] = (m.group(2) or "").strip()
    data: dict[str, list[float]] = {n: [] for n in names}
    for i, row in enumerate(rows[1:], start=1):
        if len(row) != len(names):
            raise ParameterError(
                f"{src}: data row {i} has {len(row)} values, expected {len(names)} "
                f"({', '.join(names)})"
            )
        for n, v in zip(names, row, strict=True):
            if not v.strip():
                data[n].append(math.nan)
                continue
            try:
                x = float(v)
            except ValueError:
                raise ParameterError(f"{src}: {n} on data row {i} is not a number: {v!r}") from None
            if math.isnan(x):
                raise ParameterError(
                    f"{src}: {n} on data row {i} is NaN; leave the cell empty for a value "
                    "not measured"
                )
            data[n].append(x)
    meas = measurements_from_columns(data, units=units, source=src, comments=comments)
    for need in require:
        if need not in meas:
            raise ParameterError(f"{src}: needs a column {need!r} (found {', '.join(names)})")
    return meas


# ======================================================================== comparison
@dataclass(frozen=True)
class Agreement:
    """How one predicted quantity agrees with its measurements.

    Attributes
    ----------
    quantity : str
    unit : str
        SI unit of the values.
    slip, observed, predicted : ndarray
        The pairs compared (points where both exist) [SI].
    comparison : Comparison or None
        n, mean relative error (over the points with a non-zero measured value), bias, RMSE
        and R^2 (over every pair); None with fewer than 2 pairs.
    identity : IdentityTest or None
        The Leite & Oliveira (2002) identity test (over the points with a non-zero measured
        value); None where it cannot be made (see ``note``).
    note : str
        Why a statistic is missing or what it leaves out; empty otherwise.
    """

    quantity: str
    unit: str
    slip: NDArray[np.float64]
    observed: NDArray[np.float64]
    predicted: NDArray[np.float64]
    comparison: Comparison | None
    identity: IdentityTest | None
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {
            "quantity": self.quantity,
            "unit": self.unit,
            "n": int(self.observed.size),
            "comparison": None if self.comparison is None else self.comparison.to_dict(),
            "identity_test": None if self.identity is None else self.identity.to_dict(),
            "note": self.note,
            "slip": self.slip.tolist(),
            "observed": self.observed.tolist(),
            "predicted": self.predicted.tolist(),
        }


class MeasuredComparison(dict[str, Agreement]):
    """Quantity -> :class:`Agreement` (a dict, in the file's column order)."""

    def to_dict(self) -> dict[str, Any]:
        return {q: a.to_dict() for q, a in self.items()}


def _agreement(
    name: str, unit: str, slip: NDArray[np.float64], x: NDArray[np.float64], y: NDArray[np.float64]
) -> Agreement:
    ok = np.isfinite(x) & np.isfinite(y)
    notes = []
    if not np.all(ok):
        lost = int(np.count_nonzero(~ok))
        notes.append(f"{lost} point(s) left out (not measured, or no predicted value)")
    s, x, y = slip[ok], x[ok], y[ok]
    cmp_: Comparison | None = None
    idt: IdentityTest | None = None
    if x.size < 2:
        notes.append(f"{x.size} pair(s): too few for statistics")
    else:
        cmp_ = compare(x, y, zeros="skip")
        nz = x != 0
        if np.ptp(x) <= 1e-12 * float(np.max(np.abs(x))):
            notes.append(
                "the measured values do not vary: R^2 (0 unless the prediction is exact) and "
                "the identity test's regression say little"
            )
        if cmp_.n_relative < x.size:
            notes.append(
                f"mean relative error and identity test over the {cmp_.n_relative} points "
                "with a non-zero measured value"
            )
        if np.count_nonzero(nz) >= 3:
            idt = identity_test(x[nz], y[nz])
        else:
            notes.append("identity test needs at least 3 points with a non-zero measured value")
    return Agreement(name, unit, s, x, y, cmp_, idt, "; ".join(notes))


def _rows_for_points(curve: TractionCurve, meas: Measurements) -> NDArray[np.intp]:
    """For each measured point, the row of ``curve`` (one per load) it is compared with."""
    shape = curve.shape
    n_rows = int(np.prod(shape[:-1])) if len(shape) > 1 else 1
    loads = np.broadcast_to(curve.load, shape).reshape(n_rows, shape[-1])
    row_load = loads[:, 0]
    where = f"{meas.source}: " if meas.source else ""
    if "load" not in meas:
        if n_rows > 1:
            raise ParameterError(
                f"{where}the prediction has {n_rows} loads "
                f"({', '.join(f'{w:g} N' for w in row_load)}); give the measurements a "
                "'load' column (e.g. 'load [kN]') that says which load each point was taken at"
            )
        return np.zeros(len(meas), dtype=np.intp)
    w = meas["load"]
    if np.ptp(loads, axis=-1).max() > LOAD_TOLERANCE * np.abs(row_load).max():
        raise ParameterError(
            f"{where}the prediction's load changes along the slip (a load-transfer curve); "
            "leave the 'load' column out of the measurements to compare point by point"
        )
    rel = np.abs(w[:, None] - row_load[None, :]) / row_load[None, :]
    best = np.argmin(rel, axis=1)
    bad = np.flatnonzero(rel[np.arange(w.size), best] > LOAD_TOLERANCE)
    if bad.size:
        i = int(bad[0])
        raise ParameterError(
            f"{where}measured load {w[i]:g} N (data row {i + 1}) is not a predicted load "
            f"(within {LOAD_TOLERANCE:.0%}): {', '.join(f'{x:g} N' for x in row_load)}; "
            "predict at the measured loads (--load)"
        )
    return best.astype(np.intp)


def predicted_at(
    curve: TractionCurve, meas: Measurements, names: Iterable[str]
) -> dict[str, NDArray[np.float64]]:
    """The curve's values at the measured points (slip, and load where it has several).

    Where the curve's slip grid is the measured slips themselves (predicted at the measured
    points) the values are taken as they are; otherwise they are interpolated linearly in
    slip (:meth:`TractionCurve.at`), and a measured slip outside the curve's range is an
    error.
    """
    s = meas["slip"]
    rows = _rows_for_points(curve, meas)
    shape = curve.shape
    grid = curve.slip.reshape(-1, shape[-1])
    exact = grid.shape[-1] == s.size and all(np.array_equal(g, s) for g in grid)
    out: dict[str, NDArray[np.float64]] = {}
    names = list(names)
    if exact:
        for n in names:
            q = np.broadcast_to(np.asarray(curve.quantity(n), dtype=float), shape)
            q2 = q.reshape(-1, shape[-1])
            out[n] = q2[rows, np.arange(s.size)]
        return out
    try:
        at = curve.at(s)
    except ParameterError as exc:
        raise ParameterError(
            f"{meas.source + ': ' if meas.source else ''}measured slips "
            f"{float(s.min()):g} to {float(s.max()):g}: {exc}"
        ) from None
    for n in names:
        if n not in at:
            curve.quantity(n)  # raises the curve's own "no quantity" error
        v = np.asarray(at[n], dtype=float)
        out[n] = v.reshape(-1, s.size)[rows, np.arange(s.size)] if v.ndim > 1 else v
    return out


def compare_measured(
    meas: Measurements, curve: TractionCurve, *, quantities: Iterable[str] | None = None
) -> MeasuredComparison:
    """Every measured quantity beside the curve's prediction at the measured slips.

    Parameters
    ----------
    meas : Measurements
        Needs a ``slip`` column (S296 travel reduction) and at least one quantity of the curve;
        with a ``load`` column each point is compared with the curve of its load.
    curve : TractionCurve
        The prediction: best computed at the measured slips
        (``traction_curve(..., slip=meas["slip"])``); otherwise interpolated in slip.
    quantities : iterable of str, optional
        Which measured quantities to compare (default: all).

    Returns
    -------
    MeasuredComparison
        Quantity -> :class:`Agreement`.

    Raises
    ------
    ParameterError
        No slip column, a tractor quantity (compare those with the tractor's sweep), a
        quantity the curve does not have, or points the curve does not reach.
    """
    where = f"{meas.source}: " if meas.source else ""
    if "slip" not in meas:
        tip = (
            " (a tractor's field data: terramech tractor --measured)" if "rear_slip" in meas else ""
        )
        raise ParameterError(
            f"{where}a curve is compared at the measured slips: the measurements need a "
            f"'slip' column (e.g. 'slip [%]'){tip}"
        )
    names = list(quantities) if quantities is not None else meas.quantities
    if not names:
        raise ParameterError(
            f"{where}no measured quantity beside the slip and load (columns: "
            f"{', '.join(meas.names)})"
        )
    cols = curve.columns()
    for n in names:
        if n not in meas:
            raise ParameterError(
                f"{where}no measured column {n!r} (columns: {', '.join(meas.names)})"
            )
        if n in cols:
            continue
        if n in TRACTOR_QUANTITIES:
            raise ParameterError(
                f"{where}{n} is a tractor quantity, not one of a wheel's curve; compare it "
                "with the tractor's sweep (terramech tractor ID --measured FILE)"
            )
        curve.quantity(n)  # raises with the curve's own message and suggestions
    pred = predicted_at(curve, meas, names)
    out = MeasuredComparison()
    units = {c: CURVE_QUANTITIES.get(c, "N") for c in cols}
    units.update(curve.extra_units)
    for n in names:
        out[n] = _agreement(n, units.get(n, "-"), meas["slip"], meas[n], pred[n])
    return out
