"""Compiled (Numba) kernels of :func:`terramech.wheel.wong_reece` (private, optional).

Imported only by :func:`terramech.wheel.wong_reece._compiled`, and only where Numba is
installed (``pip install 'terramech[numba]'``). Two kernels, both the numpy path's
quadrature (``wong_reece._Arc.stresses``: the same panels, nodes, half-angle formulas and
safeguarded Newton search for the reversal of the shear displacement) written out per
operating point:

- :func:`arc_sums`: the arc sums at given entry angles; agrees with the numpy path to
  round-off (about 1e-13).
- :func:`solve`: the whole vertical equilibrium per point. Each quadrature pass
  (:func:`_pass`) also gives the exact derivatives of the sums with respect to the entry
  angle, so the sinkage comes from Newton's method (quadratic convergence) started by
  continuation (extrapolated from the points before, along the slip or the load); on a
  traction-curve grid it takes about one pass per point where the numpy path's bracketed
  search takes about six. It solves W = load to about 1e-15.

The pass differs from the numpy path in two ways, both for speed:

- its node loop has no branches and no library calls (sine, exp - 1 and the power are
  polynomials on reduced arguments, :func:`_sin_half`, :func:`_expm1_neg`,
  :func:`_pow_pos`, within a few units of the last place of ``math``'s), so LLVM
  vectorises it (AVX2 here); Numba's SVML route is not open (PyPI's llvmlite has no SVML
  patch);
- its own node layout (:func:`node_tables`). Each region is cut in two panels as on the
  numpy path, but the panel at the entry (front) or the exit (rear), where the normal
  stress goes as delta^n and the shear stress's boundary layer starts, takes Gauss-Legendre
  nodes mapped by x = t^4 (12 nodes, or 16 or 24 where the layer is narrow against the
  panel, by an a-priori error estimate), and the second panel, smooth at both ends, 8 plain
  Gauss-Legendre nodes; points whose shear displacement reverses (light braking) keep the
  numpy path's 20-node smoothstep rule on both. The numpy path's smoothstep clusters nodes
  at both ends of every panel, which the smooth ends do not need: against scipy's quad of
  the stresses written out the compiled sums are within 1.5e-10 of the vertical sum where
  the numpy path's 20 nodes leave 1.1e-8 (``tests/wheel/test_speed_kernels.py``). Node
  counts are multiples of 4, so the vectorised loop has no scalar remainder. Against quad
  + brentq at tight tolerances (six soils and wheels, the locked wheel to 90 % slip) the
  sinkage, pull and torque agree to 9e-9, except at light braking with strong rebound
  (the rover wheel, rebound 0.9: 3.5e-7 in torque, what the 20-node smoothstep used there
  leaves on the numpy path too); with :data:`NODE_RULE` False (the numpy rule everywhere)
  they agree with the numpy path to about 2e-9, its tolerance 1e-9 on the residual.

The numpy path stays the reference. :func:`solve_threads` runs blocks of points on threads
(``TERRAMECH_NUMBA=parallel``, as many as ``numba.get_num_threads()``); a sweep spreads its
chunks over processes anyway.
"""

from __future__ import annotations

import math
import os
from typing import Any

import numba
import numpy as np

__all__ = ["arc_sums", "finish", "solve", "solve_all"]


@numba.njit(cache=True, nogil=True)
def _reversal(th1: float, end: float, a: float, c1: float, s1: float) -> float:
    """delta where j first changes sign before ``end``, or -1.0 (see _Arc.shear_reversal);
    ``c1``, ``s1``: cos and sin of ``th1``."""
    if not (a < 1.0 and a > c1):
        return -1.0
    acos_a = math.acos(a)
    lo = th1 - acos_a
    hi = min(end, th1 + acos_a)
    if not (a * hi - s1 + math.sin(th1 - hi) < 0.0):
        return -1.0
    e = a - c1
    disc = max(0.25 * s1 * s1 - 2.0 * c1 * e / 3.0, 0.0)
    guess = 2.0 * e / (0.5 * s1 + math.sqrt(disc))
    x = min(max(guess, lo), hi)
    for _ in range(60):
        theta = th1 - x
        gx = a * x - s1 + math.sin(theta)
        if gx > 0.0:
            lo = x
        else:
            hi = x
        den = a - math.cos(theta)
        x_new = 0.5 * (lo + hi)
        if den != 0.0:
            newton = x - gx / den
            if newton >= lo and newton <= hi:
                x_new = newton
        step = abs(x_new - x)
        x = x_new
        if step <= 1e-9:
            break
    return x


