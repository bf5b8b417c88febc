"""The Wong-Reece rigid wheel: normal and shear stresses integrated around the contact arc.

Wheel layer. One registered model, :func:`wong_reece`, for driven, towed and braked (skidding)
rigid wheels, down to the locked wheel. The stress integrals use fixed Gauss-Legendre rules
after a change of variable that removes the endpoint singularity of the pressure-sinkage law,
and the entry angle of every operating point is found at once by a vectorised bracketed root
finder.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from terramech._numerics import bracketed_root, gauss_legendre_unit
from terramech.curve import TractionCurve, _adopting
from terramech.errors import ParameterError, SoilCapacityError
from terramech.kinematics import (
    ZeroCondition,
    skid_from_travel_reduction,
    slip_index_from_travel_reduction,
)
from terramech.registry import register
from terramech.running_gear import RigidWheel
from terramech.terrain.pressure_sinkage import bekker_modulus, reece_modulus
from terramech.terrain.shear import janosi_hanamoto
from terramech.terrain.soil import Soil

__all__ = ["WONG_REECE_REFERENCE", "wong_reece"]

WONG_REECE_REFERENCE = (
    "Wong J.Y., Reece A.R. (1967) Prediction of rigid wheel performance based on the analysis "
    "of soil-wheel stresses, Part I: driven rigid wheels, J. Terramechanics 4(1):81-98; "
    "Part II: towed rigid wheels, J. Terramechanics 4(2):7-25; Wong J.Y. (2008) Theory of "
    "Ground Vehicles, 4th ed., Wiley, Ch. 2; Ding L. et al. (2011) J. Terramechanics "
    "48(1):27-45 (slip-dependent sinkage exponent)"
)

#: Default coefficients of the maximum-stress angle, Wong & Reece (1967).
DEFAULT_C1 = 0.43
DEFAULT_C2 = 0.32

#: Gauss-Legendre nodes per panel (two panels in front of theta_m, two behind).
NODES_PER_PANEL = 20

_PRESSURE_SINKAGE = ("bekker", "reece")

#: Environment variable that chooses the stress-integral kernel: unset or ``0`` the numpy
#: path (the reference, the default), ``1`` the compiled Numba kernel (an error naming the
#: install command if Numba is missing), ``parallel`` the same on ``numba.get_num_threads()``
#: threads (one block of points each), ``auto``
#: the compiled kernel where Numba imports.
NUMBA_ENV = "TERRAMECH_NUMBA"

_numba_missing: str | None = None


def _compiled() -> Any:
    """The compiled kernels' module, or None for the numpy path (see :data:`NUMBA_ENV`)."""
    global _numba_missing
    choice = os.environ.get(NUMBA_ENV, "0").strip().lower()
    if choice in ("0", "no", "off", "false", "numpy", ""):
        return None
    if choice not in ("1", "yes", "on", "true", "numba", "auto", "parallel"):
        raise ParameterError(
            f"environment variable {NUMBA_ENV} must be 0 (numpy), 1 (numba), parallel (numba "
            f"on its threads) or auto, got {choice!r}"
        )
    if _numba_missing is None:
        try:
            from terramech.wheel import _wong_reece_numba
        except ImportError as exc:
            _numba_missing = str(exc)
        else:
            return _wong_reece_numba
    if choice == "auto":
        return None
    raise ParameterError(
        f"{NUMBA_ENV}={choice} asks for the compiled wong_reece kernel, but Numba cannot be "
        f"imported ({_numba_missing}); install it with pip install 'terramech[numba]'"
    )


