"""The :class:`TractionCurve`: what every wheel model and the continuum solver return.

Foundation layer. Quantities follow ASAE S296 (*General terminology for traction of
agricultural traction and transport devices and vehicles*):

- gross traction GT = net traction + motion resistance [N];
- net traction NT (drawbar pull) [N]; negative when the wheel is braked or towed;
- motion resistance MR [N], split in ``resistance_components`` where the model can;
- torque T on the axle [N m]; slip index v/omega [m]; rolling radius [m];
- tractive efficiency TE = (NT v) / (T omega) = NT * slip_index / T [-], taken as 0 where the
  wheel delivers no drawbar power (NT <= 0 or T <= 0: towed, braked, or spinning);
- the ratios NT/W, GT/W and MR/W with W the vertical load.

JSON (:meth:`TractionCurve.to_dict`) never carries NaN or infinity, as numbers or as strings:
a value that does not exist is ``null``, and the ``nulls`` entry says where, what kind
(``"undefined"``, ``"unbounded above"``, ``"unbounded below"``) and why. The locked wheel's
slip (-inf) is ``null`` with the reason "locked wheel".
"""

from __future__ import annotations

import contextvars
import copy
import csv
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from terramech._validation import check_range, close_matches, json_safe
from terramech.errors import ParameterError
from terramech.kinematics import ZeroCondition

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd
    from matplotlib.axes import Axes

__all__ = ["CSV_ZERO_CONDITION", "QUANTITIES", "TractionCurve"]

#: Name -> (unit, description) of every per-slip quantity of a curve, in column order.
QUANTITIES: dict[str, tuple[str, str]] = {
    "slip": ("-", "ASAE S296 travel reduction"),
    "slip_index": ("m", "v / omega"),
    "load": ("N", "vertical load on the wheel"),
    "sinkage": ("m", "rut depth (maximum sinkage)"),
    "contact_length": ("m", "horizontal length of the contact with the soil"),
    "gross_traction": ("N", "gross traction (net traction + motion resistance)"),
    "motion_resistance": ("N", "motion resistance"),
    "net_traction": ("N", "net traction (drawbar pull)"),
    "torque": ("N m", "axle torque"),
    "rolling_radius": ("m", "rolling radius"),
    "tractive_efficiency": ("-", "drawbar power / axle power"),
    "net_traction_ratio": ("-", "net traction / load"),
    "gross_traction_ratio": ("-", "gross traction / load"),
    "motion_resistance_ratio": ("-", "motion resistance / load"),
}


def _json_safe(value: Any) -> Any:
    """``value`` in JSON types with every NaN and infinity as null (see :func:`json_safe`)."""
    return json_safe(value)


#: Why the locked wheel's slip is null in JSON.
LOCKED_SLIP_REASON = (
    "locked wheel: the wheel does not turn (omega = 0), so the travel reduction "
    "s = 1 - v / (omega r) has no finite value (s = -inf)"
)


#: Top-level keys of :meth:`TractionCurve.to_dict` (besides ``nulls``).
_DICT_KEYS = (
    "model",
    "slip_convention",
    "zero_condition",
    "parameters",
    "units",
    "notes",
    "shape",
    "data",
)

#: The zero condition of a curve read from a CSV file (which does not carry it).
CSV_ZERO_CONDITION = "not recorded in the CSV file (its reference radius is unknown)"

_CSV_HEADER = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(?:\[([^\]]*)\])?\s*$")
#: What a null of a curve dict's column stands for, by its ``kind``; ``"not predicted"`` is
#: a quantity the model does not predict (the CLI's JSON writes it so, not its placeholder 0)
_NULL_VALUE = {
    "undefined": math.nan,
    "unbounded above": math.inf,
    "unbounded below": -math.inf,
    "not predicted": math.nan,
}
_PATH_TOKEN = re.compile(r"\.?([^.\[\]]+)|\[(\d+)\]")


def _null_value(kind: Any, where: str) -> float:
    if kind not in _NULL_VALUE:
        raise ParameterError(
            f"nulls of {where}: kind must be one of {', '.join(_NULL_VALUE)}, got {kind!r}"
        )
    return _NULL_VALUE[kind]


def _restore_array(
    name: str, values: Any, shape: tuple[int, ...], groups: Any
) -> NDArray[np.float64]:
    """A column of :meth:`TractionCurve.to_dict` as floats, its nulls as NaN or +-inf."""
    obj = np.asarray(values, dtype=object)
    if obj.shape != shape:
        raise ParameterError(
            f"column {name} of a curve dict has shape {list(obj.shape)}, not {list(shape)}"
        )
    flat = obj.ravel()
    out = np.empty(flat.size, dtype=float)
    for i, v in enumerate(flat):
        if v is None:
            out[i] = math.nan
        elif isinstance(v, bool) or not isinstance(v, int | float):
            raise ParameterError(f"column {name} of a curve dict holds {v!r}, not a number")
        else:
            out[i] = float(v)
    for g in groups or ():
        value = _null_value(g.get("kind"), name)
        for p in g.get("points", ()):
            if not isinstance(p, int) or not 0 <= p < out.size or flat[p] is not None:
                raise ParameterError(
                    f"nulls of column {name}: point {p!r} is not a null of the column"
                )
            out[p] = value
    return out.reshape(shape)