@numba.njit(cache=True, nogil=True)
def arc_sums(
    theta1: np.ndarray,
    stress_scale: np.ndarray,
    n: np.ndarray,
    ratio: np.ndarray,
    fac_a: np.ndarray,
    fac_b: np.ndarray,
    radius: float,
    cohesion: float,
    tan_phi: float,
    modulus: float,
    sqrt_rebound: float,
    phi: np.ndarray,
    jac: np.ndarray,
    full: bool,
) -> np.ndarray:
    """Sums over the arc per point: vertical, then (if ``full``) torque, gross, compaction,
    inclination integrands times the weights, shape (P, 5) (columns 1-4 zero otherwise)."""
    npt = theta1.size
    nodes = phi.size
    out = np.zeros((npt, 5))
    for p in range(npt):
        th1 = theta1[p]
        theta2 = -2.0 * math.asin(sqrt_rebound * math.sin(0.5 * th1))
        theta_m = min(max(ratio[p] * th1, 0.0), th1)
        d_m = th1 - theta_m
        d_end = th1 - theta2
        r_m = d_end - d_m
        s1 = math.sin(th1)
        c1 = math.cos(th1)
        d_rev = _reversal(th1, d_end, fac_a[p], c1, s1)
        if d_rev < 0.0:
            frac = 0.5
        elif d_rev < d_m:
            frac = d_rev / d_m
        else:
            frac = (d_end - d_rev) / (r_m if r_m > 0.0 else 1.0)
        frac = min(max(frac, 0.0), 1.0)
        scale = stress_scale[p]
        power = n[p]
        r_a = radius * fac_a[p]
        r_b = radius * fac_b[p]
        vert = 0.0
        torque = 0.0
        gross = 0.0
        comp = 0.0
        incl = 0.0
        for q in range(2):
            wf0 = frac * d_m
            wr0 = frac * r_m
            wf = wf0 if q == 0 else d_m - wf0
            wr = wr0 if q == 0 else r_m - wr0
            off_f = 0.0 if q == 0 else wf0
            off_r = 0.0 if q == 0 else wr0
            for k in range(nodes):
                # front node and its rear image share the normal stress
                delta_f = wf * phi[k] + off_f
                sf = math.sin(0.5 * delta_f)
                sf2 = sf * sf
                cf = math.sqrt(1.0 - sf2)
                depth = 2.0 * sf * (s1 * cf - c1 * sf)
                if depth < 0.0:
                    depth = 0.0
                sigma = depth**power * scale
                strength = cohesion + sigma * tan_phi
                for region in range(2):
                    if region == 0:
                        delta = delta_f
                        sh = sf
                        sh2 = sf2
                        ch = cf
                        weight = wf * jac[k]
                    else:
                        delta = d_end - (wr * phi[k] + off_r)
                        sh = math.sin(0.5 * delta)
                        sh2 = sh * sh
                        ch = math.sqrt(1.0 - sh2)
                        weight = wr * jac[k]
                    sin_d = 2.0 * sh * ch
                    cos_d = 1.0 - 2.0 * sh2
                    cos_t = c1 * cos_d + s1 * sin_d
                    sin_t = s1 * cos_d - c1 * sin_d
                    j = r_a * delta - r_b * s1 + r_b * sin_t
                    tau = -math.expm1(-abs(j) / modulus) * strength
                    if j < 0.0:
                        tau = -tau
                    elif j == 0.0:
                        tau = 0.0
                    vert += weight * (sigma * cos_t + tau * sin_t)
                    if full:
                        torque += weight * tau
                        if tau > 0.0:
                            gross += weight * tau
                            incl += weight * tau * (1.0 - cos_t)
                        else:
                            gross += weight * tau * cos_t
                        comp += weight * sigma * sin_t
        out[p, 0] = vert
        out[p, 1] = torque
        out[p, 2] = gross
        out[p, 3] = comp
        out[p, 4] = incl
    return out


# Branch-free polynomial forms of the pass's transcendentals (the libm calls were most of a
# node's cost). Both are accurate to a few units of the last place on their ranges
# (checked against math.sin and math.expm1 in tests/wheel/test_speed_kernels.py).
_SIN_C = tuple((-1.0) ** k / math.factorial(2 * k + 1) for k in range(10))
_EXPM1_C = tuple(1.0 / math.factorial(k) for k in range(1, 14))
_LN2_HI = 6.93147180369123816490e-01  # fdlibm's split of ln 2 (hi has trailing zeros)
_LN2_LO = 1.90821492927058770002e-10
_INV_LN2 = 1.0 / math.log(2.0)
_LOG_C = tuple(2.0 / (2 * k + 1) for k in range(12))


@numba.njit(inline="always")
def _sin_half(x: float) -> float:
    """sin(x) for 0 <= x <= pi / 2 by its Taylor series to x^19 (remainder < 3e-16)."""
    x2 = x * x
    c = _SIN_C
    p = c[9]
    p = p * x2 + c[8]
    p = p * x2 + c[7]
    p = p * x2 + c[6]
    p = p * x2 + c[5]
    p = p * x2 + c[4]
    p = p * x2 + c[3]
    p = p * x2 + c[2]
    p = p * x2 + c[1]
    return x + x * x2 * p


@numba.njit(inline="always")
def _pow2(k: int | np.integer) -> float:
    """2^k for integer -1022 <= k <= 1023, from its bits (no call, no table)."""
    return np.int64((np.int64(k) + 1023) << 52).view(np.float64)


@numba.njit(inline="always")
def _expm1_poly(r: float) -> float:
    """exp(r) - 1 for |r| <= ln 2 / 2 by its Taylor series to r^13 (remainder < 1e-17)."""
    c = _EXPM1_C
    p = c[12]
    p = p * r + c[11]
    p = p * r + c[10]
    p = p * r + c[9]
    p = p * r + c[8]
    p = p * r + c[7]
    p = p * r + c[6]
    p = p * r + c[5]
    p = p * r + c[4]
    p = p * r + c[3]
    p = p * r + c[2]
    p = p * r + c[1]
    return r + r * r * p


@numba.njit(inline="always")
def _expm1_neg(y: float) -> float:
    """exp(y) - 1 for y <= 0: y = -k ln 2 + r, |r| <= ln 2 / 2, then
    2^-k (exp(r) - 1) + (2^-k - 1); y < -40 is taken as -40 (exp(-40) = 4e-18 is below
    the last place of 1)."""
    y = max(y, -40.0)
    # k in 32 bits: AVX2 converts 32-bit integers to and from doubles in vector registers,
    # 64-bit ones only lane by lane (which took about a tenth of the node loop)
    k = np.int32(-y * _INV_LN2 + 0.5)
    k_d = np.float64(k)
    r = (y + k_d * _LN2_HI) + k_d * _LN2_LO
    scale = _pow2(-k)
    return scale * _expm1_poly(r) + (scale - 1.0)


