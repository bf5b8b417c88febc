"""Hencky elasticity with Drucker-Prager and Drucker-Prager/Cap plasticity (principal space).

Everything here is vectorised over material points: arrays of principal elastic log strains
``(n, 3)`` go in, returned strains, Cauchy stresses and the updated hardening variable come
out. Stresses are tension-positive tensors; the invariants follow ABAQUS's soil convention:

- pressure ``p = -tr(sigma) / 3`` [Pa] (compression positive),
- Mises stress ``q = sqrt(3/2 s:s)`` [Pa] with ``s`` the stress deviator,
- ABAQUS's deviatoric measure ``t = q/2 [1 + 1/K - (1 - 1/K)(r/q)^3]``; only the flow-stress
  ratio ``K = 1`` is implemented, for which ``t = q`` and every surface is a circle in the
  deviatoric plane (the radial return below is then exact).

Elasticity (Hencky, log strain)
-------------------------------
With the elastic left stretch ``V_e = exp(eps)`` the Kirchhoff stress is
``tau = lambda tr(eps) I + 2 mu eps``, coaxial with ``eps``. ABAQUS states its yield surfaces in
Cauchy stress ``sigma = tau / J``; with the total Jacobian ``J`` fixed during a return mapping,
the return in Cauchy stress is the small-strain return with moduli ``K / J`` and ``mu / J``,
which is what :func:`return_mapping` does.

Linear Drucker-Prager (ABAQUS Theory Manual, "Models for granular or polymer behavior",
section 4.4.2 in the 6.x numbering; Analysis User's Manual "Extended Drucker-Prager models")
-------------------------------------------------------------------------------------------
Yield ``F = t - p tan(beta) - d = 0`` with friction angle ``beta`` and cohesion ``d``; plastic
potential ``G = t - p tan(psi)`` with dilation angle ``psi`` (``psi = beta`` is associated).
Perfect plasticity (``d`` fixed). The return from a trial state ``(p*, q*)`` is closed form:
``dgamma = F* / (3 mu' + K' tan(beta) tan(psi))``, ``q = q* - 3 mu' dgamma``,
``p = p* + K' tan(psi) dgamma``. Where that would give ``q < 0`` the state goes to the apex
``p = -d / tan(beta)``, ``q = 0``. An optional tension cut-off ``p >= -T`` (``T`` between 0 and
the apex tension) clips the mean stress afterwards (a simple vertex treatment: the cone's
``q`` is kept when allowed, else the cone value at ``p = -T``).

Modified Drucker-Prager/Cap (same Theory Manual section, "Modified Drucker-Prager/Cap
plasticity"; Analysis User's Manual "Modified Drucker-Prager/Cap model")
-------------------------------------------------------------------------------------------
Three surfaces in the ``(p, t)`` meridian, with ``c_a = 1 + alpha - alpha / cos(beta)``:

- shear failure ``Fs = t - p tan(beta) - d`` (for ``p`` left of the transition);
- cap ``Fc = sqrt((p - p_a)^2 + (R t / c_a)^2) - R (d + p_a tan(beta))`` (``p >= p_a``);
- transition ``Ft = sqrt((p - p_a)^2 + (t - (1 - alpha/cos(beta))(d + p_a tan(beta)))^2)
  - alpha (d + p_a tan(beta))`` (between the two; a circle tangent to ``Fs`` that meets
  ``Fc`` at ``p = p_a`` with a horizontal tangent).

The evolution parameter ``p_a = (p_b - R d) / (1 + R tan(beta))`` follows the hydrostatic
compression yield stress ``p_b(eps_v^p)``, a user table of the plastic volumetric
(compaction-positive) strain, interpolated linearly and extrapolated along its last segment
above its last point. Flow is associated on the cap,
``Gc = sqrt((p - p_a)^2 + (R t / c_a)^2)``, and non-associated on the shear and transition
surfaces, ``Gs = sqrt(((p_a - p) tan(beta))^2 + (t / c_a)^2)``; both are purely deviatoric at
``p = p_a``, so the cap compacts (hardens) and the shear surface dilates (softens).

Dilation and the critical state. Left of ``p_a`` the shear flow dilates, at a rate per unit
shear that grows with ``p_a - p`` (far left of the cap the flow is nearly volumetric), and
dilation lowers ``eps_v^p``. Where the table reaches into dilation (negative ``eps_v^p``,
which ABAQUS's table allows) ``p_b`` and so ``p_a`` fall with it until ``p_a = p``, where the
flow is isochoric: a point sheared at constant mean stress ends at the top of the cap, ``q =
c_a (d + p tan(beta))``, at constant volume -- a critical state, reached at the ``eps_v^p``
where ``p_a(eps_v^p) = p`` (``tests/continuum/test_constitutive.py`` drives such a path).
Below the table's first point ``p_b`` is held at its first value (ABAQUS holds tabular data
constant outside the table; :meth:`DruckerPragerCap.hardening_slope` is 0 there): ``p_a``
stops following ``p``, so a point sheared at a mean stress below ``p_a`` of the first point
dilates without limit. A table that starts at ``eps_v^p = 0`` therefore leaves the shear
dilation of every point left of the initial cap unbounded (the catalogue's tables reach down
to ``p_b = 0.1 kPa`` for this reason; see their ``assumptions``).

The cap, transition and shear returns are backward Euler in ``(p, q, dgamma K')``, three
unknowns, solved by Newton's method with the analytic Jacobian (the hardening is folded in
exactly: ``eps_v^p`` changes by ``(p* - p) / K'``, and ``p_a``'s derivative is the table
segment's slope), steps damped to half the stress scale and a backtracking line search, at
most :data:`CAP_NEWTON_ITERATIONS` iterations. The surface is chosen from the trial state, as
ABAQUS-type implementations do: with ``p_a`` at its trial value, the cap where ``p* >= p_a``,
else the shear surface where the trial state lies on the shear side of the flow direction at
the tangent point of the shear and the transition surfaces, else the transition. That Newton
runs first; only where its end state does not lie converged in its own region (the
hardening moved ``p_a``; measured on a wheel bed at dx 20 mm: 14 further Newton runs for
660,756 plastic returns)
are the other two tried, in the order cap, transition, shear, then the apex. Where the former
exhaustive search (every candidate for every point, cap first) converged to a state in its
region, the answer is the same (tested on random trial states in every region), with one
correction: the transition return is kept on the upper half of the transition circle
(``Ft = 0`` holds on the lower half too, which is not part of the yield surface; the former
search accepted such states for 4-15 % of its transition returns over random trial states).

Separation (every solver)
-------------------------
A material point's total volume ratio ``J = det F`` is held at or below
:data:`MAX_VOLUME_RATIO` (2), and the opening cut off, ``ln(J* / J)``, is taken off its
plastic dilation (``eps_v^p`` rises by it), :func:`limit_volume_ratio`. A point that dilates
that far has come apart from its neighbours: the opening is void between particles, which
the particle positions carry, not soil. Without the limit such a point dilates without bound
(the shear flow below the table's first point, above), and with ``J`` its elastic domain in
Kirchhoff stress, the stress that loads the grid, grows as ``J`` times the Cauchy one; the
free surface behind the wheel's initial rut then feeds on itself until particles leave the
grid (found on the cap at 11.6 kN on dx 10 mm, 2026-12-20: ``J`` 22 at 1.20 s, 10^33 at
1.238 s). In the wheel runs a few particles of the rut's free surface reach the limit; the
wheel's sinkage and forces are unchanged to the recorded digits (docs/continuum.md).

Departures from ABAQUS: ``K = 1`` only; no rate dependence; the cap's shear surface has no
separate dilation angle (ABAQUS's cap model has none either); the tension cut-off of the
linear model is this module's, stated above.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from terramech.errors import ParameterError

__all__ = [
    "DruckerPrager",
    "DruckerPragerCap",
    "ReturnResult",
    "hencky_stress",
    "invariants",
    "limit_volume_ratio",
    "return_mapping",
    "update_stress",
]

Array = NDArray[np.float64]

#: Surface codes in :class:`ReturnResult`.
ELASTIC, SHEAR, APEX, TRANSITION, CAP, TENSION = 0, 1, 2, 3, 4, 5

#: The largest total volume ratio ``J = det F`` a material point keeps [-]
#: (:func:`limit_volume_ratio`; "Separation" in the module's notes).
MAX_VOLUME_RATIO = 2.0


def limit_volume_ratio(J_trial: ArrayLike) -> tuple[Array, Array]:
    """Hold the volume ratio at :data:`MAX_VOLUME_RATIO`; give the opening cut off.

    Parameters
    ----------
    J_trial : array_like (n,)
        The volume ratio ``det F`` after the step's deformation [-].

    Returns
    -------
    J : ndarray (n,)
        ``min(J_trial, MAX_VOLUME_RATIO)`` [-].
    opening : ndarray (n,)
        ``ln(J_trial / J)`` [-], 0 where nothing was cut off: the solvers add it to the
        returned plastic volumetric strain (compaction positive), so that the dilation the
        point no longer carries is not kept in its hardening variable either.
    """
    Jt = np.asarray(J_trial, float)
    J = np.minimum(Jt, MAX_VOLUME_RATIO)
    with np.errstate(divide="ignore", invalid="ignore"):
        opening = np.where(Jt > J, np.log(Jt / J), 0.0)
    return J, opening


def _check_elastic_and_yield(m: DruckerPrager | DruckerPragerCap) -> None:
    """Check E, nu, beta and d of a (frozen) model and set its bulk and shear moduli [Pa]."""
    E, nu = m.youngs_modulus, m.poisson_ratio
    if not E > 0:
        raise ParameterError(f"youngs_modulus must be > 0 Pa, got {E}")
    if not -1.0 < nu < 0.5:
        raise ParameterError(f"poisson_ratio must be in (-1, 0.5), got {nu}")
    object.__setattr__(m, "bulk_modulus", E / (3.0 * (1.0 - 2.0 * nu)))
    object.__setattr__(m, "shear_modulus", E / (2.0 * (1.0 + nu)))
    if not 0.0 < m.friction_angle < 90.0:
        raise ParameterError(f"friction_angle must be in (0, 90) deg, got {m.friction_angle}")
    if m.cohesion < 0:
        raise ParameterError(f"cohesion must be >= 0 Pa, got {m.cohesion}")


@dataclass(frozen=True, kw_only=True)
class DruckerPrager:
    """Hencky elasticity with linear Drucker-Prager plasticity in ABAQUS's parameters.

    Parameters
    ----------
    youngs_modulus : float
        Young's modulus E [Pa].
    poisson_ratio : float
        Poisson's ratio nu [-].
    friction_angle : float
        ABAQUS's beta, slope of the yield line in the p-t plane [deg].
    cohesion : float
        ABAQUS's d, the yield surface's intercept on the t axis [Pa].
    dilation_angle : float
        psi, slope of the plastic potential [deg]; 0 is isochoric flow, ``psi = beta`` is
        associated.
    flow_stress_ratio : float
        ABAQUS's K [-]; only 1 is implemented.
    tension_cutoff : float or None
        Largest mean tension T [Pa], ``0 <= T <= d / tan(beta)``; None means the apex.

    Examples
    --------
    >>> m = DruckerPrager(youngs_modulus=326e3, poisson_ratio=0.0, friction_angle=59.41)
    >>> round(m.bulk_modulus, 1), round(m.shear_modulus, 1)
    (108666.7, 163000.0)
    """

    youngs_modulus: float
    poisson_ratio: float
    friction_angle: float
    cohesion: float = 0.0
    dilation_angle: float = 0.0
    flow_stress_ratio: float = 1.0
    tension_cutoff: float | None = None
    bulk_modulus: float = field(init=False)
    shear_modulus: float = field(init=False)

    def __post_init__(self) -> None:
        _check_elastic_and_yield(self)
        if not 0.0 <= self.dilation_angle <= self.friction_angle:
            raise ParameterError(
                f"dilation_angle must be in [0, friction_angle={self.friction_angle}] deg, "
                f"got {self.dilation_angle}"
            )
        if self.flow_stress_ratio != 1.0:
            raise ParameterError(
                f"flow_stress_ratio must be 1 (only K = 1 is implemented), "
                f"got {self.flow_stress_ratio}"
            )
        apex = self.cohesion / np.tan(np.radians(self.friction_angle))
        if self.tension_cutoff is not None and not 0.0 <= self.tension_cutoff <= apex:
            raise ParameterError(
                f"tension_cutoff must be in [0, d/tan(beta)={apex:.6g}] Pa, "
                f"got {self.tension_cutoff}"
            )

    def yield_function(self, p: ArrayLike, q: ArrayLike) -> Array:
        """``F = q - p tan(beta) - d`` [Pa] at pressure ``p`` [Pa] and Mises stress ``q`` [Pa]."""
        tb = np.tan(np.radians(self.friction_angle))
        return np.asarray(q, float) - np.asarray(p, float) * tb - self.cohesion


@dataclass(frozen=True, kw_only=True)
class DruckerPragerCap:
    """Hencky elasticity with ABAQUS's modified Drucker-Prager/Cap plasticity.

    Parameters
    ----------
    youngs_modulus : float
        Young's modulus E [Pa].
    poisson_ratio : float
        Poisson's ratio nu [-].
    friction_angle : float
        beta [deg].
    cohesion : float
        d [Pa].
    cap_eccentricity : float
        R [-], > 0.
    transition : float
        alpha [-], typically 0.01-0.05.
    hardening_strain : array_like
        Plastic volumetric strain eps_v^p of the hardening table, compaction positive,
        increasing [-]; negative values (dilation) are allowed, and below the first point
        p_b is held at its first value (see the module's notes on the critical state).
    hardening_pressure : array_like
        Hydrostatic yield stress p_b at those strains, not decreasing and > R d [Pa].
    flow_stress_ratio : float
        K [-]; only 1.

    Examples
    --------
    >>> m = DruckerPragerCap(youngs_modulus=326e3, poisson_ratio=0.0, friction_angle=59.41,
    ...     cap_eccentricity=0.4, transition=0.01, hardening_strain=[0.0, 0.1],
    ...     hardening_pressure=[10e3, 110e3])
    >>> round(float(m.cap_position(0.05)), 1)  # p_a at eps_v^p = 0.05 [Pa]
    35786.0
    """

    youngs_modulus: float
    poisson_ratio: float
    friction_angle: float
    cohesion: float = 0.0
    cap_eccentricity: float
    transition: float = 0.01
    hardening_strain: Any
    hardening_pressure: Any
    flow_stress_ratio: float = 1.0
    bulk_modulus: float = field(init=False)
    shear_modulus: float = field(init=False)

    def __post_init__(self) -> None:
        _check_elastic_and_yield(self)
        if not self.cap_eccentricity > 0:
            raise ParameterError(f"cap_eccentricity must be > 0, got {self.cap_eccentricity}")
        if not 0.0 <= self.transition < 0.5:
            raise ParameterError(f"transition must be in [0, 0.5), got {self.transition}")
        if self.flow_stress_ratio != 1.0:
            raise ParameterError(f"flow_stress_ratio must be 1, got {self.flow_stress_ratio}")
        e = np.asarray(self.hardening_strain, float).ravel()
        pb = np.asarray(self.hardening_pressure, float).ravel()
        if e.size < 2 or e.size != pb.size:
            raise ParameterError(
                "hardening table needs >= 2 (strain, pressure) pairs of equal length"
            )
        if np.any(np.diff(e) <= 0) or np.any(np.diff(pb) < 0):
            raise ParameterError("hardening table must increase in strain and not decrease in p_b")
        if np.any(pb <= self.cap_eccentricity * self.cohesion):
            raise ParameterError(
                f"hardening_pressure must be > R d = "
                f"{self.cap_eccentricity * self.cohesion} Pa everywhere"
            )
        object.__setattr__(self, "hardening_strain", e)
        object.__setattr__(self, "hardening_pressure", pb)

    @property
    def _c(self) -> float:
        b = np.radians(self.friction_angle)
        return float(1.0 + self.transition - self.transition / np.cos(b))

    def hardening(self, eps_vp: ArrayLike) -> Array:
        """``p_b`` [Pa] at plastic volumetric strain ``eps_vp`` [-] (compaction positive)."""
        e, pb = self.hardening_strain, self.hardening_pressure
        x = np.asarray(eps_vp, float)
        out = np.interp(x, e, pb)
        slope = (pb[-1] - pb[-2]) / (e[-1] - e[-2])
        return np.where(x > e[-1], pb[-1] + slope * (x - e[-1]), out)

    def hardening_slope(self, eps_vp: ArrayLike) -> Array:
        """``dp_b/deps_v^p`` [Pa] of :meth:`hardening` at ``eps_vp`` [-].

        The slope of the table segment that holds ``eps_vp`` (at a table point, the segment
        to its right; the last segment above the table), 0 below the table's first point.
        """
        e, pb = self.hardening_strain, self.hardening_pressure
        x = np.asarray(eps_vp, float)
        j = np.clip(np.searchsorted(e, x, side="right") - 1, 0, e.size - 2)
        slope = (pb[j + 1] - pb[j]) / (e[j + 1] - e[j])
        return np.where(x < e[0], 0.0, slope)

    def cap_position(self, eps_vp: ArrayLike) -> Array:
        """``p_a = (p_b - R d) / (1 + R tan(beta))`` [Pa] at ``eps_vp`` [-]."""
        tb = np.tan(np.radians(self.friction_angle))
        R = self.cap_eccentricity
        return (self.hardening(eps_vp) - R * self.cohesion) / (1.0 + R * tb)

    def surfaces(self, p: ArrayLike, q: ArrayLike, pa: ArrayLike) -> tuple[Array, Array, Array]:
        """``(Fs, Ft, Fc)`` [Pa] at ``p``, ``q`` [Pa] for cap position ``pa`` [Pa]."""
        p, q, pa = (np.asarray(a, float) for a in (p, q, pa))
        b = np.radians(self.friction_angle)
        tb, al, R, d, c = np.tan(b), self.transition, self.cap_eccentricity, self.cohesion, self._c
        Fs = q - p * tb - d
        base = d + pa * tb
        Ft = np.hypot(p - pa, q - (1.0 - al / np.cos(b)) * base) - al * base
        Fc = np.hypot(p - pa, R * q / c) - R * base
        return Fs, Ft, Fc

    def envelope(self, p: ArrayLike, pa: ArrayLike) -> Array:
        """The largest ``q`` [Pa] the composite surface allows at ``p`` [Pa] (-inf outside)."""
        p, pa = np.broadcast_arrays(np.asarray(p, float), np.asarray(pa, float))
        b = np.radians(self.friction_angle)
        tb, al, R, d, c = np.tan(b), self.transition, self.cap_eccentricity, self.cohesion, self._c
        base = d + pa * tb
        p_tan = pa - al * base * np.sin(b)
        with np.errstate(invalid="ignore"):
            q_s = p * tb + d
            q_t = (1.0 - al / np.cos(b)) * base + np.sqrt(
                np.maximum((al * base) ** 2 - (p - pa) ** 2, 0.0)
            )
            q_c = c / R * np.sqrt(np.maximum((R * base) ** 2 - (p - pa) ** 2, 0.0))
        out = np.where(p <= p_tan, q_s, np.where(p <= pa, q_t, q_c))
        p_apex = -d / tb
        return np.where((p < p_apex) | (p > pa + R * base), -np.inf, out)


Model = DruckerPrager | DruckerPragerCap


@dataclass(frozen=True)
class ReturnResult:
    """What :func:`return_mapping` gives back, one row per material point.

    Attributes
    ----------
    strain : ndarray (n, 3)
        Returned principal elastic log strains [-].
    stress : ndarray (n, 3)
        Principal Cauchy stresses, tension positive [Pa].
    eps_vp : ndarray (n,)
        Plastic volumetric strain, compaction positive [-].
    eps_qp_increment : ndarray (n,)
        Equivalent plastic shear strain increment ``(q* - q) / (3 mu')`` [-].
    surface : ndarray (n,) of int
        0 elastic, 1 shear, 2 apex, 3 transition, 4 cap, 5 tension cut-off.
    """

    strain: Array
    stress: Array
    eps_vp: Array
    eps_qp_increment: Array
    surface: NDArray[np.int_]


def hencky_stress(strain: ArrayLike, *, bulk: float, shear: float) -> Array:
    """Principal Kirchhoff stresses [Pa] of principal log strains ``strain`` [-].

    Parameters
    ----------
    strain : array_like (..., 3)
        Principal elastic log strains [-].
    bulk : float
        Bulk modulus [Pa].
    shear : float
        Shear modulus [Pa].

    Examples
    --------
    >>> s = hencky_stress([-0.01, 0.0, 0.0], bulk=1e5, shear=1e5)
    >>> [round(float(v), 3) for v in s]
    [-2333.333, -333.333, -333.333]
    """
    e = np.asarray(strain, float)
    ev = e.sum(axis=-1, keepdims=True)
    return bulk * ev + 2.0 * shear * (e - ev / 3.0)


def invariants(stress: ArrayLike) -> tuple[Array, Array]:
    """``(p, q)`` [Pa] of principal stresses ``stress`` (..., 3) [Pa], tension positive.

    Examples
    --------
    >>> p, q = invariants([-3e3, -1e3, -1e3])
    >>> float(p), float(q)
    (1666.6666666666667, 2000.0)
    """
    s = np.asarray(stress, float)
    p = -s.mean(axis=-1)
    dev = s + p[..., None]
    return p, np.sqrt(1.5 * (dev**2).sum(axis=-1))


# ------------------------------------------------------------------------- return mapping
def _split(strain: Array, bulk: float, shear: float) -> tuple[Array, Array, Array, Array]:
    ev = strain.sum(axis=-1)
    dev = strain - ev[:, None] / 3.0
    p = -bulk * ev
    q = np.sqrt(6.0) * shear * np.linalg.norm(dev, axis=-1)
    return ev, dev, p, q


def _assemble(
    dev: Array, q_tr: Array, p: Array, q: Array, bulk: Array, shear: Array
) -> tuple[Array, Array]:
    with np.errstate(invalid="ignore", divide="ignore"):
        scale = np.where(q_tr > 0, q / q_tr, 0.0)
    dev_new = dev * scale[:, None]
    strain = dev_new - (p / bulk)[:, None] / 3.0
    stress = -p[:, None] + 2.0 * shear[:, None] * dev_new
    return strain, stress


def _return_dp(m: DruckerPrager, p_tr: Array, q_tr: Array, K: Array, G: Array):
    tb = np.tan(np.radians(m.friction_angle))
    tp = np.tan(np.radians(m.dilation_angle))
    f = q_tr - p_tr * tb - m.cohesion
    plastic = f > 0
    dg = np.where(plastic, f / (3.0 * G + K * tb * tp), 0.0)
    q = q_tr - 3.0 * G * dg
    p = p_tr + K * tp * dg
    surface = np.where(plastic, SHEAR, ELASTIC)
    apex = plastic & (q < 0)
    p = np.where(apex, -m.cohesion / tb, p)
    q = np.where(apex, 0.0, q)
    surface = np.where(apex, APEX, surface)
    if m.tension_cutoff is not None:
        cut = p < -m.tension_cutoff
        p = np.where(cut, -m.tension_cutoff, p)
        q = np.where(cut, np.minimum(q, -m.tension_cutoff * tb + m.cohesion), q)
        surface = np.where(cut, TENSION, surface)
    return p, q, surface


#: At most this many Newton iterations per candidate surface of the cap return [-]. The
#: Jacobian is analytic, so a return that converges does so quadratically (measured over
#: 12,000 random trial states of four cap soils: at most 12 iterations, median 5); the limit
#: (80 before the Jacobian was analytic) bounds the cost of a candidate that does not.
CAP_NEWTON_ITERATIONS = 30
#: Step halvings of the cap return's backtracking line search [-].
_HALVINGS = 8
#: A cap Newton has converged where its largest residual is below this fraction of the
#: point's stress scale ``max(|p*|, q*, p_b(eps_v^p), 1 Pa)`` [-].
_NEWTON_TOL = 1e-10


def _cap_coefficients(m: DruckerPragerCap) -> Array:
    """The constants of the cap return, each computed once (the Warp kernel gets this array).

    0 tan(beta), 1 d, 2 alpha, 3 R, 4 c_a, 5 1 - alpha/cos(beta), 6 sin(beta), 7 R d,
    8 1 + R tan(beta), 9 R^2, 10 c_a^2, 11 c_a/R, 12 tan(beta)^2, 13 the apex -d/tan(beta),
    14 R/c_a, 15 (R/c_a)^2.
    """
    b = np.radians(m.friction_angle)
    tb, al, R, d = np.tan(b), m.transition, m.cap_eccentricity, m.cohesion
    c = m._c
    cp = [tb, d, al, R, c, 1.0 - al / np.cos(b), np.sin(b), R * d, 1.0 + R * tb]
    cp += [R**2, c**2, c / R, tb**2, -d / tb, R / c, (R / c) ** 2]
    return np.array(cp, dtype=float)


def _div(a: Array, b: Array) -> Array:
    """``a / b``, 0 where ``b`` is 0 (a flow direction at the point where a potential is 0)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(b != 0.0, a / np.where(b != 0.0, b, 1.0), 0.0)


def _cap_residual(
    m: DruckerPragerCap, cp: Array, which: int, x: Array, ptr: Array, qtr: Array, e0: Array,
    K: Array, ratio: Array,
) -> Array:  # fmt: skip
    """The backward-Euler residual (3 rows, [Pa]) at ``x = (p, q, dgamma K')`` (n, 3).

    ``p = p* - dgamma K' dG/dp``, ``q = q* - dgamma 3 mu' dG/dq`` and ``F(p, q, p_a) = 0`` with
    ``p_a = p_a(eps_v^p + (p* - p) / K')``: the hardening is folded in exactly.
    """
    p, q, lam = x[:, 0], x[:, 1], x[:, 2]
    tb = cp[0]
    pa = (m.hardening(e0 + (ptr - p) / K) - cp[7]) / cp[8]
    base = cp[1] + pa * tb
    if which == CAP:
        u = p - pa
        w = cp[3] * q / cp[4]
        g = np.sqrt(u * u + w * w)
        gp = _div(u, g)
        gq = _div(cp[9] * q, cp[10] * g)
        F = g - cp[3] * base
    else:
        s = (pa - p) * tb
        v = q / cp[4]
        g = np.sqrt(s * s + v * v)
        gp = _div(-(pa - p) * cp[12], g)
        gq = _div(q, cp[10] * g)
        if which == SHEAR:
            F = q - p * tb - cp[1]
        else:
            z = q - cp[5] * base
            F = np.sqrt((p - pa) * (p - pa) + z * z) - cp[2] * base
    return np.stack([p - ptr + lam * gp, q - qtr + ratio * lam * gq, F], axis=1)


def _cap_jacobian(
    m: DruckerPragerCap, cp: Array, which: int, x: Array, ptr: Array, e0: Array, K: Array,
    ratio: Array,
) -> Array:  # fmt: skip
    """The analytic Jacobian (n, 3, 3) of :func:`_cap_residual` with respect to ``x``.

    ``p_a`` depends on ``p`` through the hardening: ``dp_a/dp = -a`` with
    ``a = p_b'(eps_v^p) / (K' (1 + R tan(beta)))`` (the table's segment slope, 0 below its
    first point). Where a potential's square root is 0 its derivatives are taken as 0.
    """
    p, q, lam = x[:, 0], x[:, 1], x[:, 2]
    tb = cp[0]
    eps = e0 + (ptr - p) / K
    pa = (m.hardening(eps) - cp[7]) / cp[8]
    a = m.hardening_slope(eps) / (K * cp[8])
    ap = 1.0 + a
    base = cp[1] + pa * tb
    if which == CAP:
        u = p - pa
        w = cp[3] * q / cp[4]
        g = np.sqrt(u * u + w * w)
        g3 = g * g * g
        gp = _div(u, g)
        gq = _div(cp[9] * q, cp[10] * g)
        gp_p = _div(ap * w * w, g3)
        gp_q = _div(-u * w * cp[14], g3)
        gq_p = _div(-cp[14] * w * u * ap, g3)
        gq_q = _div(cp[15] * u * u, g3)
        F_p = _div(u * ap, g) + cp[3] * tb * a
        F_q = _div(w * cp[14], g)
    else:
        s = (pa - p) * tb
        v = q / cp[4]
        g = np.sqrt(s * s + v * v)
        g3 = g * g * g
        gp = _div(-(pa - p) * cp[12], g)
        gq = _div(q, cp[10] * g)
        gp_p = _div(ap * cp[12] * v * v, g3)
        gp_q = _div(s * tb * v, cp[4] * g3)
        gq_p = _div(ap * tb * s * v, cp[4] * g3)
        gq_q = _div(s * s, cp[10] * g3)
        if which == SHEAR:
            F_p = np.full_like(p, -tb)
            F_q = np.ones_like(p)
        else:
            u = p - pa
            z = q - cp[5] * base
            h = np.sqrt(u * u + z * z)
            F_p = _div(u * ap + z * cp[5] * a * tb, h) + cp[2] * a * tb
            F_q = _div(z, h)
    J = np.empty((p.size, 3, 3))
    J[:, 0, 0] = 1.0 + lam * gp_p
    J[:, 0, 1] = lam * gp_q
    J[:, 0, 2] = gp
    J[:, 1, 0] = ratio * lam * gq_p
    J[:, 1, 1] = 1.0 + ratio * lam * gq_q
    J[:, 1, 2] = ratio * gq
    J[:, 2, 0] = F_p
    J[:, 2, 1] = F_q
    J[:, 2, 2] = 0.0
    return J


def _solve3(A: Array, b: Array) -> Array:
    """``A x = b`` for (n, 3, 3) and (n, 3) by Gaussian elimination with partial pivoting.

    LAPACK's ``dgesv`` order (the Warp kernel's ``solve3`` does the same operations); 0
    where ``A`` is singular.
    """
    a = [[A[:, i, j].copy() for j in range(3)] for i in range(3)]
    r = [b[:, i].copy() for i in range(3)]

    def swap(i: int, k: int, where: NDArray[np.bool_], cols: range) -> None:
        for j in cols:
            a[i][j], a[k][j] = np.where(where, a[k][j], a[i][j]), np.where(where, a[i][j], a[k][j])
        r[i], r[k] = np.where(where, r[k], r[i]), np.where(where, r[i], r[k])

    m10, m00, m20 = np.abs(a[1][0]), np.abs(a[0][0]), np.abs(a[2][0])
    s1 = (m10 > m00) & (m10 >= m20)
    s2 = ~s1 & (m20 > m00)
    swap(0, 1, s1, range(3))
    swap(0, 2, s2, range(3))
    ok = a[0][0] != 0.0
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        inv = 1.0 / a[0][0]
        l1 = a[1][0] * inv
        l2 = a[2][0] * inv
        a[1][1] = a[1][1] - l1 * a[0][1]
        a[1][2] = a[1][2] - l1 * a[0][2]
        r[1] = r[1] - l1 * r[0]
        a[2][1] = a[2][1] - l2 * a[0][1]
        a[2][2] = a[2][2] - l2 * a[0][2]
        r[2] = r[2] - l2 * r[0]
        swap(1, 2, np.abs(a[2][1]) > np.abs(a[1][1]), range(1, 3))
        ok &= a[1][1] != 0.0
        l3 = a[2][1] * (1.0 / a[1][1])
        a[2][2] = a[2][2] - l3 * a[1][2]
        r[2] = r[2] - l3 * r[1]
        ok &= a[2][2] != 0.0
        x2 = r[2] / a[2][2]
        r[1] = r[1] - x2 * a[1][2]
        r[0] = r[0] - x2 * a[0][2]
        x1 = r[1] / a[1][1]
        r[0] = r[0] - x1 * a[0][1]
        x0 = r[0] / a[0][0]
    out = np.stack([x0, x1, x2], axis=1)
    return np.where(ok[:, None], out, 0.0)


def _newton(
    m: DruckerPragerCap,
    which: int,
    p_tr: Array,
    q_tr: Array,
    e0: Array,
    K: Array,
    G: Array,
    x0: Array,
    iters: int = CAP_NEWTON_ITERATIONS,
) -> tuple[Array, Array, Array, NDArray[np.bool_]]:
    """Backward-Euler return onto the surface ``which`` (CAP, TRANSITION or SHEAR).

    Newton's method in ``(p, q, dgamma K')`` with the analytic Jacobian, steps damped to
    half the point's stress scale, then backtracking (a step must lower the largest residual
    and, on the cap, keep ``p >= p_a`` so that Newton cannot jump to the ellipse's far branch
    when the hardening is stiff against the elasticity). Only the points still iterating are
    computed; a point whose iterate stops changing has failed.

    Returns
    -------
    p, q, dgamma_K, ok
        The end state [Pa] and whether it converged with ``dgamma >= 0``.
    """
    cp = _cap_coefficients(m)
    n = p_tr.size
    scale = np.maximum(np.maximum(np.maximum(np.abs(p_tr), q_tr), m.hardening(e0)), 1.0)
    ratio = 3.0 * G / K
    x = x0.copy()
    ok = np.zeros(n, bool)
    act = np.arange(n)
    r = _cap_residual(m, cp, which, x, p_tr, q_tr, e0, K, ratio)
    for _ in range(iters):
        norm0 = np.max(np.abs(r[act]), axis=1)
        conv = norm0 / scale[act] < _NEWTON_TOL
        ok[act[conv]] = True
        act, norm0 = act[~conv], norm0[~conv]
        if not act.size:
            break
        xa, pt, qt, ea, ka, ra = x[act], p_tr[act], q_tr[act], e0[act], K[act], ratio[act]
        A = _cap_jacobian(m, cp, which, xa, pt, ea, ka, ra) + 1e-300 * np.eye(3)
        dx = _solve3(A, -r[act])
        big = np.max(np.abs(dx), axis=1) / scale[act]
        dx *= np.minimum(1.0, 0.5 / np.maximum(big, 1e-300))[:, None]
        t = np.ones(act.size)
        xn = xa.copy()
        rn = r[act]
        if which == TRANSITION:  # is the iterate on the circle's upper half?
            pa = (m.hardening(ea + (pt - xa[:, 0]) / ka) - cp[7]) / cp[8]
            upper = xa[:, 1] - cp[5] * (cp[1] + pa * cp[0]) >= 0.0
        todo = np.arange(act.size)  # still backtracking
        for b in range(_HALVINGS):
            xt = xa[todo] + t[todo, None] * dx[todo]
            xt[:, 1] = np.maximum(xt[:, 1], 0.0)
            good = np.ones(todo.size, bool)
            if which != SHEAR:  # the side condition first (cheaper than the residual)
                e_t = ea[todo] + (pt[todo] - xt[:, 0]) / ka[todo]
                pa_t = (m.hardening(e_t) - cp[7]) / cp[8]
                if which == CAP:  # p >= p_a: the ellipse's right half
                    good = xt[:, 0] >= pa_t
                else:  # q >= (1 - alpha/cos(beta)) (d + p_a tan(beta)): the circle's upper
                    # half, the transition surface (Ft = 0 holds on the lower half too)
                    good = (xt[:, 1] - cp[5] * (cp[1] + pa_t * cp[0]) >= 0.0) | ~upper[todo]
            need = good | (b == _HALVINGS - 1)  # (the last try's residual is the next's)
            k = todo[need]
            rt = _cap_residual(m, cp, which, xt[need], pt[k], qt[k], ea[k], ka[k], ra[k])
            good[need] &= np.max(np.abs(rt), axis=1) < norm0[k]
            xn[todo] = xt
            rn[k] = rt
            todo = todo[~good]
            if not todo.size:
                break
            t[todo] *= 0.5
        moved = np.any(xn != xa, axis=1)  # a fixed point repeats itself: it has failed
        x[act], r[act] = xn, rn
        act = act[moved]
    return x[:, 0], x[:, 1], x[:, 2], ok & (x[:, 2] >= -1e-12 * scale)


def _first_candidate(cp: Array, p_tr: Array, q_tr: Array, pa0: Array, ratio: Array) -> Array:
    """The surface code a plastic trial state most likely returns to, from the trial state.

    With ``p_a`` held at its trial value: the cap where ``p* >= p_a`` (the flow on the cap and
    on the transition is vertical at ``p = p_a``), else the shear surface where the trial
    state lies on the shear side of the ray from the tangent point of the shear and the
    transition surfaces along the flow direction ``(dGs/dp, 3 mu'/K' dGs/dq)`` there (the
    two surfaces share it), else the transition.
    """
    tb = cp[0]
    base = cp[1] + pa0 * tb
    pt = pa0 - cp[2] * base * cp[6]
    qt = pt * tb + cp[1]
    s = (pa0 - pt) * tb
    v = qt / cp[4]
    g = np.sqrt(s * s + v * v)
    n_p = _div(-(pa0 - pt) * cp[12], g)
    n_q = ratio * _div(qt, cp[10] * g)
    cross = (p_tr - pt) * n_q - (q_tr - qt) * n_p
    return np.where(p_tr >= pa0, CAP, np.where(cross < 0.0, SHEAR, TRANSITION))


def _in_region(
    cp: Array, m: DruckerPragerCap, which: int, p: Array, q: Array, e: Array
) -> NDArray[np.bool_]:
    """Whether a converged end state ``(p, q)`` at ``eps_v^p = e`` lies in ``which``'s region."""
    pa = (m.hardening(e) - cp[7]) / cp[8]
    p_tan = pa - cp[2] * (cp[1] + pa * cp[0]) * cp[6]
    tol = 1e-9 * np.maximum(np.abs(pa), 1.0)
    if which == CAP:
        return p >= pa - tol
    if which == TRANSITION:
        upper = q - cp[5] * (cp[1] + pa * cp[0]) >= -tol
        return (p >= p_tan - tol) & (p <= pa + tol) & upper
    return (p <= p_tan + tol) & (q > 0)


def _return_cap(
    m: DruckerPragerCap,
    p_tr: Array,
    q_tr: Array,
    e0: Array,
    K: Array,
    G: Array,
    order: str = "trial",
) -> tuple[Array, Array, NDArray[np.int_]]:
    """The cap model's return: elastic test, then the candidate surfaces' Newtons.

    ``order="trial"`` runs each point's :func:`_first_candidate` first and the other two (in
    the order cap, transition, shear) only where it did not end converged in its own region;
    ``order="exhaustive"`` runs cap, transition, shear for every point (the search this
    module did before; kept for the tests). A converged end state outside its region is the
    next candidate's starting point; where no candidate lands in its own region the state
    goes to the apex.
    """
    cp = _cap_coefficients(m)
    pa0 = (m.hardening(e0) - cp[7]) / cp[8]
    env = m.envelope(p_tr, pa0)
    tol = 1e-9 * np.maximum(m.hardening(e0), np.abs(p_tr))
    plastic = ~np.isfinite(env) | (q_tr > env + tol)
    p, q = p_tr.copy(), q_tr.copy()
    surface = np.full(p_tr.shape, ELASTIC)
    idx = np.flatnonzero(plastic)
    if not idx.size:
        return p, q, surface
    pt, qt, e, k, g = p_tr[idx], q_tr[idx], e0[idx], K[idx], G[idx]
    if order == "trial":
        first = _first_candidate(cp, pt, qt, pa0[idx], 3.0 * g / k)
    elif order == "exhaustive":
        first = np.full(idx.size, -1)
    else:
        raise ParameterError(f"order must be 'trial' or 'exhaustive', got {order!r}")
    chosen = np.zeros(idx.size, bool)
    pn, qn = np.full(idx.size, cp[13]), np.zeros(idx.size)  # the apex unless a surface takes it
    sn = np.full(idx.size, APEX)
    guess = np.stack([pt, qt, np.zeros_like(pt)], axis=1)
    stages = [(code, first == code) for code in (CAP, TRANSITION, SHEAR)]
    stages += [(code, first != code) for code in (CAP, TRANSITION, SHEAR)]
    for code, mask in stages:
        todo = np.flatnonzero(~chosen & mask)
        if not todo.size:
            continue
        pp, qq, ll, ok = _newton(
            m, code, pt[todo], qt[todo], e[todo], k[todo], g[todo], guess[todo]
        )
        good = ok & _in_region(cp, m, code, pp, qq, e[todo] + (pt[todo] - pp) / k[todo])
        guess[todo[ok]] = np.stack([pp, qq, ll], axis=1)[ok]
        sel = todo[good]
        pn[sel], qn[sel], sn[sel] = pp[good], qq[good], code
        chosen[sel] = True
    p[idx], q[idx], surface[idx] = pn, qn, sn
    return p, q, surface


def return_mapping(
    model: Model, strain: ArrayLike, J: ArrayLike = 1.0, eps_vp: ArrayLike = 0.0
) -> ReturnResult:
    """Return trial principal elastic log strains to the yield surface of ``model``.

    Parameters
    ----------
    model : DruckerPrager or DruckerPragerCap
        The soil.
    strain : array_like (n, 3)
        Trial principal elastic log strains [-].
    J : array_like (n,) or float
        Total volume ratio det F [-]; the surfaces are stated in Cauchy stress tau / J.
    eps_vp : array_like (n,) or float
        Plastic volumetric strain before the step, compaction positive [-].

    Returns
    -------
    ReturnResult

    Examples
    --------
    >>> m = DruckerPrager(youngs_modulus=1e6, poisson_ratio=0.3, friction_angle=30.0)
    >>> r = return_mapping(m, [[-0.01, 0.002, 0.002]])
    >>> p, q = invariants(r.stress)
    >>> round(float(q[0] - p[0] * np.tan(np.radians(30.0))), 6), int(r.surface[0])
    (0.0, 1)
    """
    e = np.atleast_2d(np.asarray(strain, float))
    n = e.shape[0]
    Jv = np.broadcast_to(np.asarray(J, float), (n,)).astype(float)
    e0 = np.broadcast_to(np.asarray(eps_vp, float), (n,)).astype(float)
    K = model.bulk_modulus / Jv
    G = model.shear_modulus / Jv
    _, dev, p_tr, q_tr = _split(e, 1.0, 1.0)
    p_tr, q_tr = p_tr * K, q_tr * G
    if isinstance(model, DruckerPrager):
        p, q, surface = _return_dp(model, p_tr, q_tr, K, G)
    else:
        p, q, surface = _return_cap(model, p_tr, q_tr, e0, K, G)
    strain_new, stress = _assemble(dev, q_tr, p, q, K, G)
    el = surface == ELASTIC
    strain_new = np.where(el[:, None], e, strain_new)
    eps_vp_new = np.where(el, e0, e0 + (p_tr - p) / K)
    return ReturnResult(strain_new, stress, eps_vp_new, (q_tr - q) / (3.0 * G), surface)


def update_stress(
    model: Model,
    Fe_trial: ArrayLike,
    J: ArrayLike,
    eps_vp: ArrayLike,
    fe_zz: ArrayLike | None = None,
) -> tuple[Array, Array, Array | None, ReturnResult]:
    """Return-map trial elastic deformation gradients; give the Cauchy stress tensors.

    Parameters
    ----------
    model : DruckerPrager or DruckerPragerCap
        The soil.
    Fe_trial : array_like (n, d, d)
        Trial elastic deformation gradients, d = 2 (plane strain) or 3 [-].
    J : array_like (n,)
        Total volume ratio det F [-].
    eps_vp : array_like (n,)
        Plastic volumetric strain, compaction positive [-].
    fe_zz : array_like (n,) or None
        Plane strain only: the out-of-plane elastic stretch (1 unless plastic flow changed
        it) [-].

    Returns
    -------
    Fe : ndarray (n, d, d)
        Returned elastic deformation gradients [-].
    sigma : ndarray (n, d, d)
        Cauchy stress, tension positive [Pa] (in-plane part in 2D).
    fe_zz : ndarray (n,) or None
        The returned out-of-plane elastic stretch (2D) [-].
    result : ReturnResult
        Principal values; in 2D the third principal direction is out of plane.
    """
    F = np.asarray(Fe_trial, float)
    d = F.shape[-1]
    U, S, Vt = np.linalg.svd(F)
    with np.errstate(divide="ignore"):
        logS = np.log(S)
    if d == 2:
        zz = np.ones(F.shape[0]) if fe_zz is None else np.asarray(fe_zz, float)
        e = np.concatenate([logS, np.log(zz)[:, None]], axis=1)
    else:
        e = logS
    res = return_mapping(model, e, J, eps_vp)
    S_new = np.exp(res.strain[:, :d])
    Fe = U @ (S_new[:, :, None] * Vt)
    sigma = U @ (res.stress[:, :d, None] * np.swapaxes(U, 1, 2))
    zz_new = np.exp(res.strain[:, 2]) if d == 2 else None
    return Fe, sigma, zz_new, res
