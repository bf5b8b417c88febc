"""Empirical single-tyre traction after ASABE D497 (Brixius 1987) and Wismer & Luth (1974).

Wheel layer. Both models predict the traction ratios of an agricultural tyre from a cone
index and the tyre's size and load alone; they know nothing of Bekker moduli. The pieces
(:func:`mobility_number`, :func:`tyre_deflection`, :func:`hard_surface_rolling_radius`,
:func:`brixius_ratios`) are public so that :mod:`terramech.vehicle.tractor` uses the same
arithmetic as the registered models.

Coefficients come from the catalogue (``catalogue/data/traction_coefficients.toml``), where
each set carries its source and whether it could be verified: both the bias-ply and the
radial-ply sets are corroborated by independent public code (see
:func:`terramech.catalogue.traction_coefficients`).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from terramech._validation import check_range
from terramech.catalogue import traction_coefficients
from terramech.catalogue._loader import load_traction_coefficients
from terramech.curve import TractionCurve
from terramech.errors import MissingParameterError, OutOfRangeWarning, ParameterError
from terramech.kinematics import ZeroCondition, slip_index_from_travel_reduction
from terramech.registry import register
from terramech.running_gear import Tyre
from terramech.terrain.soil import Soil

__all__ = [
    "BRIXIUS_REFERENCE",
    "WISMER_LUTH_REFERENCE",
    "brixius",
    "brixius_ratios",
    "coefficients_for",
    "hard_surface_rolling_radius",
    "mobility_number",
    "towed_slip",
    "tyre_deflection",
    "warn_outside_validity",
    "wismer_luth",
]

BRIXIUS_REFERENCE = (
    "Brixius W.W. (1987) Traction prediction equations for bias ply tires, ASAE Paper "
    "87-1622; ASAE/ASABE D497 (Agricultural machinery management data, D497.5 2006), "
    "traction section"
)
WISMER_LUTH_REFERENCE = (
    "Wismer R.D., Luth H.J. (1974) Off-road traction prediction for wheeled vehicles, "
    "Trans. ASAE 17(1):8-10, 14, doi:10.13031/2013.36774"
)

#: Keys of a coefficient set.
COEFFICIENT_KEYS = ("C1", "C2", "C3", "C4", "C5", "C6")


def coefficients_for(
    construction: str, coefficients: Mapping[str, float] | None = None
) -> dict[str, float]:
    """The six D497 coefficients for a construction, or the user's own (validated).

    Parameters
    ----------
    construction : {"bias", "radial"}
        Tyre construction; selects the catalogue set when ``coefficients`` is None.
    coefficients : mapping, optional
        ``C1`` .. ``C6`` [-] to use instead (e.g. from a local calibration).

    Returns
    -------
    dict
        ``C1`` .. ``C6`` [-].
    """
    if coefficients is None:
        table = traction_coefficients(construction)
        return {k: float(table[k]) for k in COEFFICIENT_KEYS}
    if not isinstance(coefficients, Mapping):
        raise ParameterError(
            f"coefficients must be a mapping of C1..C6, got {type(coefficients).__name__}"
        )
    missing = [k for k in COEFFICIENT_KEYS if k not in coefficients]
    extra = sorted(set(coefficients) - set(COEFFICIENT_KEYS))
    if missing or extra:
        raise ParameterError(
            f"coefficients must have exactly the keys C1..C6; missing {missing}, unknown {extra}"
        )
    out = {}
    for k in COEFFICIENT_KEYS:
        out[k] = float(check_range(f"coefficient {k}", coefficients[k], unit="-", ge=0.0))
    return out


def mobility_number(
    cone_index: ArrayLike,
    load: ArrayLike,
    *,
    section_width: float,
    overall_diameter: float,
    section_height: float,
    deflection: ArrayLike,
) -> NDArray[np.float64]:
    """The Brixius mobility number Bn [-] (D497; the MF 5290 study's Eqs. 13-14).

    Parameters
    ----------
    cone_index : array_like
        Cone index CI [Pa] of the soil the tyre runs on.
    load : array_like
        Vertical load W on the tyre [N].
    section_width : float
        Unloaded section width b [m].
    overall_diameter : float
        Unloaded overall diameter d [m].
    section_height : float
        Section height h [m].
    deflection : array_like
        Tyre deflection delta [m] (see :func:`tyre_deflection`).

    Returns
    -------
    ndarray
        ``Bn = (CI b d / W) (1 + 5 delta/h) / (1 + 3 b/d)``.

    Notes
    -----
    The extracted text of the MF 5290 study prints Eq. 13 as
    ``Bn = IC0 b d / R (1 + 5 delta/h) / (1 + 3 b/d)`` with the fraction bars lost; the grouping
    above is the one of Brixius (1987) and D497. Dimensionless in any consistent units (Pa, m,
    N here).

    Examples
    --------
    >>> round(float(mobility_number(1.2e6, 1.1e4, section_width=0.467, overall_diameter=1.607,
    ...                             section_height=0.397, deflection=0.04)), 3)
    65.772
    """
    ci = np.asarray(cone_index, dtype=float)
    w = np.asarray(load, dtype=float)
    dfl = np.asarray(deflection, dtype=float)
    b, d, h = section_width, overall_diameter, section_height
    return np.asarray((ci * b * d / w) * (1.0 + 5.0 * dfl / h) / (1.0 + 3.0 * b / d), dtype=float)


def towed_slip(
    bn: ArrayLike, *, coefficients: Mapping[str, float], adjustment_factor: float = 1.0
) -> NDArray[np.float64]:
    """The slip at which the D497 gross traction (and so the axle torque) is zero [-].

    Parameters
    ----------
    bn : array_like
        Mobility number Bn [-], > 0.
    coefficients : mapping
        ``C1`` .. ``C6`` [-] (:func:`coefficients_for`).
    adjustment_factor : float
        K [-] (see :func:`brixius_ratios`).

    Returns
    -------
    ndarray
        ``s_t = -ln(1 + C4 / (K C1 (1 - exp(-C2 Bn)))) / C3`` (< 0): the towed point of the
        D497 curve, a few tenths of a per cent of braking slip on firm soil.

    Examples
    --------
    >>> round(float(towed_slip(40.0, coefficients=coefficients_for("bias"))), 6)
    -0.006035
    """
    c = coefficients
    a = adjustment_factor * c["C1"] * (1.0 - np.exp(-c["C2"] * np.asarray(bn, dtype=float)))
    return np.asarray(-np.log1p(c["C4"] / a) / c["C3"], dtype=float)


def brixius_ratios(
    bn: ArrayLike,
    slip: ArrayLike,
    *,
    coefficients: Mapping[str, float],
    adjustment_factor: float = 1.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Gross-traction and motion-resistance ratios of a driven tyre (D497).

    Parameters
    ----------
    bn : array_like
        Mobility number Bn [-], > 0.
    slip : array_like
        Travel reduction s [-] (hard-surface zero condition), < 1. D497 covers driving slip
        0 <= s < 1; braking slips are treated as in the Notes.
    coefficients : mapping
        ``C1`` .. ``C6`` [-] (:func:`coefficients_for`).
    adjustment_factor : float
        The MF 5290 study's factor K [-] on the soil's traction term (Eqs. 11-12); 1 is D497 as
        published.

    Returns
    -------
    (ndarray, ndarray)
        ``GT/W = K C1 (1 - exp(-C2 Bn)) (1 - exp(-C3 s)) + C4`` and
        ``MR/W = C5/Bn + C4 + C6 s / sqrt(Bn)`` for driving slip.

    Notes
    -----
    K multiplies the slip-dependent traction term only, not C4. C4 is the tyre's
    hard-surface rolling resistance; it is in both GT and MR and cancels in NT = GT - MR,
    so ``NT(s = 0) = -C5 W / Bn < 0`` for every K. The MF 5290 study's Eqs. 11-12 lost their
    brackets in extraction and can be read either way. Reading K over C4 as well gives
    ``NT(0) = ((K - 1) C4 - C5/Bn) W``. For K > 1 on firm soil that is a pull at zero slip:
    with a braking slip it gave tractive efficiencies of 4e5.

    Braking (s < 0) is outside D497. The gross traction follows the D497 curve below zero
    slip down to its towed point ``s_t`` (:func:`towed_slip`, where GT and the torque are
    zero). Below ``s_t`` it is held at zero: the tyre is treated as towed, and D497 has no
    braking force to give. The motion resistance for s < 0 is the towed-wheel value
    ``C5/Bn + C4`` (the slip-sinkage term C6 s / sqrt(Bn) is a driving term; taken
    negative it would let MR fall below the towed value, and below zero at large braking
    slips). The ratios are continuous at s = 0 and at s_t, and the
    resistance is never negative.

    Examples
    --------
    >>> gt, mr = brixius_ratios(40.0, 0.15, coefficients=coefficients_for("bias"))
    >>> round(float(gt), 5), round(float(mr), 5)
    (0.62342, 0.07686)
    """
    c = coefficients
    b = np.asarray(bn, dtype=float)
    s = np.asarray(slip, dtype=float)
    s_t = towed_slip(b, coefficients=c, adjustment_factor=adjustment_factor)
    s_gt = np.maximum(s, s_t)  # no exp overflow at large braking slips
    gt = (
        adjustment_factor * c["C1"] * (1.0 - np.exp(-c["C2"] * b)) * (1.0 - np.exp(-c["C3"] * s_gt))
        + c["C4"]
    )
    gt = np.where(s < s_t, 0.0, gt)  # held at the towed point (exactly 0, not round-off)
    mr = c["C5"] / b + c["C4"] + c["C6"] * np.maximum(s, 0.0) / np.sqrt(b)
    return np.asarray(gt, dtype=float), np.asarray(mr, dtype=float)


def tyre_deflection(
    tyre: Tyre,
    load: ArrayLike,
    *,
    deflection: ArrayLike | None = None,
    inflation_pressure: float | None = None,
) -> tuple[NDArray[np.float64], str]:
    """The tyre deflection delta used by D497 [m], and how it was obtained.

    Parameters
    ----------
    tyre : Tyre
        The tyre (section width b, overall diameter d, section height h [m]).
    load : array_like
        Vertical load W [N].
    deflection : array_like, optional
        A known deflection [m] (data book or measurement); used as given.
    inflation_pressure : float, optional
        Inflation pressure p [Pa]; default ``tyre.inflation_pressure``.

    Returns
    -------
    (ndarray, str)
        Deflection [m] broadcast to the load, and a sentence saying which rule gave it.

    Notes
    -----
    D497 takes the deflection as a tyre property and gives no law for it. In order:

    1. ``deflection`` given: used (a data-book value).
    2. ``tyre.static_loaded_radius`` set: ``delta = d/2 - r_s``, the MF 5290 study's Eqs. 16-17 (a
       data-book static loaded radius; taken as independent of the actual load, as the MF 5290 study
       does).
    3. a tyre stiffness known (``vertical_stiffness`` or ``K_c + K_p p``): ``delta = W / K``.
    4. an inflation pressure known: ``delta = W / (pi p sqrt(b d))``. ASSUMPTION: the
       contact is an ellipse of axes 2 sqrt(d delta) and 2 sqrt(b delta) (area
       ``pi delta sqrt(b d)``) carrying a mean pressure equal to the inflation pressure,
       the carcass's own stiffness neglected. It makes the deflection grow with load and fall
       with pressure, which is what the two pressures of the MF 5290 study need, but it is a first
       estimate, not a data-book value; it gives deflection ratios delta/h of about 0.07-0.09
       for the MF5290 tyres at their static loads.

    Otherwise :class:`MissingParameterError`. The deflection must stay below the section
    height.

    Examples
    --------
    >>> t = Tyre.from_size("18.4-32", inflation_pressure=1.1e5)
    >>> dfl, how = tyre_deflection(t, 1.1e4)
    >>> round(float(dfl), 5), how.split(":")[0]
    (0.03673, 'elliptic contact at the inflation pressure')
    """
    w = check_range("load", load, unit="N", gt=0.0)
    h = float(tyre.section_height or 0.0)
    if deflection is not None:
        dfl = np.broadcast_to(
            check_range("deflection", deflection, unit="m", gt=0.0, lt=h), w.shape
        ).astype(float)
        how = "given: deflection supplied by the caller"
    elif tyre.static_loaded_radius is not None:
        dfl = np.full(w.shape, tyre.radius - tyre.static_loaded_radius)
        how = (
            "static loaded radius: delta = d/2 - r_s (the MF 5290 study's Eqs. 16-17, data-book "
            "value, independent of the actual load)"
        )
    elif tyre.vertical_stiffness is not None or (
        tyre.carcass_stiffness is not None
        and tyre.pressure_stiffness is not None
        and (inflation_pressure or tyre.inflation_pressure) is not None
    ):
        k = tyre.stiffness(inflation_pressure)
        dfl = w / k
        how = f"stiffness: delta = W / K with K = {k:.5g} N/m"
    else:
        p = tyre.inflation_pressure if inflation_pressure is None else inflation_pressure
        if p is None:
            raise MissingParameterError(
                f"tyre {tyre.label!r} has no deflection rule: give deflection=, a "
                "static_loaded_radius, a stiffness or an inflation_pressure"
            )
        p = float(check_range("inflation_pressure", p, unit="Pa", gt=0.0))
        dfl = w / (math.pi * p * math.sqrt(tyre.section_width * tyre.overall_diameter))
        how = (
            f"elliptic contact at the inflation pressure: delta = W / (pi p sqrt(b d)), "
            f"p = {p:.6g} Pa (assumption, carcass stiffness neglected)"
        )
    dfl = np.asarray(dfl, dtype=float)
    if np.any(dfl >= h):
        raise ParameterError(
            f"tyre {tyre.label!r}: deflection must be < section height {h:g} m, got "
            f"{float(np.max(dfl)):.4g} m ({how.split(':')[0]}); the tyre is overloaded or "
            "under-inflated"
        )
    return dfl, how


def hard_surface_rolling_radius(tyre: Tyre, deflection: ArrayLike) -> NDArray[np.float64]:
    """Rolling radius on a hard surface [m], the S296 / D497 zero condition.

    Parameters
    ----------
    tyre : Tyre
        The tyre (overall diameter d [m]).
    deflection : array_like
        Tyre deflection delta [m].

    Notes
    -----
    ``r = d/2 - delta/3``. ASSUMPTION: the usual estimate of a pneumatic tyre's effective
    rolling radius, between the free radius and the static loaded radius d/2 - delta
    (Wong, Theory of Ground Vehicles, Ch. 1); neither D497 nor the MF 5290 study prints one. Used
    for the slip reference, the wheel torque (the MF 5290 study's Eqs. 18-19) and the tractor's
    kinematic ratio (Eq. 15).

    Examples
    --------
    >>> t = Tyre.from_size("18.4-32")
    >>> round(float(hard_surface_rolling_radius(t, 0.03)), 5)
    0.79366
    """
    return np.asarray(tyre.radius - np.asarray(deflection, dtype=float) / 3.0, dtype=float)


def warn_outside_validity(
    *,
    mobility: ArrayLike | None = None,
    deflection_ratio: ArrayLike | None = None,
    width_diameter_ratio: float | None = None,
    model: str = "brixius",
    stacklevel: int = 3,
) -> list[str]:
    """Issue :class:`OutOfRangeWarning` for inputs outside the stated D497 range.

    Parameters
    ----------
    mobility : array_like, optional
        Mobility numbers Bn [-].
    deflection_ratio : array_like, optional
        delta / h [-].
    width_diameter_ratio : float, optional
        b / d [-].
    model : str
        Name for the message.
    stacklevel : int
        Passed to :func:`warnings.warn`.

    Returns
    -------
    list of str
        The messages issued (also suitable for ``TractionCurve.notes``).
    """
    val = load_traction_coefficients()["validity"]
    checks = (
        ("mobility number Bn", mobility, val["mobility_number"]),
        ("deflection ratio delta/h", deflection_ratio, val["deflection_ratio"]),
        ("width/diameter ratio b/d", width_diameter_ratio, val["width_diameter_ratio"]),
    )
    out = []
    for name, value, (lo, hi) in checks:
        if value is None:
            continue
        arr = np.asarray(value, dtype=float)
        if arr.size and (np.any(arr < lo) or np.any(arr > hi)):
            msg = (
                f"{name} {float(np.min(arr)):.4g}..{float(np.max(arr)):.4g} outside the range "
                f"[{lo:g}, {hi:g}] quoted for model {model!r} (range not confirmed against "
                "the standard's text)"
            )
            warnings.warn(msg, OutOfRangeWarning, stacklevel=stacklevel)
            out.append(msg)
    return out


def _load_and_slip(
    model: str, load: ArrayLike, slip: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Load and slip as broadcast float arrays, refusing empty ones (clear error)."""
    w = np.asarray(load, dtype=float)
    s = np.asarray(slip, dtype=float)
    for name, arr in (("load", w), ("slip", s)):
        if arr.size == 0:
            raise ParameterError(
                f"{name} for model {model!r} must hold at least one value, got an empty array "
                f"of shape {arr.shape}"
            )
    try:
        s, w = np.broadcast_arrays(s, w)
    except ValueError:
        raise ParameterError(
            f"load of shape {w.shape} does not broadcast against slip of shape {s.shape} "
            f"(model {model!r})"
        ) from None
    return w.astype(float), s.astype(float)


def _zero(radius: NDArray[np.float64], how: str) -> ZeroCondition:
    r0 = float(np.ravel(radius)[0])
    vary = (
        " (first load; the radius varies with the load, see rolling_radius)"
        if np.ptp(radius) > 0
        else ""
    )
    return ZeroCondition(
        r0,
        "self-propelled on a hard surface (ASAE S296 / D497 travel reduction); rolling "
        f"radius d/2 - delta/3 with delta from {how}{vary}",
    )


@register(
    "brixius",
    family="empirical",
    running_gear=(Tyre,),
    required=("cone_index",),
    reference=BRIXIUS_REFERENCE,
    summary="ASABE D497 traction: mobility number, gross traction and motion resistance ratios",
    validity={"slip": (0.0, 1.0, "(driving slip only)")},
    not_predicted=("sinkage", "contact_length"),
)
def brixius(
    running_gear: Tyre,
    soil: Soil,
    load: NDArray[np.float64],
    slip: NDArray[np.float64],
    *,
    driven: bool = True,
    adjustment_factor: float = 1.0,
    deflection: float | None = None,
    coefficients: dict[str, float] | None = None,
) -> TractionCurve:
    """ASABE D497 (Brixius 1987) traction of a single agricultural tyre.

    Parameters
    ----------
    running_gear : Tyre
        The tyre: section width b, overall diameter d, section height h [m] and
        construction (selects the coefficient set).
    soil : Soil
        Needs ``cone_index`` [Pa]; no other field is used.
    load : ndarray
        Vertical load W [N] (broadcast with slip).
    slip : ndarray
        Travel reduction s [-] relative to the hard-surface rolling radius.
    driven : bool
        True: a driven wheel (D497 gross traction and motion resistance). False: a towed
        wheel, which D497 gives no gross traction and the motion resistance
        ``W (C5/Bn + C4)`` whatever the slip [-].
    adjustment_factor : float
        The MF 5290 study's adjustment factor K [-] (Eqs. 11-12) on the soil's traction term of the
        gross traction (not on C4; see :func:`brixius_ratios`), 0 < K <= 2; 1 is the
        standard as published.
    deflection : float, optional
        Tyre deflection delta [m] (data-book value). Default: :func:`tyre_deflection`.
    coefficients : dict, optional
        ``C1`` .. ``C6`` [-] replacing the catalogue set of the tyre's construction.

    Returns
    -------
    TractionCurve
        Motion resistance in one component, ``d497`` (the standard does not split it);
        extras ``mobility_number`` [-], ``deflection`` [m].

    Notes
    -----
    Equations (D497; the MF 5290 study's Eqs. 3-4, 11-14):

    - ``Bn = (CI b d / W) (1 + 5 delta/h) / (1 + 3 b/d)`` (:func:`mobility_number`);
    - ``GT = W [K C1 (1 - exp(-C2 Bn)) (1 - exp(-C3 s)) + C4]``;
    - ``MR = W [C5/Bn + C4 + C6 s / sqrt(Bn)]``; ``NT = GT - MR``;
    - torque = GT r, r = d/2 - delta/3 (:func:`hard_surface_rolling_radius`).

    Bias-ply (corroborated): C = 0.88, 0.1, 7.5, 0.04, 1.0, 0.5. Radial-ply (corroborated
    by an independent public tyre code, see the catalogue): 0.88, 0.1, 9.5, 0.0325, 0.9,
    0.5. The MF 5290 study's own numbering differs: its C1, C2, C3 are D497's C3, C4, C5.

    The zero condition is D497's: travel reduction relative to the rolling radius of the
    tyre self-propelled on a hard surface. The MF 5290 study's field tests instead took zero slip
    with no drawbar load on the test soil (S296.4); see :mod:`terramech.vehicle.tractor`.

    Validity: driving slip only. For braking points (s < 0) the gross traction follows the
    D497 curve down to its towed point s_t (:func:`towed_slip`, torque zero, a fraction of
    a per cent below zero on firm soil). Below s_t it is held at zero, and the motion
    resistance is the towed-wheel value ``W (C5/Bn + C4)``: D497 gives no braking force.
    These points are flagged ``trafficable = False``, warned about and noted. The result is
    bounded and continuous across s = 0, and the resistance is >= 0. ``s = -inf`` is
    rejected. Empty load or slip arrays are rejected. Mobility number,
    deflection ratio and b/d outside the ranges of ``traction_coefficients.toml`` (as
    commonly quoted, not confirmed against the standard's text) give an
    :class:`OutOfRangeWarning`. D497 predicts neither sinkage nor contact length: both are a
    placeholder 0, said so in ``notes`` (the CLI's tables print "—", its CSV an empty cell,
    its JSON null).

    References
    ----------
    Brixius (1987), ASAE Paper 87-1622; ASAE D497.5 (2006); Goering et al. (2003)
    Off-road vehicle engineering principles, ASAE.

    Examples
    --------
    >>> import terramech as tm
    >>> tyre = tm.catalogue.tyre("pirelli-tm95-18.4-32")
    >>> soil = tm.catalogue.soil("u650-test-field").replace(cone_index=1.2e6)
    >>> c = tm.traction_curve("brixius", tyre, soil, 1.1e4, slip=[0.1, 0.2], deflection=0.04)
    >>> [round(float(x), 1) for x in c.net_traction]
    [4865.4, 7206.9]
    """
    tyre = running_gear
    if isinstance(driven, bool) is False:
        raise ParameterError(f"option driven must be true or false, got {driven!r}")
    k = float(check_range("adjustment_factor", adjustment_factor, unit="-", gt=0.0, le=2.0))
    load, slip = _load_and_slip("brixius", load, slip)
    if np.any(np.isinf(slip)):
        raise ParameterError(
            "slip must be finite for model 'brixius' (D497 does not cover the locked wheel), "
            "got -inf"
        )
    coef = coefficients_for(tyre.construction, coefficients)
    dfl, how = tyre_deflection(tyre, load, deflection=deflection)
    assert soil.cone_index is not None and tyre.section_height is not None
    bn = mobility_number(
        soil.cone_index,
        load,
        section_width=tyre.section_width,
        overall_diameter=tyre.overall_diameter,
        section_height=tyre.section_height,
        deflection=dfl,
    )
    notes = warn_outside_validity(
        mobility=bn,
        deflection_ratio=dfl / tyre.section_height,
        width_diameter_ratio=tyre.section_width / tyre.overall_diameter,
        stacklevel=4,
    )
    braking = slip < 0
    if np.any(braking):
        notes.append(
            "D497 covers driving slip only: for s < 0 the gross traction follows the D497 "
            "curve down to its towed point (torque 0) and is held at zero below it, with the "
            "towed-wheel resistance W (C5/Bn + C4); these points are marked not trafficable"
        )
    if driven:
        gt_ratio, mr_ratio = brixius_ratios(bn, slip, coefficients=coef, adjustment_factor=k)
    else:
        gt_ratio = np.zeros_like(bn)
        mr_ratio = coef["C5"] / bn + coef["C4"]
        notes.append("towed wheel: no gross traction, motion resistance W (C5/Bn + C4)")
    verified = (
        traction_coefficients(tyre.construction)["verified"] if coefficients is None else True
    )
    if not verified:
        notes.append(
            f"the {tyre.construction}-ply D497 coefficients are UNVERIFIED (see "
            "terramech.catalogue.traction_coefficients)"
        )
    notes.append(
        "D497 predicts no sinkage or contact length: both are a placeholder 0 in the "
        "curve, not a prediction"
    )
    gt = gt_ratio * load
    return _ratio_curve(
        "brixius",
        tyre,
        slip,
        load,
        gt,
        mr_ratio * load,
        dfl,
        how,
        component="d497",
        parameters=_parameters(tyre, soil, driven, k, dfl, coef, how),
        extras={
            "mobility_number": np.broadcast_to(bn, gt.shape),
            "deflection": dfl + np.zeros_like(gt),
        },
        extra_units={"mobility_number": "-", "deflection": "m"},
        trafficable=~braking,
        notes=notes,
    )


def _ratio_curve(
    model: str,
    tyre: Tyre,
    slip: NDArray[np.float64],
    load: NDArray[np.float64],
    gross_traction: NDArray[np.float64],
    motion_resistance: NDArray[np.float64],
    deflection: NDArray[np.float64],
    how: str,
    *,
    component: str,
    parameters: dict[str, Any],
    extras: dict[str, NDArray[np.float64]],
    extra_units: dict[str, str],
    trafficable: NDArray[np.bool_],
    notes: list[str],
) -> TractionCurve:
    """The curve of a ratio model (D497, Wismer-Luth): no sinkage, hard-surface radius."""
    gt = gross_traction
    mr = np.broadcast_to(motion_resistance, gt.shape).astype(float)
    radius = np.broadcast_to(hard_surface_rolling_radius(tyre, deflection), gt.shape).astype(float)
    zeros = np.zeros_like(gt)
    return TractionCurve(
        model=model,
        slip=slip,
        load=load,
        sinkage=zeros,
        contact_length=zeros,
        gross_traction=gt,
        motion_resistance=mr,
        net_traction=gt - mr,
        torque=gt * radius,
        rolling_radius=radius,
        slip_index=slip_index_from_travel_reduction(slip, radius),
        zero_condition=_zero(radius, how),
        resistance_components={component: mr},
        parameters=parameters,
        extras=extras,
        extra_units=extra_units,
        trafficable=trafficable,
        notes=tuple(notes),
    )


def _parameters(
    tyre: Tyre,
    soil: Soil,
    driven: bool,
    k: float,
    dfl: NDArray[np.float64],
    coef: Mapping[str, float],
    how: str,
) -> dict[str, Any]:
    return {
        "running_gear": tyre.to_dict(),
        "soil": soil.to_dict(),
        "options": {"driven": driven, "adjustment_factor": k},
        "coefficients": dict(coef),
        "deflection_rule": how,
        "deflection_first": float(np.ravel(dfl)[0]),
    }


@register(
    "wismer_luth",
    family="empirical",
    running_gear=(Tyre,),
    required=("cone_index",),
    reference=WISMER_LUTH_REFERENCE,
    summary="Wismer-Luth wheel numeric Cn: pull and torque ratios of a bias tyre from cone index",
    validity={"slip": (0.0, 1.0, "(driving slip only)")},
    not_predicted=("sinkage", "contact_length"),
)
def wismer_luth(
    running_gear: Tyre,
    soil: Soil,
    load: NDArray[np.float64],
    slip: NDArray[np.float64],
    *,
    deflection: float | None = None,
) -> TractionCurve:
    """Wismer & Luth (1974) traction of a driven agricultural tyre from the cone index.

    Parameters
    ----------
    running_gear : Tyre
        The tyre: section width b and overall diameter d [m].
    soil : Soil
        Needs ``cone_index`` [Pa].
    load : ndarray
        Vertical load W [N].
    slip : ndarray
        Travel reduction s [-] relative to the hard-surface rolling radius.
    deflection : float, optional
        Tyre deflection [m], used only for the rolling radius (d/2 - delta/3); default
        :func:`tyre_deflection`, or none (the free radius) when the tyre has no rule.

    Returns
    -------
    TractionCurve

    Notes
    -----
    Wheel numeric ``Cn = CI b d / W``; torque ratio ``T/(W r) = 0.75 (1 - exp(-0.3 Cn s))``
    (taken as GT/W); towed-wheel resistance ratio ``MR/W = 1.2/Cn + 0.04``; pull ratio
    ``NT/W = GT/W - MR/W``. The fit assumed b/d about 0.3 and delta/h about 0.2 (the tyre's
    own deflection does not enter). Valid for driving slip on cohesive-frictional
    agricultural soils, bias tyres. The torque ratio is zero at s = 0, which is the
    curve's towed point. Braking points (s < 0) are held there (GT = 0, towed
    resistance), which is the same treatment as in :func:`brixius`, and marked not
    trafficable. No sinkage or contact length (a placeholder 0, as for D497). Empty load
    or slip arrays are rejected.

    References
    ----------
    Wismer & Luth (1974), Trans. ASAE 17(1):8-10.

    Examples
    --------
    >>> import terramech as tm
    >>> tyre = tm.catalogue.tyre("pirelli-tm95-18.4-32")
    >>> soil = tm.catalogue.soil("u650-test-field").replace(cone_index=1.2e6)
    >>> c = tm.traction_curve("wismer_luth", tyre, soil, 1.1e4, slip=[0.2], deflection=0.04)
    >>> round(float(c.net_traction[0]), 1)
    7588.5
    """
    tyre = running_gear
    load, slip = _load_and_slip("wismer_luth", load, slip)
    if np.any(np.isinf(slip)):
        raise ParameterError("slip must be finite for model 'wismer_luth', got -inf")
    assert soil.cone_index is not None
    cn = soil.cone_index * tyre.section_width * tyre.overall_diameter / load
    notes: list[str] = []
    try:
        dfl, how = tyre_deflection(tyre, load, deflection=deflection)
    except MissingParameterError:
        dfl, how = np.zeros_like(load), "none (free radius used)"
        notes.append("no deflection rule for the tyre: the rolling radius is the free radius")
    braking = slip < 0
    s_eval = np.where(braking, 0.0, slip)
    if np.any(braking):
        notes.append(
            "driving slip only: for s < 0 the tyre is held at its towed point s = 0 (no gross "
            "traction, the towed resistance), marked not trafficable"
        )
    notes.append(
        "Wismer-Luth predicts no sinkage or contact length: both are a placeholder 0 in the "
        "curve, not a prediction"
    )
    gt = 0.75 * (1.0 - np.exp(-0.3 * cn * s_eval)) * load
    return _ratio_curve(
        "wismer_luth",
        tyre,
        slip,
        load,
        gt,
        (1.2 / cn + 0.04) * load,
        dfl,
        how,
        component="wismer_luth",
        parameters={
            "running_gear": tyre.to_dict(),
            "soil": soil.to_dict(),
            "options": {"deflection": deflection},
        },
        extras={"wheel_numeric": np.broadcast_to(cn, gt.shape).astype(float)},
        extra_units={"wheel_numeric": "-"},
        trafficable=~braking,
        notes=notes,
    )