@numba.njit(inline="always")
def _pow_pos(x: float, power: float) -> float:
    """x^power for 1e-300 <= x <= 2 and 0 < power <= 3, as exp(power ln x) from the bits of
    x: x = m 2^e with m in [sqrt(1/2), sqrt(2)), ln m = 2 atanh(f / (2 + f)), f = m - 1, by
    its series to the 23rd power (remainder < 1e-17), and exp by :func:`_expm1_poly`."""
    bits = np.float64(x).view(np.int64)
    e = np.int32(bits >> 52) - np.int32(1023)  # 32 bits: see _expm1_neg
    m = np.int64((bits & 0xFFFFFFFFFFFFF) | 0x3FF0000000000000).view(np.float64)  # [1, 2)
    big = m > 1.4142135623730951
    m = 0.5 * m if big else m
    e = e + np.int32(1) if big else e
    f = m - 1.0
    s = f / (2.0 + f)
    s2 = s * s
    c = _LOG_C
    p = c[11]
    p = p * s2 + c[10]
    p = p * s2 + c[9]
    p = p * s2 + c[8]
    p = p * s2 + c[7]
    p = p * s2 + c[6]
    p = p * s2 + c[5]
    p = p * s2 + c[4]
    p = p * s2 + c[3]
    p = p * s2 + c[2]
    p = p * s2 + c[1]
    p = p * s2 + c[0]
    # y = power ln x, e ln 2 kept in two parts (e ln2_hi is exact) until the reduction
    e_d = np.float64(e)
    y_hi = power * (e_d * _LN2_HI)
    y_lo = power * (e_d * _LN2_LO + s * p)
    y = y_hi + y_lo
    k = np.int32(np.floor(y * _INV_LN2 + 0.5))
    k_d = np.float64(k)
    r = (y_hi - k_d * _LN2_HI) + (y_lo - k_d * _LN2_LO)
    return _pow2(k) * (1.0 + _expm1_poly(r))


@numba.njit(inline="always", fastmath=True)
def _node(
    delta: float,
    ddelta: float,
    sh: float,
    sh2: float,
    ch: float,
    weight: float,
    dweight: float,
    sigma: float,
    dsigma: float,
    strength: float,
    dstrength: float,
    s1: float,
    c1: float,
    r_a: float,
    r_b: float,
    modulus: float,
) -> tuple[float, float, float, float, float, float, float, float, float, float]:
    """One node's terms of the five sums of :func:`_pass` and of their derivatives, without
    branches (selects): delta = theta_1 - theta and its half-angle sine ``sh`` (``sh2`` its
    square) and cosine ``ch``, all with their derivatives d/dtheta_1 (``d...``)."""
    sin_d = 2.0 * sh * ch
    cos_d = 1.0 - 2.0 * sh2
    cos_t = c1 * cos_d + s1 * sin_d
    sin_t = s1 * cos_d - c1 * sin_d
    dtheta = 1.0 - ddelta
    dcos_t = -sin_t * dtheta
    dsin_t = cos_t * dtheta
    j = r_a * delta - r_b * s1 + r_b * sin_t
    dj = r_a * ddelta - r_b * (c1 - cos_t * dtheta)
    em1 = _expm1_neg(-abs(j) / modulus)  # E - 1, E = exp(-|j| / K); 0 where j = 0
    sgn = 1.0 if j >= 0.0 else -1.0
    tau = -sgn * em1 * strength
    dtau = (1.0 + em1) * dj * strength / modulus - sgn * em1 * dstrength
    f = sigma * cos_t + tau * sin_t
    df = dsigma * cos_t + sigma * dcos_t + dtau * sin_t + tau * dsin_t
    # gross: forward shear whole, rearward shear its horizontal part; inclination: the
    # forward shear's tau (1 - cos theta)
    fwd = tau > 0.0
    gr = tau if fwd else tau * cos_t
    dgr = dtau if fwd else dtau * cos_t + tau * dcos_t
    inc = tau * (1.0 - cos_t) if fwd else 0.0
    dinc = dtau * (1.0 - cos_t) - tau * dcos_t if fwd else 0.0
    cp = sigma * sin_t
    dcp = dsigma * sin_t + sigma * dsin_t
    return (
        weight * f,
        weight * tau,
        weight * gr,
        weight * cp,
        weight * inc,
        dweight * f + weight * df,
        dweight * tau + weight * dtau,
        dweight * gr + weight * dgr,
        dweight * cp + weight * dcp,
        dweight * inc + weight * dinc,
    )