def _option_number(name: str, value: Any, *, lo: float, hi: float, hi_open: bool = False) -> float:
    """A scalar option in [lo, hi] (or [lo, hi)); ParameterError naming the option otherwise."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise ParameterError(f"wong_reece option {name} must be a number, got {value!r}")
    v = float(value)
    upper_ok = v < hi if hi_open else v <= hi
    if not (math.isfinite(v) and lo <= v and upper_ok):
        bracket = ")" if hi_open else "]"
        raise ParameterError(
            f"wong_reece option {name} must lie in [{lo:g}, {hi:g}{bracket}, got {v:g}"
        )
    return v


def _power_of(base: float, n: NDArray[np.float64]) -> NDArray[np.float64]:
    """``base ** n``; where every exponent is the same (no slip-dependent exponent), one
    power broadcast instead of one per point: the same numbers where numpy's power is the
    C library's pow, as Python's is (x86-64 without AVX-512); within a unit of the last
    place otherwise."""
    if n.size and np.all(n == n.flat[0]):
        return np.full(n.shape, base ** float(n.flat[0]))
    return np.asarray(base**n)


#: The quantities :func:`wong_reece` computes into arrays of its own, which its curve takes
#: without a copy (``slip`` and ``load`` are the caller's and are copied).
_FRESH = frozenset(
    (
        "sinkage",
        "contact_length",
        "gross_traction",
        "motion_resistance",
        "net_traction",
        "torque",
        "rolling_radius",
        "slip_index",
        "motion_resistance_compaction",
        "motion_resistance_shear_inclination",
    )
)


def _smoothstep(t: NDArray[np.float64]) -> NDArray[np.float64]:
    """phi(t) = t^4 (35 - 84 t + 70 t^2 - 20 t^3): 0 -> 0, 1 -> 1, phi ~ 35 t^4 at both ends."""
    return t**4 * (35.0 + t * (-84.0 + t * (70.0 - 20.0 * t)))


@dataclass(frozen=True)
class _Arc:
    """Constants of one evaluation (wheel, soil, quadrature) and the stress integrand.

    Quadrature layout. The front region (theta_m..theta_1) is described by
    delta = theta_1 - theta in [0, d_m], the rear region (theta_2..theta_m) by
    rho = theta - theta_2 in [0, r_m]. The Wong-Reece rear stress at rho equals the front
    stress at delta = rho d_m / r_m, so the rear nodes are placed as the images of the
    front nodes and share their normal stress. Each region is cut in two panels at the same
    relative place: where the shear displacement changes sign (light braking, in whichever
    region that happens) or else half way. Each panel [p, q] is mapped by
    x = p + (q - p) phi(t) with the smoothstep :func:`_smoothstep`, whose quartic contact at
    both ends turns the delta^n and rho^n end behaviour of the normal stress into t^(4n+3)
    and resolves the boundary layers of the shear stress (width about K / R in angle) at the
    entry and at the sign change of j.
    """

    radius: float
    cohesion: float
    friction_angle: float
    shear_deformation_modulus: float
    sqrt_rebound: float  # sqrt(exit_sinkage_ratio)
    phi: NDArray[np.float64]  # phi(t) at the nodes
    jac: NDArray[np.float64]  # phi'(t) w at the nodes

    @classmethod
    def build(cls, nodes: int, **constants: float) -> _Arc:
        t, w = gauss_legendre_unit(nodes)
        return cls(phi=_smoothstep(t), jac=140.0 * t**3 * (1.0 - t) ** 3 * w, **constants)

    def angles(
        self, theta1: NDArray[np.float64], ratio: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Exit angle theta_2 and maximum-stress angle theta_m for entry angles theta_1."""
        # 1 - cos(theta_2) = lambda (1 - cos(theta_1)), written with half angles so that
        # small angles keep their precision: sin(theta_2 / 2) = sqrt(lambda) sin(theta_1 / 2).
        if self.sqrt_rebound > 0.0:
            theta2 = -2.0 * np.arcsin(self.sqrt_rebound * np.sin(0.5 * theta1))
        else:  # what the line above gives for finite theta_1 >= 0: -2 arcsin(0) = -0.0
            theta2 = -0.0 * np.abs(theta1)
        # theta_m in [0, theta_1]: a stress peak behind the lowest point would let the
        # rebounding soil push the wheel forward (negative compaction work, energy from a
        # passive soil); the caller refuses ratios >= 1 (no normal stress at all)
        theta_m = np.minimum(np.maximum(ratio * theta1, 0.0), theta1)
        return theta2, theta_m

    @staticmethod
    def shear_reversal(
        theta1: NDArray[np.float64], end: NDArray[np.float64], a: NDArray[np.float64]
    ) -> tuple[NDArray[np.bool_], NDArray[np.float64]]:
        """Where j = R [a delta - (sin theta_1 - sin(theta_1 - delta))] first changes sign.

        Only braked wheels (a = 1 - i_s < 1) can reverse: j starts positive when
        a > cos theta_1, peaks where cos theta = a and falls. Returns a mask of the points
        that reverse before the exit (delta = ``end``) and the reversal delta there,
        found by Newton's method safeguarded by bisection. Only this first sign change is
        used as a panel cut; a second one (light braking with strong rebound, where j turns
        positive again behind theta = -arccos(a)) stays inside its panel, which cost up to
        about 1e-5 of W R in torque in the cases tried (K / R down to 0.002).
        """
        has = np.zeros(theta1.shape, dtype=bool)
        where = np.array(end, dtype=float, copy=True)
        idx = np.flatnonzero((a < 1.0) & (a > np.cos(theta1)))
        if idx.size == 0:
            return has, where
        th, av, en = theta1[idx], a[idx], end[idx]
        s1, c1 = np.sin(th), np.cos(th)
        acos_a = np.arccos(av)
        lo = th - acos_a  # maximum of g
        hi = np.minimum(en, th + acos_a)  # g decreases on [lo, hi]
        # g = a delta - (sin theta_1 - sin theta), theta = theta_1 - delta
        ok = av * hi - s1 + np.sin(th - hi) < 0.0
        idx = idx[ok]
        th, av, s1, c1, lo, hi = (v[ok] for v in (th, av, s1, c1, lo, hi))
        if idx.size == 0:
            return has, where
        # Start from the root of the cubic Taylor form of g about delta = 0,
        # g / delta ~ (a - cos theta_1) - sin theta_1 delta / 2 + cos theta_1 delta^2 / 6,
        # kept inside the bracket.
        e = av - c1
        disc = np.maximum(0.25 * s1 * s1 - 2.0 * c1 * e / 3.0, 0.0)
        guess = 2.0 * e / (0.5 * s1 + np.sqrt(disc))  # the smaller root, without cancellation
        x = np.minimum(np.maximum(guess, lo), hi)
        with np.errstate(divide="ignore", invalid="ignore"):
            for _ in range(60):
                theta = th - x
                gx = av * x - s1 + np.sin(theta)
                pos = gx > 0.0
                lo = np.where(pos, x, lo)
                hi = np.where(pos, hi, x)
                newton = x - gx / (av - np.cos(theta))
                inside = (newton >= lo) & (newton <= hi)  # False for NaN
                x_new = np.where(inside, newton, 0.5 * (lo + hi))
                step = np.max(np.abs(x_new - x))
                x = x_new
                if step <= 1e-9:
                    break
        has[idx] = True
        where[idx] = x
        return has, where

    def stresses(
        self,
        theta1: NDArray[np.float64],
        stress_scale: NDArray[np.float64],
        n: NDArray[np.float64],
        ratio: NDArray[np.float64],
        a: NDArray[np.float64],
        b: NDArray[np.float64],
    ) -> tuple[NDArray[np.float64], ...]:
        """Quadrature weights, cos, sin, normal and shear stress at every node of every point.

        Per-point arrays have shape (P,); the results have shape (P, 2, 2, N) (region: front,
        rear; panel; node), the normal stress (P, 1, 2, N), shared by both regions. Angles
        are handled through delta = theta_1 - theta and its half-angle sine and cosine, so
        nothing cancels near the entry.
        """
        theta2, theta_m = self.angles(theta1, ratio)
        d_m = theta1 - theta_m  # front width
        d_end = theta1 - theta2
        r_m = d_end - d_m  # rear width
        has, d_rev = self.shear_reversal(theta1, d_end, a)
        in_front = has & (d_rev < d_m)
        in_rear = has & ~in_front
        with np.errstate(divide="ignore", invalid="ignore"):
            # relative place of the cut, the same in both regions
            frac = np.where(
                in_front,
                d_rev / np.where(in_front, d_m, 1.0),
                np.where(in_rear, (d_end - d_rev) / np.where(in_rear & (r_m > 0), r_m, 1.0), 0.5),
            )
        frac = np.minimum(np.maximum(frac, 0.0), 1.0)
        # panel widths and starts, shape (P, region, panel): front panels measured in
        # delta from the entry, rear panels in rho from the exit
        size = np.stack((d_m, r_m), axis=1)
        width = np.empty((theta1.size, 2, 2))
        width[:, :, 0] = frac[:, None] * size
        width[:, :, 1] = size - width[:, :, 0]
        # The nodes' arrays are built with in-place operations: at a few hundred points each
        # is a few hundred kB, and fewer temporaries make the evaluation about a quarter faster.
        delta = width[:, :, :, None] * self.phi  # (P, 2, 2, N)
        delta[:, :, 1] += width[:, :, 0, None]
        weight = width[:, :, :, None] * self.jac
        rear = delta[:, 1]
        np.subtract(d_end[:, None, None], rear, out=rear)  # theta_1 - theta at the rear nodes
        sh = np.multiply(delta, 0.5)
        np.sin(sh, out=sh)
        # 0 <= delta / 2 < pi / 2, so the cosine is the positive root (cheaper than np.cos)
        sh2 = sh * sh
        ch = np.subtract(1.0, sh2)
        np.sqrt(ch, out=ch)
        s1 = np.sin(theta1)[:, None, None, None]
        c1 = np.cos(theta1)[:, None, None, None]
        # Normal stress on the front nodes, shared by their rear images (shape (P, 1, 2, N)):
        # cos(theta) - cos(theta_1) = 2 sin(delta/2) sin(theta_1 - delta/2)
        sf, cf = sh[:, :1], ch[:, :1]
        depth = s1 * cf
        depth -= c1 * sf
        depth *= sf
        depth *= 2.0
        np.maximum(depth, 0.0, out=depth)
        # one exponent for all points unless it depends on slip (numpy has fast paths for
        # scalar exponents such as 1 and 0.5)
        power = float(n[0]) if n.size and np.all(n == n[0]) else n[:, None, None, None]
        sigma = np.power(depth, power, out=depth)
        sigma *= stress_scale[:, None, None, None]
        # sin(delta) = 2 sh ch and cos(delta) = 1 - 2 sh^2; theta = theta_1 - delta
        sin_d = np.multiply(sh, ch, out=ch)
        sin_d *= 2.0
        cos_d = np.multiply(sh2, -2.0, out=sh2)
        cos_d += 1.0
        cos_t = c1 * cos_d
        cos_t += s1 * sin_d
        sin_t = np.multiply(s1, cos_d, out=cos_d)
        sin_t -= np.multiply(c1, sin_d, out=sin_d)
        # j = R [A delta - B (sin theta_1 - sin theta)]; the difference of sines loses only
        # absolute precision (1e-16) near the entry, where j is small anyway
        r_b = (self.radius * b)[:, None, None, None]
        j = np.multiply((self.radius * a)[:, None, None, None], delta, out=delta)
        j -= r_b * s1
        j += r_b * sin_t
        tau = janosi_hanamoto(
            j,
            sigma,
            cohesion=self.cohesion,
            friction_angle=self.friction_angle,
            shear_deformation_modulus=self.shear_deformation_modulus,
        )
        return weight, cos_t, sin_t, sigma, tau

    def vertical(self, theta1: NDArray[np.float64], *params: NDArray[np.float64]) -> Any:
        """The integral of sigma cos(theta) + tau sin(theta) over the arc [Pa rad]."""
        weight, cos_t, sin_t, sigma, tau = self.stresses(theta1, *params)
        integrand = np.multiply(tau, sin_t, out=tau)
        integrand += sigma * cos_t
        integrand *= weight
        return np.sum(integrand, axis=(1, 2, 3))