def _restore_meta_nulls(meta: dict[str, Any], nulls: Mapping[str, Any]) -> None:
    """Put NaN / +-inf back where :func:`json_safe` wrote null in the metadata."""
    for where, groups in nulls.items():
        tokens = [(m.group(1), m.group(2)) for m in _PATH_TOKEN.finditer(str(where))]
        if not tokens or tokens[0][0] not in meta:
            continue  # a data column's nulls (or metadata from_dict does not keep)
        parent: Any = meta
        keys: list[Any] = [t[0] if t[0] is not None else int(t[1]) for t in tokens]
        try:
            for k in keys[:-1]:
                parent = parent[k]
            last = keys[-1]
            for g in groups:
                value = _null_value(g.get("kind"), str(where))
                if "points" in g:
                    target = parent[last]
                    flat = np.asarray(target, dtype=object)
                    arr = flat.ravel()
                    for p in g["points"]:
                        arr[p] = value
                    parent[last] = arr.reshape(flat.shape).tolist()
                else:
                    if parent[last] is not None:
                        raise KeyError(last)
                    parent[last] = value
        except (KeyError, IndexError, TypeError):
            raise ParameterError(
                f"nulls of a curve dict name {where!r}, which is not a null"
            ) from None


def _csv_shape(slip: NDArray[np.float64], load: NDArray[np.float64]) -> tuple[int, ...]:
    """(points,), or (loads, slips) where the slip column repeats one grid, a load per block."""
    total = slip.size
    for n in range(1, total // 2 + 1):
        if total % n:
            continue
        rows = total // n
        s2, w2 = slip.reshape(rows, n), load.reshape(rows, n)
        if not all(np.array_equal(s2[0], r, equal_nan=True) for r in s2[1:]):
            continue
        if np.all(w2 == w2[:, :1]) and np.unique(w2[:, 0]).size == rows:
            return (rows, n)
    return (total,)


def _null_reason(name: str, kind: str, locked: bool, notes: bool) -> str:
    """Why ``name`` has no finite value at a point (for the ``nulls`` of :meth:`to_dict`)."""
    see = " (see notes)" if notes else ""
    if locked:
        if name == "slip":
            return LOCKED_SLIP_REASON
        if name in ("slip_index", "rolling_radius"):
            return f"{name} v / omega has no finite value at the locked wheel (omega = 0)"
        if kind == "undefined":
            return f"{name} is not defined at the locked wheel (omega = 0){see}"
        return f"{name} has no finite value at the locked wheel (omega = 0){see}"
    if kind == "undefined":
        return f"{name} is not defined at this point: the model gives no value here{see}"
    return f"{name} has no finite value at this point ({kind}){see}"


#: Quantities whose arrays the model building a curve hands over (see :func:`_adopting`).
_OWNED: contextvars.ContextVar[frozenset[str]] = contextvars.ContextVar(
    "terramech_curve_owned", default=frozenset()
)


def _frozen(value: Any, shape: tuple[int, ...], owned: bool) -> NDArray[np.float64]:
    """``value`` as a read-only float array of ``shape``: a copy, unless ``owned`` and already
    a float64 array of that shape (then the array itself, made read-only)."""
    owned = owned and isinstance(value, np.ndarray) and value.dtype == np.float64
    if owned and value.shape == shape:
        value.setflags(write=False)
        return value
    arr = np.broadcast_to(np.asarray(value, dtype=float), shape).copy()
    arr.setflags(write=False)
    return arr


def _adopting(owned: frozenset[str], **fields: Any) -> TractionCurve:
    """A :class:`TractionCurve` that takes the arrays of the quantities named in ``owned``
    (``QUANTITIES`` keys, ``motion_resistance_<component>``) as they are instead of copying
    them: for a model whose arrays are its own fresh results, referenced nowhere else (the
    copies cost about a tenth of a compiled ``wong_reece`` call on a 20 x 1000 grid: fresh
    memory, page faults). Never for arrays a caller passed in (``slip``, ``load``). The
    arrays are made read-only as every curve's are; the checks are the same."""
    token = _OWNED.set(owned)
    try:
        return TractionCurve(**fields)
    finally:
        _OWNED.reset(token)


@dataclass(frozen=True, eq=False)
class TractionCurve:
    """Traction performance of one running gear on one soil over a range of slip.

    All per-slip arrays share one shape (the broadcast of ``slip`` and ``load``); slip runs
    along the last axis.

    Attributes
    ----------
    model : str
        Registry name of the model.
    slip, load, slip_index, sinkage, contact_length, gross_traction, motion_resistance,
    net_traction, torque, rolling_radius : ndarray
        See :data:`QUANTITIES` for units.
    resistance_components : dict of str to ndarray
        Parts of the motion resistance [N] (``compaction``, ``bulldozing``, ...). They sum to
        ``motion_resistance``.
    zero_condition : ZeroCondition
        Reference radius and zero condition of the slip.
    parameters : dict
        The running gear, soil and options used (JSON-safe).
    extras : dict of str to ndarray
        Model-specific outputs (entry angle, maximum-stress angle, ...), with units in
        ``extra_units``.
    trafficable : ndarray of bool
        False where the model found the operating point beyond a trafficability limit.
    notes : tuple of str
        What the user should know about this result (limits hit, assumptions made).

    Notes
    -----
    Values that are not finite numbers keep their meaning in the arrays: the locked wheel is
    ``slip = -inf`` (omega = 0), where ``slip_index`` (v / omega) is ``+inf``; NaN marks a
    value the model does not define at that point. :meth:`to_dict`
    writes each of them as JSON ``null`` and lists it in ``nulls`` with its kind and reason
    (see there); :meth:`to_frame` keeps them as floats.
    """

    model: str
    slip: NDArray[np.float64]
    load: NDArray[np.float64]
    sinkage: NDArray[np.float64]
    contact_length: NDArray[np.float64]
    gross_traction: NDArray[np.float64]
    motion_resistance: NDArray[np.float64]
    net_traction: NDArray[np.float64]
    torque: NDArray[np.float64]
    rolling_radius: NDArray[np.float64]
    slip_index: NDArray[np.float64]
    zero_condition: ZeroCondition
    resistance_components: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    parameters: dict[str, Any] = field(default_factory=dict)
    extras: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    extra_units: dict[str, str] = field(default_factory=dict)
    trafficable: NDArray[np.bool_] | None = None
    notes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        shape = np.broadcast_shapes(np.shape(self.slip), np.shape(self.load))
        owned = _OWNED.get()
        for name in QUANTITIES:
            if name in ("tractive_efficiency",) or name.endswith("_ratio"):
                continue
            arr = _frozen(getattr(self, name), shape, name in owned)
            object.__setattr__(self, name, arr)
        comps = {}
        for k, v in self.resistance_components.items():
            comps[k] = _frozen(v, shape, f"motion_resistance_{k}" in owned)
        object.__setattr__(self, "resistance_components", comps)
        traf = (
            np.ones(shape, dtype=bool)
            if self.trafficable is None
            else np.broadcast_to(np.asarray(self.trafficable, dtype=bool), shape).copy()
        )
        object.__setattr__(self, "trafficable", traf)
        object.__setattr__(self, "notes", tuple(self.notes))

    # ------------------------------------------------------------------ derived
    #: The one slip convention of every curve (see :mod:`terramech.kinematics`).
    slip_convention = "ASAE S296 travel reduction s = 1 - v / (omega r)"

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(self.slip.shape)

    @property
    def tractive_efficiency(self) -> NDArray[np.float64]:
        """Drawbar power over axle power ``NT v / (T omega)`` [-]; 0 where no drawbar power."""
        nt, t, si = self.net_traction, self.torque, self.slip_index
        useful = (nt > 0) & (t > 0) & np.isfinite(si)
        with np.errstate(divide="ignore", invalid="ignore"):
            te = np.where(useful, nt * np.where(useful, si, 0.0) / np.where(useful, t, 1.0), 0.0)
        return np.asarray(te, dtype=float)

    @property
    def net_traction_ratio(self) -> NDArray[np.float64]:
        """Net traction / load [-]."""
        return self.net_traction / self.load

    @property
    def gross_traction_ratio(self) -> NDArray[np.float64]:
        """Gross traction / load [-]."""
        return self.gross_traction / self.load

    @property
    def motion_resistance_ratio(self) -> NDArray[np.float64]:
        """Motion resistance / load [-]."""
        return self.motion_resistance / self.load

    def quantity(self, name: str) -> NDArray[np.float64]:
        """One quantity by name: a :data:`QUANTITIES` key, ``motion_resistance_<component>``
        or an extra."""
        if name in QUANTITIES:
            return np.asarray(getattr(self, name))
        if name.startswith("motion_resistance_") and name[18:] in self.resistance_components:
            return self.resistance_components[name[18:]]
        if name in self.extras:
            return self.extras[name]
        from terramech._validation import close_matches

        known = self.columns()
        hint = close_matches(name, known, n=3)
        tip = f"; did you mean {', '.join(hint)}?" if hint else ""
        raise ParameterError(f"curve has no quantity {name!r}{tip}")

    def columns(self) -> list[str]:
        """Names of every per-slip column of :meth:`to_frame`, in order."""
        cols = list(QUANTITIES)
        i = cols.index("motion_resistance") + 1
        cols[i:i] = [f"motion_resistance_{k}" for k in self.resistance_components]
        return cols + list(self.extras)

    # ------------------------------------------------------------------ adapters
    def to_frame(self) -> pd.DataFrame:
        """A pandas DataFrame, one row per operating point (needs the ``pandas`` extra)."""
        try:
            import pandas as pd
        except ImportError as exc:  # pragma: no cover - depends on the install
            raise ImportError(
                "TractionCurve.to_frame needs pandas: pip install 'terramech[pandas]'"
            ) from exc
        data = {c: np.ravel(self.quantity(c)) for c in self.columns()}
        data["trafficable"] = np.ravel(np.asarray(self.trafficable))
        frame = pd.DataFrame(data)
        frame.attrs.update(self._meta())
        return frame

    def _meta(self) -> dict[str, Any]:
        units = {c: QUANTITIES[c][0] for c in QUANTITIES}
        units.update({f"motion_resistance_{k}": "N" for k in self.resistance_components})
        units.update(self.extra_units)
        return {
            "model": self.model,
            "slip_convention": self.slip_convention,
            "zero_condition": self.zero_condition.to_dict(),
            "parameters": self.parameters,
            "units": units,
            "notes": list(self.notes),
        }

    def to_dict(self) -> dict[str, Any]:
        """A JSON-safe dict: metadata, one list per quantity, and why any value is null.

        ``json.dumps(curve.to_dict(), allow_nan=False)`` always succeeds: no NaN or infinity
        is written, as a number or as a string.

        Returns
        -------
        dict
            ``model``, ``slip_convention``, ``zero_condition``, ``parameters``, ``units``,
            ``notes``, ``shape``, ``data`` (column -> nested lists of the curve's shape; see
            :meth:`columns`, plus ``trafficable``) and ``nulls``.

        Notes
        -----
        A value that is not a finite number is written as ``null``. ``nulls`` maps the
        column (or, for metadata, the dotted key) to a list of groups

        ``{"points": [i, ...], "kind": kind, "reason": text}``

        with ``points`` the indices into the flattened (C-order) data of ``shape``, and
        ``kind`` one of ``"undefined"`` (NaN: the model gives no value there),
        ``"unbounded above"`` (+inf) or ``"unbounded below"`` (-inf), so a reader can restore
        the array exactly. The locked wheel (``slip = -inf``) is ``null`` in ``slip`` with
        the reason "locked wheel: the wheel does not turn (omega = 0) ...", and its
        ``slip_index`` (v / omega, ``+inf``) is ``null`` with "v / omega has no finite value
        at the locked wheel (omega = 0)". ``nulls`` is empty when every value is finite.

        Examples
        --------
        >>> import json, numpy as np, terramech as tm
        >>> soil = tm.catalogue.soil("wong-lete-sand").replace(shear_deformation_modulus=0.025)
        >>> c = tm.traction_curve("bekker", tm.RigidWheel(radius=0.5, width=0.3), soil, 3e3,
        ...                       slip=[-np.inf, 0.0, 0.2])
        >>> d = c.to_dict()
        >>> d["data"]["slip"], d["data"]["slip_index"]
        ([None, 0.0, 0.2], [None, 0.5, 0.4])
        >>> d["nulls"]["slip"][0]["points"], d["nulls"]["slip"][0]["kind"]
        ([0], 'unbounded below')
        >>> d["nulls"]["slip"][0]["reason"][:12]
        'locked wheel'
        >>> _ = json.dumps(d, allow_nan=False)
        """
        nulls: dict[str, list[dict[str, Any]]] = {}
        out = dict(json_safe(self._meta(), nulls=nulls))
        out["shape"] = list(self.shape)
        locked = np.broadcast_to(np.isneginf(self.slip), self.shape).ravel()
        data: dict[str, Any] = {}
        for c in self.columns():
            q = np.broadcast_to(np.asarray(self.quantity(c), dtype=float), self.shape)
            finite = np.isfinite(q)
            values = q.astype(object)
            values[~finite] = None
            data[c] = values.tolist()
            if finite.all():
                continue
            groups: dict[tuple[str, str], list[int]] = {}
            flat = q.ravel()
            for i in np.flatnonzero(~finite.ravel()):
                kind = (
                    "undefined"
                    if np.isnan(flat[i])
                    else ("unbounded above" if flat[i] > 0 else "unbounded below")
                )
                why = _null_reason(c, kind, bool(locked[i]), bool(self.notes))
                groups.setdefault((kind, why), []).append(int(i))
            nulls[c] = [
                {"points": pts, "kind": kind, "reason": why} for (kind, why), pts in groups.items()
            ]
        data["trafficable"] = np.asarray(self.trafficable, dtype=bool).tolist()
        out["data"] = data
        out["nulls"] = nulls
        return out

    # ------------------------------------------------------------------ reading back
    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> TractionCurve:
        """The curve :meth:`to_dict` wrote, exactly: arrays (NaN and infinities restored from
        ``nulls``), resistance components, extras and their units, trafficability, notes,
        parameters (options included) and the zero condition.

        ``TractionCurve.from_dict(c.to_dict()).to_dict() == c.to_dict()`` for every curve, and
        the arrays are identical. The JSON that ``terramech curve --format json`` writes is
        this dict, except that a quantity the model does not predict (the sinkage and contact
        length of ``brixius`` and ``wismer_luth``) is ``null`` there, a ``nulls`` group of
        kind ``"not predicted"``, not the placeholder 0 of the model's arrays: it is read
        back as NaN.

        Parameters
        ----------
        data : mapping
            ``model``, ``zero_condition``, ``shape`` and ``data`` (required), ``units``,
            ``parameters``, ``notes``, ``nulls`` and ``slip_convention`` (optional). Columns of
            ``data``: the :data:`QUANTITIES` (the derived ``tractive_efficiency`` and ratios
            are recomputed, not read), ``motion_resistance_<part>`` before ``net_traction``
            (the resistance components), ``trafficable``, and any other column an extra
            (unit from ``units``, ``"-"`` if none).

        Raises
        ------
        ParameterError
            Not a mapping, an unknown top-level key, a missing key or column, a column whose
            unit is not the SI unit of :data:`QUANTITIES`, another slip convention, or
            values that do not fill ``shape``.

        Examples
        --------
        >>> import json, numpy as np, terramech as tm
        >>> soil = tm.catalogue.soil("wong-lete-sand").replace(shear_deformation_modulus=0.025)
        >>> c = tm.traction_curve("bekker", tm.RigidWheel(radius=0.5, width=0.3), soil, 3e3,
        ...                       slip=[-np.inf, 0.0, 0.2])
        >>> back = TractionCurve.from_dict(json.loads(json.dumps(c.to_dict())))
        >>> back.slip, np.array_equal(back.net_traction, c.net_traction, equal_nan=True)
        (array([-inf,  0. ,  0.2]), True)
        >>> back.to_dict() == c.to_dict()
        True
        """
        if not isinstance(data, Mapping):
            raise ParameterError(
                f"a curve dict must be a mapping (TractionCurve.to_dict), got {type(data).__name__}"
            )
        allowed = (*_DICT_KEYS, "nulls")
        for key in data:
            if key not in allowed:
                hint = close_matches(str(key), allowed, n=2)
                tip = f" (did you mean {', '.join(hint)}?)" if hint else ""
                raise ParameterError(
                    f"unknown key {key!r} in a curve dict{tip}; allowed: {', '.join(allowed)}"
                )
        for key in ("model", "zero_condition", "shape", "data"):
            if key not in data:
                raise ParameterError(
                    f"a curve dict needs {key!r} (as TractionCurve.to_dict writes)"
                )
        conv = data.get("slip_convention", cls.slip_convention)
        if conv != cls.slip_convention:
            raise ParameterError(
                f"the curve's slip convention is {conv!r}; terramech reads only "
                f"{cls.slip_convention!r}"
            )
        shape = data["shape"]
        if (
            not isinstance(shape, list | tuple)
            or not shape
            or not all(isinstance(n, int) and not isinstance(n, bool) and n > 0 for n in shape)
        ):
            raise ParameterError(
                f"a curve's shape must be a list of positive integers, got {shape!r}"
            )
        shape_t = tuple(int(n) for n in shape)
        nulls = data.get("nulls") or {}
        if not isinstance(nulls, Mapping):
            raise ParameterError(f"a curve dict's nulls must be a mapping, got {nulls!r}")
        meta = {k: copy.deepcopy(data.get(k)) for k in ("zero_condition", "parameters")}
        _restore_meta_nulls(meta, nulls)
        columns = data["data"]
        if not isinstance(columns, Mapping):
            raise ParameterError("a curve dict's data must map column names to values")
        units = data.get("units") or {}
        base = [q for q in QUANTITIES if q != "tractive_efficiency" and not q.endswith("_ratio")]
        missing = [q for q in base if q not in columns]
        if missing:
            raise ParameterError(f"a curve dict's data has no column {', '.join(missing)}")
        for q in QUANTITIES:
            if q in units and units[q] != QUANTITIES[q][0]:
                raise ParameterError(
                    f"column {q} is in {units[q]!r}; a curve dict has SI units "
                    f"({QUANTITIES[q][0]!r})"
                )
        arrays: dict[str, NDArray[np.float64]] = {}
        components: dict[str, NDArray[np.float64]] = {}
        extras: dict[str, NDArray[np.float64]] = {}
        seen_net = False
        for name, values in columns.items():
            if name == "trafficable":
                continue
            arr = _restore_array(name, values, shape_t, nulls.get(name, ()))
            if name in QUANTITIES:
                seen_net = seen_net or name == "net_traction"
                if name in base:  # the derived efficiency and ratios are recomputed
                    arrays[name] = arr
            elif name.startswith("motion_resistance_") and not seen_net:
                components[name[len("motion_resistance_") :]] = arr
            else:
                extras[name] = arr
        comp_cols = {f"motion_resistance_{k}" for k in components}
        extra_units = {
            str(k): str(v) for k, v in units.items() if k not in QUANTITIES and k not in comp_cols
        }
        traf = columns.get("trafficable")
        trafficable = None
        if traf is not None:
            t = np.asarray(traf, dtype=object)
            if t.shape != shape_t or not all(isinstance(v, bool) for v in t.ravel()):
                raise ParameterError(
                    f"a curve dict's trafficable must be booleans of shape {list(shape_t)}"
                )
            trafficable = t.astype(bool)
        zc = meta["zero_condition"]
        if not isinstance(zc, Mapping) or set(zc) != {"reference_radius", "condition"}:
            raise ParameterError(
                "a curve dict's zero_condition must hold reference_radius and condition, "
                f"got {zc!r}"
            )
        ref = zc["reference_radius"]
        notes = data.get("notes") or []
        if not isinstance(notes, list | tuple) or not all(isinstance(n, str) for n in notes):
            raise ParameterError("a curve dict's notes must be a list of strings")
        parameters = meta["parameters"] if meta["parameters"] is not None else {}
        if not isinstance(parameters, Mapping):
            raise ParameterError("a curve dict's parameters must be a mapping")
        return cls(
            model=str(data["model"]),
            zero_condition=ZeroCondition(
                reference_radius=math.nan if ref is None else float(ref),
                condition=str(zc["condition"]),
            ),
            resistance_components=components,
            parameters=dict(parameters),
            extras=extras,
            extra_units=extra_units,
            trafficable=trafficable,
            notes=tuple(notes),
            **arrays,
        )

    @classmethod
    def from_csv(
        cls,
        source: str | Path,
        *,
        model: str = "",
        zero_condition: ZeroCondition | None = None,
        parameters: Mapping[str, Any] | None = None,
    ) -> TractionCurve:
        """The curve of a CSV file as ``terramech curve --format csv`` writes it.

        Parameters
        ----------
        source : str or Path
            The file (or, for a string holding a line break, the CSV text itself). Headers
            ``name [unit]`` with the SI units of :data:`QUANTITIES` (as terramech writes
            them); ``motion_resistance_<part>`` columns before ``net_traction`` are the
            resistance components, any other column an extra with the unit of its header;
            ``trafficable`` holds True/False. Lines starting with ``#`` are comments.
        model : str
            The model's name (a CSV does not carry it; default empty).
        zero_condition : ZeroCondition, optional
            The slip's reference radius and zero condition (a CSV does not carry it; default
            an unknown radius, NaN, with the condition "not recorded in the CSV file").
        parameters : mapping, optional
            The running gear, soil and options (a CSV does not carry them).

        Returns
        -------
        TractionCurve
            The arrays exactly as written (``repr`` floats, ``nan``/``inf`` included; an
            empty cell, which ``terramech curve`` writes for a quantity the model does not
            predict, is NaN). The
            shape is one curve of the file's rows, or a family ``(loads, slips)`` where the
            slip column repeats one grid with one load per block (``--load 2kN,4kN``);
            higher-dimensional shapes come back flattened per load row only as far as that
            rule finds them.

        Notes
        -----
        A CSV holds only the columns. What it cannot carry — the model, the running gear,
        soil and options, the zero condition, the notes and the reason of each missing
        value — comes back only from the JSON (:meth:`from_dict`) or from the arguments
        here. A file of measurements in other units is read by
        :func:`terramech.analysis.measurements.read_measured`.

        Raises
        ------
        ParameterError
            A header that is not ``name [unit]``, a unit that is not SI, a missing column,
            a repeated column, or a value that is not a number.
        """
        text = str(source) if isinstance(source, str) and "\n" in source else None
        where = "CSV text" if text is not None else str(source)
        if text is None:
            text = Path(source).read_text(encoding="utf-8-sig")
        lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
        rows = list(csv.reader(lines))
        if len(rows) < 2:
            raise ParameterError(f"{where}: needs a header line and at least one data line")
        names: list[str] = []
        units: dict[str, str] = {}
        for h in rows[0]:
            m = _CSV_HEADER.match(h)
            if m is None:
                raise ParameterError(f"{where}: cannot read column header {h!r} ('name [unit]')")
            name, unit = m.group(1), (m.group(2) or "").strip()
            if name in names:
                raise ParameterError(f"{where}: column {name!r} appears twice")
            names.append(name)
            if name != "trafficable":
                units[name] = unit or "-"
        base = [q for q in QUANTITIES if q != "tractive_efficiency" and not q.endswith("_ratio")]
        missing = [q for q in base if q not in names]
        if missing:
            raise ParameterError(
                f"{where}: not a traction-curve CSV (no column {', '.join(missing)}); "
                "measurements are read by terramech.analysis.measurements.read_measured"
            )
        for q in QUANTITIES:
            if (
                q in units
                and units[q] != QUANTITIES[q][0]
                and not (QUANTITIES[q][0] == "-" and units[q] in ("", "-"))
            ):
                raise ParameterError(
                    f"{where}: column {q} is in {units[q]!r}; TractionCurve.from_csv reads the "
                    f"SI units terramech writes ({QUANTITIES[q][0]!r}); measurements in other "
                    "units are read by terramech.analysis.measurements.read_measured"
                )
        cols: dict[str, list[Any]] = {n: [] for n in names}
        for i, row in enumerate(rows[1:], start=1):
            if len(row) != len(names):
                raise ParameterError(
                    f"{where}: data row {i} has {len(row)} values, expected {len(names)}"
                )
            for n, v in zip(names, row, strict=True):
                if n == "trafficable":
                    low = v.strip().lower()
                    if low not in ("true", "false"):
                        raise ParameterError(
                            f"{where}: trafficable on data row {i} must be True or False, got {v!r}"
                        )
                    cols[n].append(low == "true")
                    continue
                if not v.strip():  # an empty cell: no value (a quantity not predicted)
                    cols[n].append(math.nan)
                    continue
                try:
                    cols[n].append(float(v))
                except ValueError:
                    raise ParameterError(
                        f"{where}: {n} on data row {i} is not a number: {v!r}"
                    ) from None
        slip = np.array(cols["slip"], dtype=float)
        load = np.array(cols["load"], dtype=float)
        shape = _csv_shape(slip, load)
        data: dict[str, Any] = {}
        for n in names:
            data[n] = np.array(cols[n]).reshape(shape)
        arrays = {q: data[q] for q in base}
        components: dict[str, NDArray[np.float64]] = {}
        extras: dict[str, NDArray[np.float64]] = {}
        seen_net = False
        for n in names:
            if n in QUANTITIES:
                seen_net = seen_net or n == "net_traction"
            elif n == "trafficable":
                continue
            elif n.startswith("motion_resistance_") and not seen_net:
                components[n[len("motion_resistance_") :]] = data[n]
            else:
                extras[n] = data[n]
        return cls(
            model=model,
            zero_condition=zero_condition
            or ZeroCondition(reference_radius=math.nan, condition=CSV_ZERO_CONDITION),
            resistance_components=components,
            parameters=dict(parameters or {}),
            extras=extras,
            extra_units={n: units[n] for n in extras},
            trafficable=data.get("trafficable"),
            **arrays,
        )

    # ------------------------------------------------------------------ lookup
    def at(self, slip: ArrayLike) -> dict[str, NDArray[np.float64]]:
        """Every quantity interpolated linearly in slip (along the last axis).

        Parameters
        ----------
        slip : float or array_like
            S296 slip within the curve's range.

        Returns
        -------
        dict
            Quantity name -> value(s), for the columns of :meth:`to_frame`.
        """
        s_new = check_range("slip", slip, le=1.0)
        grid = self.slip.reshape(-1, self.shape[-1])[0] if self.slip.ndim else self.slip
        finite = np.isfinite(grid)
        lo, hi = float(np.min(grid[finite])), float(np.max(grid[finite]))
        if np.any(s_new < lo - 1e-12) or np.any(s_new > hi + 1e-12):
            raise ParameterError(
                f"slip must lie within the curve's range [{lo:g}, {hi:g}], got "
                f"{float(np.atleast_1d(s_new)[np.atleast_1d((s_new < lo) | (s_new > hi))][0]):g}"
            )
        order = np.argsort(grid[finite])
        g = grid[finite][order]
        out: dict[str, NDArray[np.float64]] = {}
        for c in self.columns():
            q = np.asarray(self.quantity(c), dtype=float)
            if q.ndim == 0:
                out[c] = q
                continue
            q2 = q.reshape(-1, q.shape[-1])[:, finite][:, order]
            vals = np.array([np.interp(s_new, g, row) for row in q2])
            out[c] = vals.reshape((*q.shape[:-1], *np.shape(s_new)))
        return out

    def peak(self, name: str = "net_traction") -> dict[str, float]:
        """Slip and value of the maximum of a quantity (first row for 2-D curves)."""
        q = np.asarray(self.quantity(name), dtype=float).reshape(-1, self.shape[-1])[0]
        s = self.slip.reshape(-1, self.shape[-1])[0]
        i = int(np.nanargmax(q))
        return {"slip": float(s[i]), name: float(q[i])}

    # ------------------------------------------------------------------ plotting
    def describe(self) -> str:
        """One line on what was run: model, soil, running gear and load(s) [kN or N].

        Used as the title of :meth:`plot`, e.g. ``"wong_reece on Dry sand (Shibly et al.
        2005); rigid wheel R = 500 mm, b = 300 mm; W = 1.5 kN"``.
        """
        soil = self.parameters.get("soil", {}) or {}
        gear = self.parameters.get("running_gear", {}) or {}
        parts = [f"{self.model} on {soil.get('name') or soil.get('id') or 'soil'}"]
        if gear.get("type") == "rigid_wheel":
            r_mm, b_mm = gear["radius"] * 1e3, gear["width"] * 1e3
            text = f"rigid wheel R = {r_mm:.4g} mm, b = {b_mm:.4g} mm"
            if gear.get("grouser_height"):
                text += f", grousers {gear['grouser_height'] * 1e3:.3g} mm"
            parts.append(text)
        elif gear.get("type") == "tyre":
            text = f"tyre {gear.get('id') or gear.get('name') or ''}".rstrip()
            if gear.get("inflation_pressure") is not None:
                text += f" at {gear['inflation_pressure'] / 1e3:.4g} kPa"
            parts.append(text)
        loads = np.unique(np.ravel(self.load))
        big = bool(np.max(np.abs(loads)) >= 1e3) if loads.size else True
        k, unit = (1e-3, "kN") if big else (1.0, "N")
        if loads.size > 6:  # a load that changes along the curve (load transfer): its range
            text = f"{loads.min() * k:.4g} to {loads.max() * k:.4g}"
        else:
            text = ", ".join(f"{w * k:.4g}" for w in loads)
        parts.append(f"W = {text} {unit}")
        return "; ".join(parts)

    def plot(
        self,
        ax: Axes | None = None,
        quantities: Sequence[str] = ("net_traction", "gross_traction", "motion_resistance"),
        efficiency: bool = True,
        label: str | None = None,
    ) -> Axes:
        """Plot forces against slip (and tractive efficiency on a second axis).

        The title says what was run (:meth:`describe`). The legend never covers the curves:
        on a figure of its own (or one whose axes are only this one and its efficiency
        twin, with a constrained layout) it goes below the axes, outside them; otherwise at
        matplotlib's ``"best"`` place. Returns the axes of the forces. Works without a
        display (Agg backend in scripts).
        """
        import textwrap

        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7.5, 5.2), layout="constrained")
        rows_s = self.slip.reshape(-1, self.shape[-1]) if self.slip.ndim else self.slip[None]
        loads = self.load.reshape(-1, self.shape[-1])[:, 0] if self.load.ndim else [self.load]
        styles = ["-", "--", ":", "-."]
        for qi, name in enumerate(quantities):
            q = np.asarray(self.quantity(name)).reshape(rows_s.shape)
            for r in range(rows_s.shape[0]):
                tag = f" W={float(loads[r]) / 1e3:.3g} kN" if rows_s.shape[0] > 1 else ""
                prefix = f"{label}: " if label else ""
                ax.plot(
                    rows_s[r],
                    q[r] / 1e3,
                    styles[qi % 4],
                    color=f"C{r if rows_s.shape[0] > 1 else qi}",
                    label=f"{prefix}{name.replace('_', ' ')}{tag}",
                )
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.axvline(0.0, color="0.6", lw=0.8)
        ax.set_xlabel("slip (ASAE S296 travel reduction) [-]")
        ax.set_ylabel("force [kN]")
        ax.set_title("\n".join(textwrap.wrap(self.describe(), 80)), fontsize=9)
        ax.grid(True, alpha=0.3)
        handles, labels = ax.get_legend_handles_labels()
        axes_of_plot = [ax]
        if efficiency:
            ax2 = ax.twinx()
            axes_of_plot.append(ax2)
            te = self.tractive_efficiency.reshape(rows_s.shape)
            family = rows_s.shape[0] > 1
            for r in range(rows_s.shape[0]):
                ax2.plot(
                    rows_s[r],
                    te[r],
                    color=f"C{r}" if family else "0.35",
                    lw=1.0,
                    ls="-.",
                    label="tractive efficiency"
                    + (f" W={float(loads[r]) / 1e3:.3g} kN" if family else ""),
                )
            ax2.set_ylabel("tractive efficiency [-]")
            ax2.set_ylim(0.0, 1.0)
            h2, l2 = ax2.get_legend_handles_labels()
            handles, labels = handles + h2, labels + l2
        fig = ax.figure
        engine = fig.get_layout_engine() if hasattr(fig, "get_layout_engine") else None
        own = set(fig.axes) <= set(axes_of_plot)
        if own and type(engine).__name__ == "ConstrainedLayoutEngine":
            ncol = min(len(labels), 4 if len(labels) != 5 else 3)
            fig.legend(handles, labels, fontsize="small", loc="outside lower center", ncols=ncol)
        else:
            ax.legend(handles, labels, fontsize="small", loc="best")
        return ax