# fastmath: about 1.2x here (three alternating runs), results within 2e-12 of the strict
# build. Its no-NaN/no-infinity assumptions hold for valid inputs: every division is by a
# quantity kept > 0 (depth, d_m, r_m, K, 1 - lambda sin^2) or by g'(delta_rev) < 0 (the
# shear reversal is a downward crossing of a concave g), and there are no NaN tests here.
@numba.njit(cache=True, nogil=True, fastmath=True, error_model="numpy")
def _pass(
    th1: float,
    scale: float,
    power: float,
    ratio: float,
    fac_a: float,
    fac_b: float,
    radius: float,
    cohesion: float,
    tan_phi: float,
    modulus: float,
    sqrt_rebound: float,
    phi: np.ndarray,
    jac: np.ndarray,
    rule: np.ndarray,
    first: int,
    sums: np.ndarray,
) -> None:
    """One quadrature pass at entry angle ``th1``: ``sums[0:5]`` the five arc sums of
    :func:`arc_sums` and ``sums[5:10]`` their exact derivatives with respect to theta_1.

    The derivatives are those of the discrete quadrature formula itself (the integrand and
    the panel limits: theta_2, theta_m and the shear reversal all move with theta_1, the
    reversal by the implicit-function rule), so Newton's method on them converges
    quadratically to the root of the same discrete equations the numpy path solves.
    """
    # one library call: theta_1's sine and cosine from its half angle's (0 <= theta_1 <=
    # pi, so cos(theta_1 / 2) >= 0), the exit angle's arcsine only with rebound
    s_half = math.sin(0.5 * th1)
    s_half2 = s_half * s_half
    c_half = math.sqrt(1.0 - s_half2)
    s1 = 2.0 * s_half * c_half
    c1 = 1.0 - 2.0 * s_half2
    root = math.sqrt(1.0 - sqrt_rebound * sqrt_rebound * s_half2)
    theta2 = -2.0 * math.asin(sqrt_rebound * s_half) if sqrt_rebound > 0.0 else -0.0
    d_theta2 = -sqrt_rebound * c_half / root
    r_c = min(max(ratio, 0.0), 1.0)
    d_m = th1 - r_c * th1
    dd_m = 1.0 - r_c
    d_end = th1 - theta2
    dd_end = 1.0 - d_theta2
    r_m = d_end - d_m
    dr_m = dd_end - dd_m
    a = fac_a
    d_rev = _reversal(th1, d_end, a, c1, s1)
    frac = 0.5
    dfrac = 0.0
    if d_rev >= 0.0:
        cos_rev = math.cos(th1 - d_rev)
        dd_rev = -(cos_rev - c1) / (a - cos_rev)
        if d_rev < d_m:
            frac = d_rev / d_m
            dfrac = (dd_rev * d_m - d_rev * dd_m) / (d_m * d_m)
        elif r_m > 0.0:
            frac = (d_end - d_rev) / r_m
            dfrac = ((dd_end - dd_rev) * r_m - (d_end - d_rev) * dr_m) / (r_m * r_m)
        else:
            frac = d_end - d_rev
            dfrac = dd_end - dd_rev
        if frac <= 0.0 or frac >= 1.0:
            frac = min(max(frac, 0.0), 1.0)
            dfrac = 0.0
    r_a = radius * fac_a
    r_b = radius * fac_b
    # local accumulators (the sums array could alias phi and jac, which kept every += in
    # memory): the vertical, torque, gross, compaction, inclination sums, then their
    # derivatives
    a0 = a1 = a2 = a3 = a4 = a5 = a6 = a7 = a8 = a9 = 0.0
    wf0 = frac * d_m
    dwf0 = dfrac * d_m + frac * dd_m
    wr0 = frac * r_m
    dwr0 = dfrac * r_m + frac * dr_m
    # the node rule (:func:`node_tables`). Each region's first panel (q = 0) starts at the
    # entry (front) or the exit (rear), where the normal stress goes as delta^n and the
    # shear stress's boundary layer begins; the layer is about K / |dj/d delta| wide,
    # |dj/d delta| = R |a - b cos theta| at most its largest value at theta_1, theta_2 or
    # the lowest point, so a panel of width w spans rho = w / that many widths, and the
    # end panel takes the first set from ``first`` whose model error at rho is within the
    # tolerance. The second panels (q = 0.5 to 1 of the region, both ends smooth) take
    # the inner rule.
    cos_t2 = 1.0 - 2.0 * sqrt_rebound * sqrt_rebound * s_half * s_half
    slope = max(abs(fac_a - fac_b * c1), abs(fac_a - fac_b), abs(fac_a - fac_b * cos_t2))
    slope *= radius / modulus
    # rows of the tables (:func:`node_tables`): the end panels' sets 0..last_end, then the
    # inner panels' rule, then the full rule
    full = rule.shape[0] - 1
    inner = full - 1
    last_end = full - 2
    if d_rev >= 0.0:
        # the shear displacement reverses (light braking): tau's second derivative jumps
        # where j changes sign (a panel end here, which the full rule's smoothstep
        # resolves from both sides), and a second sign change (with rebound) lies inside
        # a panel, a weak singularity the model integrands do not cover: the full rule
        sel_end = full
        sel_inner = full
    else:
        sel_end = first
        rho = max(wf0, wr0) * slope
        while sel_end < last_end and not (rho <= rule[sel_end, 1]):
            sel_end += 1
        sel_inner = inner
    for q in range(2):
        if q == 0:
            wf, dwf, off_f, doff_f = wf0, dwf0, 0.0, 0.0
            wr, dwr, off_r, doff_r = wr0, dwr0, 0.0, 0.0
            sel = sel_end
        else:
            wf, dwf, off_f, doff_f = d_m - wf0, dd_m - dwf0, wf0, dwf0
            wr, dwr, off_r, doff_r = r_m - wr0, dr_m - dwr0, wr0, dwr0
            sel = sel_inner
        nodes = int(rule[sel, 0])
        phi_s = phi[sel]
        jac_s = jac[sel]
        for k in range(nodes):
            delta_f = wf * phi_s[k] + off_f
            ddelta_f = dwf * phi_s[k] + doff_f
            sf = _sin_half(0.5 * delta_f)
            sf2 = sf * sf
            cf = math.sqrt(1.0 - sf2)
            depth = 2.0 * sf * (s1 * cf - c1 * sf)
            # d/dtheta_1 of cos(theta_1 - delta) - cos(theta_1), written so that nothing
            # cancels near the entry: (s1 - sin theta) + sin(theta) delta'
            sin_tf = s1 * (1.0 - 2.0 * sf2) - c1 * 2.0 * sf * cf
            ddepth = 2.0 * sf * (c1 * cf + s1 * sf) + sin_tf * ddelta_f
            pos = depth > 0.0
            dpos = max(depth, 1e-300) if pos else 1.0  # _pow_pos needs a normal number
            sigma = _pow_pos(dpos, power) * scale if pos else 0.0
            dsigma = power * sigma * ddepth / dpos
            strength = cohesion + sigma * tan_phi
            dstrength = dsigma * tan_phi
            # the front node, then its rear image (same normal stress)
            t = _node(
                delta_f, ddelta_f, sf, sf2, cf, wf * jac_s[k], dwf * jac_s[k], sigma, dsigma,
                strength, dstrength, s1, c1, r_a, r_b, modulus,
            )  # fmt: skip
            a0 += t[0]
            a1 += t[1]
            a2 += t[2]
            a3 += t[3]
            a4 += t[4]
            a5 += t[5]
            a6 += t[6]
            a7 += t[7]
            a8 += t[8]
            a9 += t[9]
            delta = d_end - (wr * phi_s[k] + off_r)
            sh = _sin_half(0.5 * delta)
            sh2 = sh * sh
            t = _node(
                delta, dd_end - (dwr * phi_s[k] + doff_r), sh, sh2, math.sqrt(1.0 - sh2),
                wr * jac_s[k], dwr * jac_s[k], sigma, dsigma, strength, dstrength, s1, c1, r_a,
                r_b, modulus,
            )  # fmt: skip
            a0 += t[0]
            a1 += t[1]
            a2 += t[2]
            a3 += t[3]
            a4 += t[4]
            a5 += t[5]
            a6 += t[6]
            a7 += t[7]
            a8 += t[8]
            a9 += t[9]
    sums[0] = a0
    sums[1] = a1
    sums[2] = a2
    sums[3] = a3
    sums[4] = a4
    sums[5] = a5
    sums[6] = a6
    sums[7] = a7
    sums[8] = a8
    sums[9] = a9