@register(
    "wong_reece",
    family="rigid wheel",
    running_gear=(RigidWheel,),
    required=("k_c", "k_phi", "n", "cohesion", "friction_angle", "shear_deformation_modulus"),
    reference=WONG_REECE_REFERENCE,
    summary=(
        "rigid wheel by stress integration around the contact arc (Wong-Reece), "
        "driving, towed and skidding to the locked wheel"
    ),
)
def wong_reece(
    running_gear: RigidWheel,
    soil: Soil,
    load: NDArray[np.float64],
    slip: NDArray[np.float64],
    *,
    pressure_sinkage: str = "bekker",
    c1: float | None = None,
    c2: float | None = None,
    exit_sinkage_ratio: float = 0.0,
    sinkage_exponent_slip: float | None = None,
) -> TractionCurve:
    """Rigid wheel performance from the normal and shear stresses on the contact arc.

    Parameters
    ----------
    running_gear : RigidWheel
        The wheel: radius R [m] and width b [m]. Grousers are ignored (a smooth rim; a note
        says so when the wheel has any).
    soil : Soil
        Needs ``k_c`` [N m^-(n+1)], ``k_phi`` [N m^-(n+2)], ``n`` [-], ``cohesion`` [Pa],
        ``friction_angle`` [deg] and ``shear_deformation_modulus`` K [m]; for
        ``pressure_sinkage="reece"`` also ``reece_k_c`` [-], ``reece_k_phi`` [-] and
        ``bulk_density`` [kg m^-3]. Optional ``max_stress_c1`` [-], ``max_stress_c2`` [-] and
        ``sinkage_exponent_slip`` [-] give the defaults of the options of the same meaning.
    load : ndarray
        Vertical load W [N], > 0, broadcast with ``slip``.
    slip : ndarray
        ASAE S296 travel reduction s [-], <= 1, the wheel radius being the reference radius;
        s < 0 is a braked (skidding) wheel, ``-inf`` the locked wheel.
    pressure_sinkage : {"bekker", "reece"}
        Pressure-sinkage law of the normal stress: Bekker's ``(k_c / b + k_phi) z^n`` or
        Reece's ``(c k'_c + gamma b k'_phi) (z / b)^n`` [-].
    c1 : float, optional
        Coefficient c1 of the maximum-stress angle theta_m = (c1 + c2 s_w) theta_1 [-], in
        [0, 1]. Default: the soil's ``max_stress_c1``, else 0.43 (Wong & Reece 1967).
    c2 : float, optional
        Coefficient c2 of the maximum-stress angle [-], in [-1, 1]. Default: the soil's
        ``max_stress_c2``, else 0.32 (Wong & Reece 1967).
    exit_sinkage_ratio : float
        Rebound ratio lambda [-], 0 <= lambda < 1 (the rear/front "wheel sinkage ratio" of
        Ishigami et al. 2007): the soil behind the lowest point of the rim springs back by
        lambda z and stays in contact up to that height, theta_2 = -arccos(1 - lambda z / R);
        the rut left behind is (1 - lambda) z deep. 0 (default): no rebound, theta_2 = 0.
    sinkage_exponent_slip : float, optional
        Slope n1 of the slip-dependent sinkage exponent n = n0 + n1 |s_w| [-] (Ding et al.
        2011), n0 the soil's ``n``. Default: the soil's ``sinkage_exponent_slip``, else 0.

    Returns
    -------
    TractionCurve
        Sinkage z = R (1 - cos theta_1), ``contact_length`` = R (sin theta_1 - sin theta_2)
        (horizontal projection), gross traction (T / R when driving; see Notes for braking),
        net traction (drawbar pull), motion
        resistance with components ``compaction`` and ``shear_inclination``, torque, rolling
        radius R; extras ``entry_angle``, ``exit_angle`` and ``max_stress_angle`` [rad].

    Raises
    ------
    SoilCapacityError
        The soil cannot carry the load even with the wheel sunk to its axle (theta_1 = 90 deg).
    ParameterError
        An option out of range or unknown ``pressure_sinkage``; k_eq <= 0; n(s) <= 0.
    MissingParameterError
        ``pressure_sinkage="reece"`` on a soil without the Reece moduli or a bulk density.

    Notes
    -----
    Angles theta are measured from the vertical below the axle, positive forward; the soil
    touches the rim from the entry angle theta_1 (front) to the exit angle theta_2 <= 0.

    *Normal stress* (Wong & Reece 1967, Part I; Wong 2008, Ch. 2). With
    k_eq = k_c / b + k_phi (Bekker) or (c k'_c + gamma b k'_phi) / b^n (Reece) and
    theta_m = (c1 + c2 s_w) theta_1 clipped into [0, theta_1]::

        front, theta_m <= theta <= theta_1:
            sigma = k_eq R^n (cos theta - cos theta_1)^n
        rear, theta_2 <= theta <= theta_m:
            sigma = k_eq R^n [cos(theta_1 - (theta - theta_2)(theta_1 - theta_m)
                                            / (theta_m - theta_2)) - cos theta_1]^n

    *Shear displacement* (Wong & Reece 1967; Wong 2008, Ch. 2) and *shear stress*
    (Janosi & Hanamoto 1961, :func:`~terramech.terrain.shear.janosi_hanamoto`)::

        driving, s >= 0:  j = R [(theta_1 - theta) - (1 - s)(sin theta_1 - sin theta)]
        braking, s < 0:   j = R [(1 - i_s)(theta_1 - theta) - (sin theta_1 - sin theta)]
        tau = (c + sigma tan phi)(1 - exp(-|j| / K)) sign(j)

    with Wong's skid i_s = 1 - omega R / v = -s / (1 - s)
    (:func:`~terramech.kinematics.skid_from_travel_reduction`). The braking form is the
    driving form multiplied by omega R / v, i.e. displacement per distance travelled rather
    than per distance rolled; the two agree at s = 0 and the locked wheel (i_s = 1) gets the
    finite j = -R (sin theta_1 - sin theta). In light braking j changes sign along the arc
    (forward shear near the entry, rearward behind); the sign of tau follows j.

    *Forces* (Wong 2008, Ch. 2)::

        W  = b R  int (sigma cos theta + tau sin theta) dtheta   (vertical equilibrium)
        DP = b R  int (tau cos theta - sigma sin theta) dtheta   (net traction)
        T  = b R^2 int tau dtheta                                (axle torque)

    all over theta_2..theta_1. With tau+ = max(tau, 0) and tau- = min(tau, 0), the gross
    traction is ``GT = b R int (tau+ + tau- cos theta) dtheta``: T / R wherever the shear
    acts forward (all of driving, s >= 0), and the horizontal part of the shear that acts
    backward (braking). The motion resistance GT - DP = b R int sigma sin theta dtheta +
    b R int tau+ (1 - cos theta) dtheta is reported in two parts, both >= 0: ``compaction``,
    the horizontal component of the normal stress (with theta_2 = theta_m = 0 and no shear it
    equals Bekker's rut-making work (k_c + b k_phi) z^(n+1) / (n + 1) exactly; >= 0 because
    theta_m >= 0, see below), and ``shear_inclination``, the part of the forward rim shear's
    torque that does not push the wheel because the rim is inclined. Rearward shear on the
    inclined rim has a torque-equivalent force T / R larger than the braking force it gives;
    counted as a resistance that surplus was negative (MR < 0 at the locked wheel with a
    large exit_sinkage_ratio, where the long rear arc outweighed the compaction), so it is
    left out of the gross braking force instead; the torque is always the full
    ``b R^2 int tau dtheta``, so in braking GT R differs from the torque by
    ``b R^2 int tau- (1 - cos theta) dtheta``. The definition is continuous in slip. The entry
    angle theta_1 solves W(theta_1) = load.

    *Slip-dependent exponent* (Ding et al. 2011): n = n0 + n1 |s_w|; with Reece's law the
    modulus uses the same n.

    Assumptions and departures from the papers:

    - *Braking.* Wong & Reece (1967, Part II) treat towed wheels; the maximum-stress relation
      theta_m = (c1 + c2 i) theta_1 was fitted to driven wheels. For braking this model uses
      the signed Wong slip s_w = -i_s (so s_w runs from 0 to -1 at the locked wheel and stays
      in [-1, 1] over the whole range), in theta_m, in the shear displacement (as above) and
      in the slip-dependent exponent. This extrapolation is this library's choice, not a
      fitted result: with the default coefficients theta_m moves back from 0.43 theta_1
      (towed) to 0.11 theta_1 (locked).
    - theta_m is clipped into [0, theta_1]: with a rebound exit (theta_2 < 0) a stress peak
      behind the lowest point would make the rebounding soil push the wheel forward
      (negative compaction resistance, work from a passive soil). Coefficients with
      c1 + c2 s_w >= 1 (the peak at or ahead of the entry, where the normal stress vanishes
      and nothing carries the load) are refused with a ParameterError.
    - The rebound exit angle follows the rear-sinkage-ratio form used for rover wheels
      (Ishigami et al. 2007); the rear stress mapping is unchanged by it.
    - Smooth rim: grousers are ignored (no effective-radius increase, no lug thrust).
      No bulldozing resistance (the stress integral covers the rim only).
    - Rolling radius and slip reference: the geometric wheel radius R.

    Behaviour to know: at high slip the drawbar pull can pass a maximum and fall (slip
    sinkage raises the compaction resistance faster than the shear saturates), and on some
    soils the braking force passes a shallow maximum before the locked wheel (theta_m moving
    back lowers the sinkage and with it the compaction resistance). Both follow from the
    equations above, not from the numerics.

    Numerics: the arc is cut at theta_m and, in light braking, where j changes sign (found
    by safeguarded Newton iteration), into four panels of 20 Gauss-Legendre nodes each, placed
    by a smoothstep map x = p + (q - p) phi(t) with phi ~ 35 t^4 at both ends. The map turns
    the (theta_1 - theta)^n and (theta - theta_2)^n end behaviour of the normal stress into
    t^(4n + 3) and resolves the shear-stress boundary layers (about K / R rad wide) at the
    entry and at the sign change. The rear nodes are the images of the front nodes under the
    Wong-Reece mapping, so they share the normal stress. The relative sinkage u = z / R is
    found in (0, 1) for all points at once by Chandrupatla's bracketed method (started from
    Bekker's closed-form sinkage), on the residual (W / load)^(1 / (n + 1/2)) - 1, to 1e-9.
    Against adaptive quadrature and Brent's method on each point the results agree to 1e-7
    or better for ordinary soils and 5e-6 for a very stiff shear response (K / R = 1e-3); see
    ``benchmarks/bench_wong_reece.py``. With the environment variable ``TERRAMECH_NUMBA=1``
    (and ``pip install 'terramech[numba]'``) a compiled Numba kernel solves each point with
    the same quadrature written out per point, by Newton's method on the sinkage with the
    exact derivative of the stress integrals (integrand and panel limits) and a start
    extrapolated from the points before (along the slip or the load): about one quadrature
    pass per point on a traction-curve grid instead of about six, W = load to about 1e-15.
    Its node loop is vectorised (polynomial sine, exp and power, no branches), and each
    panel takes 12, 16 or 20 nodes by an a-priori estimate of the quadrature error (the
    shear stress's boundary layer, about K / R wide, against the panel; 20 wherever the
    shear displacement reverses). Results agree with adaptive quadrature at tight
    tolerances to 1e-7 (3.5e-7 where the 20-node panels themselves leave that), and with
    the numpy path (the default and the reference) to about 1e-7, about 20-40 times faster
    (``TERRAMECH_NUMBA=parallel`` runs blocks of points on ``numba.get_num_threads()``
    threads); the first call on a machine
    compiles it (seconds, then cached).

    Equation numbers are not quoted: the printed sources were not at hand to check them
    against, so the equations are written out in full instead.

    References
    ----------
    .. [1] Wong J.Y., Reece A.R. (1967). Prediction of rigid wheel performance based on the
       analysis of soil-wheel stresses. Part I: Performance of driven rigid wheels.
       J. Terramechanics 4(1):81-98. Part II: Performance of towed rigid wheels.
       J. Terramechanics 4(2):7-25.
    .. [2] Wong J.Y. (2008). Theory of Ground Vehicles, 4th ed., Wiley, Ch. 2.
    .. [3] Ding L., Gao H., Deng Z., Nagatani K., Yoshida K. (2011). Experimental study and
       analysis on driving wheels' performance for planetary exploration rovers moving in
       deformable soil. J. Terramechanics 48(1):27-45.
    .. [4] Ishigami G., Miwa A., Nagatani K., Yoshida K. (2007). Terramechanics-based model
       for steering maneuver of planetary exploration rovers on loose soil. J. Field
       Robotics 24(3):233-250.

    Examples
    --------
    The rover wheel and Toyoura sand of Ishigami et al. (2007), with their maximum-stress
    coefficients and rear sinkage ratio, at 20 % slip:

    >>> import terramech as tm
    >>> sand = tm.Soil(k_c=1370.0, k_phi=814e3, n=1.0, cohesion=800.0, friction_angle=37.2,
    ...                shear_deformation_modulus=0.036, name="Toyoura sand")
    >>> wheel = tm.RigidWheel(radius=0.09, width=0.11)
    >>> c = tm.traction_curve("wong_reece", wheel, sand, load=64.68, slip=[0.2],
    ...                       c1=0.4, c2=0.15, exit_sinkage_ratio=0.9)
    >>> round(float(c.sinkage[0]) * 1e3, 3)  # [mm]
    15.571
    >>> round(float(c.net_traction[0]), 3), round(float(c.torque[0]), 4)  # [N], [N m]
    (10.057, 1.4717)
    """
    R, b = running_gear.radius, running_gear.width
    if pressure_sinkage not in _PRESSURE_SINKAGE:
        raise ParameterError(
            f"wong_reece option pressure_sinkage must be one of "
            f"{', '.join(map(repr, _PRESSURE_SINKAGE))}, got {pressure_sinkage!r}"
        )
    if c1 is None:
        c1 = DEFAULT_C1 if soil.max_stress_c1 is None else soil.max_stress_c1
    if c2 is None:
        c2 = DEFAULT_C2 if soil.max_stress_c2 is None else soil.max_stress_c2
    c1_v = _option_number("c1", c1, lo=0.0, hi=1.0)
    c2_v = _option_number("c2", c2, lo=-1.0, hi=1.0)
    lam = _option_number("exit_sinkage_ratio", exit_sinkage_ratio, lo=0.0, hi=1.0, hi_open=True)
    if sinkage_exponent_slip is None:
        sinkage_exponent_slip = soil.sinkage_exponent_slip or 0.0
    n1 = _option_number("sinkage_exponent_slip", sinkage_exponent_slip, lo=-3.0, hi=3.0)
    assert soil.shear_deformation_modulus is not None  # registry checked `required`

    shape = np.shape(slip)
    s = np.ravel(np.asarray(slip, dtype=float))
    w_load = np.ravel(np.broadcast_to(np.asarray(load, dtype=float), shape))

    # Signed Wong slip s_w in [-1, 1] and the factors of j = R [A (th1 - th) - B (sin - sin)]
    skid = skid_from_travel_reduction(s)
    driving = s >= 0.0
    s_w = np.where(driving, s, -skid)
    fac_a = np.where(driving, 1.0, 1.0 - skid)
    fac_b = np.where(driving, 1.0 - np.where(driving, s, 0.0), 1.0)
    ratio = c1_v + c2_v * s_w
    if np.any(ratio >= 1.0):
        i = int(np.argmax(ratio))
        raise ParameterError(
            f"wong_reece: the maximum-stress angle theta_m = (c1 + c2 s_w) theta_1 reaches the "
            f"entry angle at slip {s[i]:g} (c1 + c2 s_w = {c1_v:g} + {c2_v:g} x {s_w[i]:g} = "
            f"{ratio[i]:g}); there the Wong-Reece normal stress is zero everywhere and the "
            "wheel carries no load. The model needs c1 + c2 s_w < 1 at every slip "
            "(s_w: the slip for driving, minus the skid for braking)"
        )

    n = soil.n + n1 * np.abs(s_w)
    if np.any(n <= 0.0) or np.any(n > 3.0):
        bad = float(n[(n <= 0.0) | (n > 3.0)][0])
        raise ParameterError(
            f"wong_reece option sinkage_exponent_slip = {n1:g} gives a sinkage exponent "
            f"n = n0 + n1 |s_w| = {bad:g} with n0 = {soil.n:g}; n must lie in (0, 3]"
        )
    if pressure_sinkage == "bekker":
        k_eq = float(bekker_modulus(b, k_c=soil.k_c, k_phi=soil.k_phi))
        if k_eq <= 0.0:
            raise ParameterError(
                f"soil {soil.label!r}: k_c / b + k_phi must be > 0 for width b = {b:g} m, "
                f"got {k_eq:g} (k_c = {soil.k_c:g}, k_phi = {soil.k_phi:g})"
            )
        r_pow_n = _power_of(R, n)
        stress_scale = k_eq * r_pow_n  # sigma = k_eq (R (cos - cos))^n
    else:
        soil.require(
            "reece_k_c",
            "reece_k_phi",
            "bulk_density",
            model="wong_reece (pressure_sinkage='reece')",
        )
        assert soil.reece_k_c is not None and soil.reece_k_phi is not None
        assert soil.bulk_density is not None
        # Reece's modulus is (c k'_c + gamma b k'_phi) / b^n: its numerator is the n = 0 value,
        # divided here by b^n for the (possibly slip-dependent) exponent of each point.
        numerator = float(
            reece_modulus(
                b,
                cohesion=soil.cohesion,
                bulk_density=soil.bulk_density,
                reece_k_c=soil.reece_k_c,
                reece_k_phi=soil.reece_k_phi,
                n=0.0,
            )
        )
        if numerator <= 0.0:
            raise ParameterError(
                f"soil {soil.label!r}: c k'_c + gamma b k'_phi must be > 0 for width "
                f"b = {b:g} m, got {numerator:g}"
            )
        stress_scale = numerator * _power_of(R / b, n)
        r_pow_n = None

    arc = _Arc.build(
        NODES_PER_PANEL,
        radius=R,
        cohesion=soil.cohesion,
        friction_angle=soil.friction_angle,
        shear_deformation_modulus=soil.shear_deformation_modulus,
        sqrt_rebound=math.sqrt(lam),
    )
    params = (stress_scale, n, ratio, fac_a, fac_b)
    kernel = _compiled()
    constants = (
        R,
        soil.cohesion,
        math.tan(math.radians(soil.friction_angle)),
        soil.shear_deformation_modulus,
        math.sqrt(lam),
        arc.phi,
        arc.jac,
    )

    def vertical(theta1: NDArray[np.float64], *p: NDArray[np.float64]) -> Any:
        if kernel is None:
            return arc.vertical(theta1, *p)
        return kernel.arc_sums(theta1, *p, *constants, False)[:, 0]

    target = w_load / (b * R)  # load per b R [Pa rad]
    # The unknown is the relative sinkage u = z / R = 1 - cos(theta_1) in [0, 1]. The load
    # grows about as u^(n + 1/2) (Bekker's shallow-sinkage form), so the residual
    # (W / load)^(1 / (n + 1/2)) - 1 is close to linear in u and the root finder converges
    # in a few iterations; the signed power keeps it defined should W be negative.
    power = 1.0 / (n + 0.5)

    def entry_angle(u: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.asarray(2.0 * np.arcsin(np.sqrt(0.5 * u)))

    def signed_root(ratio_w: Any, pw: Any) -> Any:
        return np.sign(ratio_w) * np.abs(ratio_w) ** pw - 1.0

    def residual(u: NDArray[np.float64], tgt: Any, pw: Any, *p: Any) -> Any:
        return signed_root(vertical(entry_angle(u), *p) / tgt, pw)

    # A first guess from Bekker's closed form z0 = [3 W / ((3 - n) k_eq b sqrt(D))]^(2/(2n+1))
    # (normal stress only, small sinkage), evaluated in the same call as the capacity.
    n_g = np.minimum(n, 2.5)
    k_b = stress_scale / (_power_of(R, n) if r_pow_n is None else r_pow_n) * b
    load_g = w_load
    if n.size and np.all(n == n[0]):
        # one exponent: the guess depends on the load alone, so it is computed on the load
        # as given (20 values for a 20 x 1000 grid, not 20,000 powers) and broadcast: the
        # same numbers
        n_g, k_b = n_g[:1], k_b[:1]
        load_g = np.asarray(load, dtype=float)
    with np.errstate(over="ignore", divide="ignore"):
        z_guess = (3.0 * load_g / ((3.0 - n_g) * k_b * math.sqrt(2.0 * R))) ** (
            2.0 / (2.0 * n_g + 1.0)
        )
    u_guess = np.minimum(np.maximum(z_guess / R, 1e-6), 0.99)
    if load_g is not w_load:
        u_guess = np.ravel(np.broadcast_to(u_guess, shape))

    solved = None
    if kernel is not None:
        # the compiled solver: Newton's method per point with the exact derivative,
        # continuation along the points; None for any point it leaves to the numpy path
        threads = os.environ.get(NUMBA_ENV, "").strip().lower() == "parallel"
        solved = kernel.solve_all(target, u_guess, *params, *constants, s_w, parallel=threads)
    rows = None
    if solved is not None:
        # the curve's arrays in one compiled pass (the numbers of the numpy lines below)
        u, sums = solved
        rows = kernel.finish(u, sums, ratio, s, R, b, math.sqrt(lam))
    else:
        with np.errstate(under="ignore"):
            f_guess = signed_root(vertical(entry_angle(u_guess), *params) / target, power)
            # Capacity: what the soil carries with the wheel sunk to its axle (theta_1 = pi/2).
            # It is the upper end of the bracket where the guess sinks too little; where the guess
            # already carries more than the load, so does the axle-deep wheel (the load grows
            # with sinkage), and the guess closes the bracket.
            below = f_guess < 0.0
            capacity = np.full(s.shape, np.inf)
            if np.any(below):
                axle_deep = entry_angle(np.ones(int(np.count_nonzero(below))))
                capacity[below] = b * R * vertical(axle_deep, *(p[below] for p in params))
            over = ~(w_load < capacity)
            if np.any(over & (capacity <= 0.0)):
                i = int(np.flatnonzero(over & (capacity <= 0.0))[0])
                raise SoilCapacityError(
                    f"soil {soil.label!r} carries no load under a rigid wheel R = {R:g} m, "
                    f"b = {b:g} m at slip {s[i]:g}: sunk to the axle, the stresses on the rim give "
                    f"a vertical force of {capacity[i]:.4g} N (the braking shear pushes the wheel "
                    "down more than the normal stress carries it), so no sinkage balances a load"
                )
            if np.any(over):
                i = int(np.flatnonzero(over)[np.argmax((w_load - capacity)[over])])
                raise SoilCapacityError(
                    f"load {w_load[i]:g} N is more than soil {soil.label!r} can carry under a "
                    f"rigid wheel R = {R:g} m, b = {b:g} m at slip {s[i]:g}: sunk to the axle "
                    f"it carries {capacity[i]:.4g} N (load must be < {capacity[i]:.4g} N)"
                )
            f_upper = signed_root(capacity / w_load, power)  # inf where not below (unused there)
            # u = 0: no contact, W = 0, residual -1; the guess narrows the bracket from one side.
            u = bracketed_root(
                residual,
                np.where(below, u_guess, 0.0),
                np.where(below, 1.0, u_guess),
                args=(target, power, *params),
                f_lower=np.where(below, f_guess, -1.0),
                f_upper=np.where(below, f_upper, f_guess),
                xtol=1e-300,  # relative tolerance only: u may be tiny under a light load
                xrtol=1e-11,
                ftol=1e-9,
                what="sinkage (vertical equilibrium)",
            )
            theta1 = entry_angle(u)
            if kernel is not None:
                sums = kernel.arc_sums(theta1, *params, *constants, True)
            else:
                weight, cos_t, sin_t, sigma, tau = arc.stresses(theta1, *params)
    bR = b * R
    axes = (1, 2, 3)
    # Forward shear (tau > 0) acting along the inclined rim: its torque-equivalent force T/R
    # exceeds its horizontal part by int tau (1 - cos theta), which the torque spends without
    # pushing the wheel: a resistance. Rearward (braking) shear: its horizontal part is the
    # braking force it gives, and T/R overstates it by the same kind of term, which is not a
    # resistance (counted there it was negative, MR < 0 at the locked wheel with rebound); so
    # the gross traction takes the horizontal part of the rearward shear.
    if rows is not None:  # kernel.finish did the lines below
        theta1, theta2, theta_m, sinkage, contact_length = rows[:5]
        torque, gross, compaction, inclination, resistance, net, slip_index = rows[5:]
    else:
        theta2, theta_m = arc.angles(theta1, ratio)
        if kernel is not None:
            torque = bR * R * sums[:, 1]
            gross = bR * sums[:, 2]
            compaction = bR * sums[:, 3]
            inclination = bR * sums[:, 4]
        else:
            torque = bR * R * np.sum(weight * tau, axis=axes)
            tau_fwd = np.maximum(tau, 0.0)
            tau_back = np.minimum(tau, 0.0)
            gross = bR * np.sum(weight * (tau_fwd + tau_back * cos_t), axis=axes)
            compaction = bR * np.sum(weight * sigma * sin_t, axis=axes)
            inclination = bR * np.sum(weight * tau_fwd * (1.0 - cos_t), axis=axes)
        resistance = compaction + inclination
        net = gross - resistance
        sinkage = R * u
        # sin(theta_2) is theta_2 itself (-0.0) without rebound
        contact_length = R * (np.sin(theta1) - (np.sin(theta2) if lam > 0.0 else theta2))
        slip_index = slip_index_from_travel_reduction(s, R)

    def grid(x: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.reshape(x, shape)

    notes: list[str] = []
    if running_gear.grouser_height > 0.0 or running_gear.grouser_count > 0:
        notes.append("grousers ignored: wong_reece treats the rim as smooth")
    clipped = ratio < 0.0
    if np.any(clipped):
        notes.append(
            "maximum-stress angle clipped to the lowest point (c1 + c2 s_w < 0) at some points"
        )
    return _adopting(
        _FRESH,
        model="wong_reece",
        slip=np.reshape(s, shape),
        load=np.reshape(w_load, shape),
        sinkage=grid(sinkage),
        contact_length=grid(contact_length),
        gross_traction=grid(gross),
        motion_resistance=grid(resistance),
        net_traction=grid(net),
        torque=grid(torque),
        rolling_radius=np.full(shape, R),
        slip_index=grid(slip_index),
        zero_condition=ZeroCondition(R, "rigid wheel radius (geometric)"),
        resistance_components={
            "compaction": grid(compaction),
            "shear_inclination": grid(inclination),
        },
        parameters={
            "running_gear": running_gear.to_dict(),
            "soil": soil.to_dict(),
            "options": {
                "pressure_sinkage": pressure_sinkage,
                "c1": c1_v,
                "c2": c2_v,
                "exit_sinkage_ratio": lam,
                "sinkage_exponent_slip": n1,
            },
        },
        extras={
            "entry_angle": grid(theta1),
            "exit_angle": grid(theta2),
            "max_stress_angle": grid(theta_m),
        },
        extra_units={"entry_angle": "rad", "exit_angle": "rad", "max_stress_angle": "rad"},
        notes=tuple(notes),
    )