# error_model="numpy": a division by zero (coordinates of the continuation closer than
# their product can hold, a degenerate derivative) gives inf or NaN, which the safeguards
# below catch, instead of raising
@numba.njit(cache=True, nogil=True, error_model="numpy")
def _solve_range(
    target: np.ndarray,
    u_guess: np.ndarray,
    stress_scale: np.ndarray,
    n: np.ndarray,
    ratio: np.ndarray,
    fac_a: np.ndarray,
    fac_b: np.ndarray,
    radius: float,
    cohesion: float,
    tan_phi: float,
    modulus: float,
    sqrt_rebound: float,
    phi: np.ndarray,
    jac: np.ndarray,
    rule: np.ndarray,
    first: np.ndarray,
    coord: np.ndarray,
    order: np.ndarray,
    ftol: float,
    start: int,
    stop: int,
    theta1: np.ndarray,
    out: np.ndarray,
    status: np.ndarray,
) -> None:
    """:func:`solve` on the points ``order[start:stop]``, into ``theta1``, ``out``, ``status``."""
    sums = np.zeros(10)
    # c = u / u_guess at the last three points solved (newest first) and their indices
    c_1 = c_2 = c_3 = 1.0
    p_1 = p_2 = p_3 = -1
    for idx in range(start, stop):
        p = order[idx]
        power = 1.0 / (n[p] + 0.5)
        tgt = target[p]
        c = c_1
        # continuation along the slip (the points before share this one's load and soil
        # constants) or along the load (they share its slip and constants)
        along_slip = 0
        along_load = 0
        for q in (p_1, p_2, p_3):
            if q < 0 or n[q] != n[p] or stress_scale[q] != stress_scale[p]:
                break
            if target[q] == tgt and along_load == 0:
                along_slip += 1
            elif coord[q] == coord[p] and along_slip == 0:
                along_load += 1
            else:
                break
        if along_slip > 0:
            x, x1, x2, x3 = coord[p], coord[p_1], coord[p_2], coord[p_3]
            alike = along_slip
        else:
            x, x1, x2, x3 = tgt, target[p_1], target[p_2], target[p_3]
            alike = along_load
        if alike == 3 and x1 != x2 and x2 != x3 and x1 != x3:
            # quadratic through the last three (Lagrange form)
            c = (
                c_1 * (x - x2) * (x - x3) / ((x1 - x2) * (x1 - x3))
                + c_2 * (x - x1) * (x - x3) / ((x2 - x1) * (x2 - x3))
                + c_3 * (x - x1) * (x - x2) / ((x3 - x1) * (x3 - x2))
            )
        elif alike >= 2 and x1 != x2:
            c = c_1 + (c_1 - c_2) / (x1 - x2) * (x - x1)
        if not (c > 0.0 and c < math.inf):  # also NaN
            c = c_1
        u = min(max(u_guess[p] * c, 1e-12), 1.0)
        lo = 0.0
        hi = 1.0
        hi_known = False
        passes = 0
        ok = False
        while passes < 60:
            s_half = math.sqrt(0.5 * u)
            th1 = 2.0 * math.asin(s_half)
            _pass(
                th1, stress_scale[p], n[p], ratio[p], fac_a[p], fac_b[p], radius, cohesion,
                tan_phi, modulus, sqrt_rebound, phi, jac, rule, first[p], sums,
            )  # fmt: skip
            passes += 1
            w = sums[0] / tgt
            if w > 0.0:
                w_pow = w**power
                g = w_pow - 1.0
                # dg/du, du/dtheta_1 = sin(theta_1) = 2 sqrt(u / 2) sqrt(1 - u / 2)
                dg = power * w_pow / w * (sums[5] / tgt) / (2.0 * s_half * math.sqrt(1.0 - 0.5 * u))
            else:
                g = -1.0 if w == 0.0 else -((-w) ** power) - 1.0
                dg = 0.0
            if g < 0.0:
                lo = u
            else:
                hi = u
                hi_known = True
            step = -g / dg if dg > 0.0 else math.nan
            u_new = u + step
            if abs(g) <= ftol and lo <= u_new <= hi:
                # last Newton step without another pass; sums moved to first order. The
                # angle's step from u's by theta(u) = arccos(1 - u) to second order:
                # d theta = du / sin - cos du^2 / (2 sin^3), sin = sin(theta_1) (the third
                # order term is below 1e-12 of the step where |g| <= ftol)
                d_u = u_new - u
                sin1 = 2.0 * s_half * math.sqrt(1.0 - 0.5 * u)
                dth = d_u / sin1 * (1.0 - 0.5 * (1.0 - u) * d_u / (sin1 * sin1))
                theta1[p] = u_new
                for i in range(5):
                    out[p, i] = sums[i] + sums[5 + i] * dth
                u = u_new
                ok = True
                break
            if not (u_new > lo and u_new < hi):  # also NaN
                if not hi_known:
                    if u >= 1.0:
                        break  # the axle-deep wheel carries less than the load
                    u_new = 1.0
                else:
                    u_new = 0.5 * (lo + hi)
            u = u_new
        if ok:
            status[p] = passes
            c_3, c_2, c_1 = c_2, c_1, (u / u_guess[p] if u_guess[p] > 0.0 else 1.0)
            p_3, p_2, p_1 = p_2, p_1, p
        else:
            status[p] = -1
            p_1 = p_2 = p_3 = -1


@numba.njit(cache=True, nogil=True)
def solve(
    target: np.ndarray,
    u_guess: np.ndarray,
    stress_scale: np.ndarray,
    n: np.ndarray,
    ratio: np.ndarray,
    fac_a: np.ndarray,
    fac_b: np.ndarray,
    radius: float,
    cohesion: float,
    tan_phi: float,
    modulus: float,
    sqrt_rebound: float,
    phi: np.ndarray,
    jac: np.ndarray,
    rule: np.ndarray,
    first: np.ndarray,
    coord: np.ndarray,
    order: np.ndarray,
    ftol: float,
    blocks: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertical equilibrium and the arc sums of every point, point by point.

    The unknown is u = 1 - cos(theta_1) in (0, 1), the residual
    g(u) = (W / target)^(1 / (n + 1/2)) - 1 of the numpy path, solved by Newton's method
    with the exact derivative (from :func:`_pass`), safeguarded by bisection inside the
    bracket [0, 1] it narrows. Points are visited in ``order``; each starts from its own
    Bekker guess ``u_guess`` times the ratio c = u / u_guess found at the points visited
    before (continuation: neighbouring operating points sink alike relative to Bekker's
    closed form): c extrapolated along the slip ``coord`` (where the points before share
    this one's load and soil constants) or along the load (where they share its slip), by
    the parabola through the last three such points or the line through two, else c of the
    point before. Once |g| <= ``ftol``, the last Newton step is taken without another pass and the
    arc sums are moved along with it by their derivatives (first order: the error is of the
    order of the step squared).

    Returns u, the sums (P, 5) as :func:`arc_sums` and a status per point: the number
    of passes (> 0), or -1 where the point is not solved here (the axle-deep wheel carries
    less than the load, a negative vertical force, no convergence in 60 passes): the caller
    takes those through the numpy path, which raises the right error.

    The points are cut into ``blocks`` runs of ``order`` (continuation restarts at each),
    one after the other here and on threads in :func:`solve_threads`.
    """
    npt = target.size
    theta1 = np.zeros(npt)  # u, in fact
    out = np.zeros((npt, 5))
    status = np.zeros(npt, dtype=np.int64)
    for blk in range(blocks):
        _solve_range(
            target, u_guess, stress_scale, n, ratio, fac_a, fac_b, radius, cohesion, tan_phi,
            modulus, sqrt_rebound, phi, jac, rule, first, coord, order, ftol,
            blk * npt // blocks,
            (blk + 1) * npt // blocks, theta1, out, status,
        )  # fmt: skip
    return theta1, out, status


#: (process id, workers, the pool) of :func:`solve_threads`, made at its first call with
#: blocks > 1 in a process.
_pool: tuple[int, int, Any] | None = None


def solve_threads(*args: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`solve` (same arguments) with its blocks on threads: the caller's and
    ``blocks - 1`` of a thread pool kept for the process, each running the compiled,
    GIL-free :func:`_solve_range` on its block.

    Not Numba's ``prange``: its default OpenMP layer's idle threads spin, which on a busy
    2-core machine cost as much CPU time as the work and made a call 2-3 times slower in
    wall time than one thread (docs/performance.md); these threads sleep while they wait,
    and no process-wide setting (``OMP_WAIT_POLICY``, the threading layer) is changed.
    """
    global _pool
    target, blocks = args[0], args[-1]
    npt = target.size
    theta1 = np.zeros(npt)  # u, in fact
    out = np.zeros((npt, 5))
    status = np.zeros(npt, dtype=np.int64)
    bounds = [(blk * npt // blocks, (blk + 1) * npt // blocks) for blk in range(blocks)]

    kernel: Any = _solve_range  # a Numba dispatcher: GIL released while it runs

    def run(bound: tuple[int, int]) -> None:
        kernel(*args[:-1], *bound, theta1, out, status)

    if blocks > 1:
        # a new pool in a forked child too: the parent's threads do not exist there
        if _pool is None or _pool[0] != os.getpid() or _pool[1] < blocks - 1:
            from concurrent.futures import ThreadPoolExecutor

            pool = ThreadPoolExecutor(blocks - 1, thread_name_prefix="wong_reece")
            _pool = (os.getpid(), blocks - 1, pool)
        futures = [_pool[2].submit(run, bound) for bound in bounds[1:]]
        run(bounds[0])
        for fut in futures:
            fut.result()
    else:
        run(bounds[0])
    return theta1, out, status


@numba.njit(cache=True, nogil=True)
def finish(
    u: np.ndarray,
    sums: np.ndarray,
    ratio: np.ndarray,
    slip: np.ndarray,
    radius: float,
    width: float,
    sqrt_rebound: float,
) -> np.ndarray:
    """The curve's arrays from the solved u = 1 - cos(theta_1) and arc sums, in one pass.

    The same operations, in the same order, as the numpy lines of ``wong_reece`` after the
    solve (``entry_angle``, ``_Arc.angles``, the forces from the sums, the contact length,
    the slip index), so the same numbers where numpy's arcsin and sin are the C library's,
    as ``math``'s are (x86-64 without AVX-512; within a unit of the last place otherwise);
    one pass over the points instead of about fifteen, one block of memory instead of
    fifteen arrays. Rows: entry angle, exit angle, maximum-stress angle
    [rad], sinkage, contact length [m], torque [N m], gross traction, compaction,
    shear inclination, motion resistance, net traction [N], slip index [m].
    """
    npt = u.size
    out = np.empty((12, npt))
    b_r = width * radius
    torque_scale = b_r * radius
    for p in range(npt):
        th1 = 2.0 * math.asin(math.sqrt(0.5 * u[p]))
        if sqrt_rebound > 0.0:
            th2 = -2.0 * math.asin(sqrt_rebound * math.sin(0.5 * th1))
            sin2 = math.sin(th2)
        else:
            th2 = -0.0 * abs(th1)
            sin2 = th2
        # np.minimum(np.maximum(., 0), theta_1) as numpy takes them: the second operand
        # where the two are equal (signed zeros), the first where it is NaN
        th_m = ratio[p] * th1
        if not (th_m > 0.0 or math.isnan(th_m)):
            th_m = 0.0
        if not (th_m < th1 or math.isnan(th_m)):
            th_m = th1
        compaction = b_r * sums[p, 3]
        inclination = b_r * sums[p, 4]
        gross = b_r * sums[p, 2]
        resistance = compaction + inclination
        out[0, p] = th1
        out[1, p] = th2
        out[2, p] = th_m
        out[3, p] = radius * u[p]
        out[4, p] = radius * (math.sin(th1) - sin2)
        out[5, p] = torque_scale * sums[p, 1]
        out[6, p] = gross
        out[7, p] = compaction
        out[8, p] = inclination
        out[9, p] = resistance
        out[10, p] = gross - resistance
        out[11, p] = radius * (1.0 - slip[p])
    return out


#: |g| at which the compiled solver takes its last Newton step without another pass: the
#: step's error is of order g^2; measured against FTOL = 1e-12, at most 2e-11 relative in
#: any force or the sinkage (LETE sand, and K / R = 0.002), 1e-5 would leave 2e-8.
FTOL = 1e-6

#: Passes per point of the last :func:`solve_all` call (for benchmarks), or None.
last_passes: np.ndarray | None = None


#: The node rule (:func:`node_tables`); False gives every panel the numpy path's rule
#: (``tests/wheel/test_speed_kernels.py`` compares with the numpy path so).
NODE_RULE = True

#: Node sets of the end panels (each region's panel at the entry or the exit): Gauss-
#: Legendre on [0, 1] mapped by x = t^4, which turns the delta^n end of the normal stress
#: into t^(4n + 3) and puts the nodes where the shear stress's boundary layer is, and
#: leaves the panel's other end (smooth) without the smoothstep's clustering.
END_SETS: tuple[int, ...] = (12, 16, 24)

#: Nodes of the inner panels (each region's second half, smooth at both ends): plain
#: Gauss-Legendre.
INNER_NODES = 8

#: Model error per panel (relative) a node set may leave to be chosen (:func:`node_tables`).
NODE_TOL = 1e-10

_tables: dict[tuple[float, ...], tuple[Any, ...]] = {}


def _power_rule(nodes: int, power: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre on [0, 1] mapped by x = t^power: nodes x and weights power t^(power-1) w
    (power 4: an end panel's rule; power 1: plain Gauss-Legendre, an inner panel's)."""
    from terramech._numerics import gauss_legendre_unit

    t, w = gauss_legendre_unit(nodes)
    t = np.asarray(t, dtype=float)
    return t**power, power * t ** (power - 1) * np.asarray(w, dtype=float)


def _layer_error(x: np.ndarray, w: np.ndarray, rho: np.ndarray, shift: float) -> np.ndarray:
    """Relative error of the rule (x, w) on 1 - exp(-rho (shift + x)) over x in [0, 1]
    (exact: 1 - e^(-rho shift) (1 - e^-rho) / rho), for each rho."""
    exact = 1.0 - np.exp(-rho * shift) * (-np.expm1(-rho)) / rho
    got = np.sum(w * -np.expm1(-rho[:, None] * (shift + x)), axis=1)
    return np.asarray(np.abs(got - exact) / exact)


def node_tables(phi: np.ndarray, jac: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, Any]:
    """The node sets of the compiled pass and the a-priori error estimate that picks one.

    Each region (front: theta_m..theta_1, rear: theta_2..theta_m) is cut in two panels
    (half way, or at the shear reversal). Rows of the tables, in this order:

    - the end panels' sets :data:`END_SETS` (:func:`_power_rule`, x = t^4): the panel at the
      entry (or the exit) holds the two features a rule must resolve, and the estimate is
      the rule's relative error on a model integrand of each, both with exact integrals:
      the shear stress's boundary layer, 1 - exp(-rho x) (rho: the panel's width over the
      layer's width K / |dj/d delta|, computed in :func:`_pass`), ``rule[i] = (nodes,
      rho_max)`` with rho_max the largest rho below which the error stays <=
      :data:`NODE_TOL` (a grid of 400 rho from 1e-3 to 1e3), the last set taking any rho;
      and the normal stress's end x^n (exact 1 / (n + 1)): ``pow_err(n)`` gives each
      set's error, and a point starts from the first set within the tolerance;
    - the inner panels' rule (:data:`INNER_NODES` plain Gauss-Legendre nodes): both ends
      smooth, the layer one panel width behind, 1 - exp(-rho (1 + x)); its error is below
      the tolerance for every rho (checked here: the table is refused otherwise);
    - the full rule ``phi``, ``jac`` given (the numpy path's smoothstep), for points whose
      shear displacement reverses (light braking).

    With :data:`NODE_RULE` False all three kinds are the full rule. Returns the node and
    weight tables (rows x most nodes, zero-padded), ``rule`` and ``pow_err``.
    """
    key = (NODE_RULE, *END_SETS, INNER_NODES, float(np.sum(phi)), float(np.sum(jac)))
    if key not in _tables:
        given = (np.asarray(phi, dtype=float), np.asarray(jac, dtype=float))
        if NODE_RULE:
            ends = [_power_rule(k, 4) for k in END_SETS]
            inner = _power_rule(INNER_NODES, 1)
        else:
            ends, inner = [given], given
        rules = [*ends, inner, given]
        width = max(x.size for x, _ in rules)
        tab_phi = np.zeros((len(rules), width))
        tab_jac = np.zeros((len(rules), width))
        rule = np.zeros((len(rules), 2))
        rho = np.geomspace(1e-3, 1e3, 400)
        for i, (x, w) in enumerate(rules):
            tab_phi[i, : x.size] = x
            tab_jac[i, : x.size] = w
            rule[i, 0] = x.size
        for i, (x, w) in enumerate(ends):
            bad = np.flatnonzero(_layer_error(x, w, rho, 0.0) > NODE_TOL)
            if not bad.size:
                rule[i, 1] = np.inf
            else:
                rule[i, 1] = rho[bad[0] - 1] if bad[0] > 0 else 0.0
        rule[len(ends) - 1, 1] = np.inf  # the last end set takes whatever is left
        rule[len(ends) :, 1] = np.inf
        if NODE_RULE and np.any(_layer_error(*inner, rho, 1.0) > NODE_TOL):
            raise ValueError(f"{INNER_NODES} inner nodes do not meet NODE_TOL {NODE_TOL:g}")

        def pow_err(n: float, rules: list = ends) -> np.ndarray:
            return np.array([abs(np.sum(w * x**n) * (n + 1.0) - 1.0) for x, w in rules])

        _tables[key] = (tab_phi, tab_jac, rule, pow_err)
    return _tables[key]


def _visit_order(target: np.ndarray, coord: np.ndarray) -> np.ndarray:
    """The order the solver visits the points in: along the finer of the two directions
    (continuation extrapolates along it), slip-fastest where there are more slips than
    loads, else load-fastest. A grid already in that order (a load column times a slip
    row, as ``traction_curve`` flattens it) is recognised in O(P) without the two sorts
    (they took about a third of a call's time on a 20 x 1000 grid)."""
    size = target.size
    if size > 1:
        d_t = np.diff(target)
        d_c = np.diff(coord)
        if np.all((d_t > 0.0) | ((d_t == 0.0) & (d_c > 0.0))):  # by load, then slip
            loads = 1 + np.count_nonzero(d_t)
            if size >= loads * loads:  # slips per load >= loads
                return np.arange(size)
        if np.all((d_c > 0.0) | ((d_c == 0.0) & (d_t > 0.0))):  # by slip, then load
            slips = 1 + np.count_nonzero(d_c)
            if size > slips * slips:  # loads per slip > slips
                return np.arange(size)
    if np.unique(coord).size >= np.unique(target).size:
        return np.lexsort((coord, target))
    return np.lexsort((target, coord))


def solve_all(
    target: np.ndarray,
    u_guess: np.ndarray,
    stress_scale: np.ndarray,
    n: np.ndarray,
    ratio: np.ndarray,
    fac_a: np.ndarray,
    fac_b: np.ndarray,
    radius: float,
    cohesion: float,
    tan_phi: float,
    modulus: float,
    sqrt_rebound: float,
    phi: np.ndarray,
    jac: np.ndarray,
    coord: np.ndarray,
    parallel: bool = False,
) -> tuple[np.ndarray, np.ndarray] | None:
    """u = 1 - cos(theta_1) and the arc sums of every point by :func:`solve` (or, with
    ``parallel``, :func:`solve_threads`, one block per thread), or None if any point
    is left to the numpy path (which then solves all of them and raises the right error)."""
    global last_passes
    f = np.ascontiguousarray
    target = f(target, dtype=float)
    coord = f(coord, dtype=float)
    order = _visit_order(target, coord)
    if parallel:
        # one block (one continuation run) per thread
        run, blocks = solve_threads, max(1, min(numba.get_num_threads(), target.size))
    else:
        run, blocks = solve, 1
    tab_phi, tab_jac, rule, pow_err = node_tables(phi, jac)
    n = f(n, dtype=float)
    # the first node set whose model error for the normal stress's end behaviour delta^n
    # (pow_err) is within the tolerance, per distinct exponent
    first = np.zeros(n.size, dtype=np.int64)
    # one exponent (no slip-dependent one): no sort
    for value in n[:1] if n.size and np.all(n == n[0]) else np.unique(n):
        ok = np.flatnonzero(pow_err(float(value)) <= NODE_TOL)
        first[n == value] = ok[0] if ok.size else rule.shape[0] - 3
    theta1, sums, status = run(
        target, f(u_guess, dtype=float), f(stress_scale, dtype=float),
        n, f(ratio, dtype=float), f(fac_a, dtype=float), f(fac_b, dtype=float),
        float(radius), float(cohesion), float(tan_phi), float(modulus), float(sqrt_rebound),
        tab_phi, tab_jac, rule, first, coord, order, FTOL, blocks,
    )  # fmt: skip
    last_passes = status
    if np.any(status <= 0):
        return None
    return theta1, sums
