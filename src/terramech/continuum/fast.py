"""The step of :class:`~terramech.continuum.ReferenceMPM` as NVIDIA Warp kernels (stage 3).

One source for the CPU and a CUDA GPU (``pip install warp-lang``; the package works without it:
Warp is imported only when a :class:`WarpMPM` is built). It covers both soil models of
:mod:`terramech.continuum.constitutive`, the linear Drucker-Prager and the modified
Drucker-Prager/Cap, in the rigid box and one :class:`~terramech.continuum.wheel.RigidWheel`
(grid-node contact in the grid kernel, the wheel's own update in Python).

The step is :mod:`terramech.continuum.mpm_reference`'s, in float64:

1. **P2G** (kernel ``p2g``): quadratic B-spline weights of the 3 x 3 nodes around a particle,
   mass ``w m`` and APIC momentum ``w (m v + (m C - dt V sigma 4/dx^2)(x_i - x_p))`` added into
   a grid. On the CPU the particles are cut into ``threads`` contiguous slabs, each launched from
   its own host thread (slab 0 from the calling thread, the others from a pool) into its own
   private grid (``wp.launch`` releases the GIL while the
   kernel runs, and one CPU launch runs on one core, so no two writers share a grid); on CUDA
   one launch covers every particle and the adds are atomic.
2. **Grid** (kernel ``grid``): the private grids are summed (the reduction) and cleared,
   ``v = p / m - dt g e_y``, the optional damping factor ``exp(-damping dt)``, then the box
   walls (``slip``: the component into a wall is zeroed; ``sticky``: every component on a wall
   node). The grid impulse of the walls is kept per node for :attr:`WarpMPM.wall_force`.
   Before the walls, with a wheel, the contact projection of
   :meth:`RigidWheel.contact <terramech.continuum.wheel.RigidWheel.contact>` per node (from
   a parameter array set each step: damping factor, centre, vertical velocity, ``V``,
   ``Omega``, radius, friction, and the regularised friction's law flag, entry angle,
   travelled angle, ``K_j`` and slip coefficients, all from
   :meth:`RigidWheel.kernel_parameters
   <terramech.continuum.wheel.RigidWheel.kernel_parameters>`, the same arithmetic as
   :func:`terramech.continuum.contact.interface_slip`); its per-node normal and tangential
   forces go to two node
   arrays, which :meth:`RigidWheel.advance <terramech.continuum.wheel.RigidWheel.advance>`
   sums and integrates in Python.
3. **G2P** (kernel ``g2p``): ``v_p = sum w v_i``, ``C_p = 4/dx^2 sum w v_i (x_i - x_p)^T``,
   ``x_p += dt v_p``, ``J <- det(I + dt C) J``, ``F_e* = (I + dt C) F_e``, then the return
   mapping of :func:`terramech.continuum.update_stress` written per particle: principal
   stretches and directions of ``b = F_e* F_e*^T`` in closed form (a 2 x 2 symmetric
   eigenproblem, in place of the reference's SVD: the same left singular vectors), the
   out-of-plane log strain ``ln fe_zz`` as the third principal value, and the closed-form
   Drucker-Prager return with moduli ``K/J``, ``mu/J``, the apex and the optional tension
   cut-off exactly as :mod:`terramech.continuum.constitutive` states them, or the
   Drucker-Prager/Cap return (below). The returned elastic gradient is
   ``U diag(exp(eps_new - eps)) U^T F_e*`` and the Cauchy stress ``U diag(sigma_1, sigma_2)
   U^T``; the surface each particle's return ended on is kept (:attr:`WarpMPM.surface`). On
   the CPU the particles are dealt to the host threads in chunks of 64, round-robin (not in
   the P2G slabs), so that the costly cap returns, which gather under a wheel, are shared;
   each particle's update is independent of the thread that makes it, so the split changes
   no result.

The three kernels are written once for this solver and :mod:`terramech.continuum.fast3d`'s
(``_stage_kernels``): the spatial dimension is a compile-time constant, what only one
dimension does (3D's symmetry-plane fold, side face and Jacobi eigensolver, 2D's closed form
and out-of-plane stretch) stands behind ``wp.static`` tests, and the node grids go in as 3D
arrays (2D: a last axis of 1), so that each dimension's kernel does its own arithmetic in
the order it did when each was written out (the recorded runs reproduce to the bit).

The cap return is ``constitutive._return_cap`` and ``_newton`` per particle, the same
arithmetic in the same order: the elastic test against the composite envelope at the old cap
position ``p_a(eps_v^p)`` (the hardening table interpolated as :func:`numpy.interp` does,
held below its first point and extrapolated along its last segment, from two Warp arrays),
then the candidate surface chosen from the trial state (``constitutive._first_candidate``),
a backward-Euler Newton in ``(p, q, dgamma K')`` with the hardening folded in (the analytic
Jacobian ``constitutive._cap_jacobian``, with the table segment's slope; a 3 x 3 solve with
partial pivoting, ``constitutive._solve3``; steps damped to half the scale, 8 halvings of
backtracking with the side conditions ``p >= p_a`` on the cap and the circle's upper half on
the transition; at most ``constitutive.CAP_NEWTON_ITERATIONS`` iterations), associated flow
on the cap and ABAQUS's ``Gs`` on the shear and transition surfaces; only where that end
state is not converged in its own region the other candidates in the order cap, transition,
shear, each starting from the last converged end state, else the apex. The model's constants
are the reference's own array (``constitutive._cap_coefficients``). A Newton whose iterate
stops changing ends (its remaining iterations would repeat; the reference drops such points
from its active set). So a plastic cap return runs one Newton of typically 4-6 iterations:
the cap kernel runs at about 0.8 of the linear model's throughput on the wheel bed of
``benchmarks/bench_continuum.py``'s part (c), against 0.09 when every candidate was tried
with a finite-difference Jacobian (``docs/continuum.md`` has the figures).

The particles, the time step and the initial (optionally geostatic) state come from a
:class:`~terramech.continuum.ReferenceMPM`, so the two start identically; the two then agree
to round-off (``tests/continuum/test_fast.py`` states the tolerance).

Throughput on the 2-core development machine (``benchmarks/bench_mpm_backends.py``, the same
kernels): about 4.6-4.8 million particle-updates per second from one host thread and 8.4-9.2
from two, against Taichi's 8.2-9.3 with private grids; ``docs/continuum.md`` has the figures.
"""

import importlib
import inspect
import math
import os
import sys
import threading
from concurrent.futures import ThreadPoolExecutor, wait
from functools import cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from terramech.continuum._mpm_core import ParticleSums, check_state_keys
from terramech.continuum.constitutive import (
    _HALVINGS,
    _NEWTON_TOL,
    APEX,
    CAP,
    CAP_NEWTON_ITERATIONS,
    ELASTIC,
    MAX_VOLUME_RATIO,
    SHEAR,
    TENSION,
    TRANSITION,
    DruckerPrager,
    DruckerPragerCap,
    _cap_coefficients,
)
from terramech.continuum.mpm_reference import ReferenceMPM
from terramech.errors import ParameterError, TerramechError

__all__ = ["WarpMPM", "warp_available"]

Array = NDArray[np.float64]

#: Particles per chunk of the G2P kernel's round-robin split among host threads [-].
_G2P_CHUNK = 64


def warp_available() -> bool:
    """Whether NVIDIA Warp (``warp-lang``) can be imported.

    Examples
    --------
    >>> isinstance(warp_available(), bool)
    True
    """
    try:
        importlib.import_module("warp")
    except ImportError:
        return False
    return True


def quiet_warp() -> None:
    """Keep Warp's start-up off the terminal (its greeting would corrupt CSV and JSON output).

    The greeting goes with the log level; the native library's notice that a machine has no
    CUDA driver is an unconditional ``fprintf`` to file descriptor 2, so the initialisation
    runs with that descriptor on the null device (an error there still raises).
    """
    try:
        warp = importlib.import_module("warp")
    except ImportError:
        return
    level = getattr(warp, "LOG_WARNING", None)
    if level is not None:
        warp.config.log_level = level
    sys.stderr.flush()  # (a second wp.init() in a process is a no-op)
    saved = os.dup(2)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 2)
            warp.init()
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def check_device(device: Any) -> str:
    """The Warp device ``device`` names, checked against this machine (``"cpu"`` always is).

    ``solver="auto"`` calls it before trying Warp, so that a device this machine lacks is an
    error rather than a quiet fall-back to the numpy reference on the CPU.

    Raises
    ------
    ParameterError
        ``device`` is not ``"cpu"``, ``"cuda"`` or ``"cuda:N"``, names a CUDA device this
        machine does not have, or needs Warp where it does not import.

    Examples
    --------
    >>> check_device("cpu")
    'cpu'
    """
    if str(device) == "cpu":
        return "cpu"
    if not warp_available():
        raise ParameterError(
            f"device {device!r} needs NVIDIA Warp (warp-lang), which does not import here; "
            "give device='cpu'"
        )
    wp = importlib.import_module("warp")
    wp.init()
    return _warp_device(wp, device)


def _warp_device(wp: Any, device: Any) -> str:
    """The Warp device ``device`` names, checked against this machine.

    A clear error for a device that does not exist here, instead of Warp's native CUDA errors
    at the first launch.

    Raises
    ------
    ParameterError
        ``device`` is not ``"cpu"``, ``"cuda"`` or ``"cuda:N"``, or names a CUDA device this
        machine does not have.
    """
    d = str(device)
    if d == "cpu":
        return d
    if d == "cuda" or (d.startswith("cuda:") and d[5:].isdigit()):
        n = int(wp.get_cuda_device_count())
        if (int(d[5:]) if ":" in d else 0) < n:
            return d
        found = f"{n} CUDA device(s)" if n else "no CUDA GPU or driver"
        raise ParameterError(
            f"device must be one this machine has: {d!r} was asked for and Warp finds "
            f"{found} here; give device='cpu'"
        )
    raise ParameterError(f"device must be 'cpu', 'cuda' or 'cuda:N', got {device!r}")


#: The kernels' arguments by name, by type (:func:`_kernel` reads it with the dimension d):
#: scalars, particle arrays, the private P2G grids (a slot a slab) and the node grids.
_ARGS = {
    "f8": "dx dt gravity lo hix hiy hiz K G tb tp d tcut cx cy pi scale",
    "i4": "start slot slots row0 sticky sym pad cut cap slabs n nb",
    "vec[]": "x v imp out",
    "mat[]": "C Fe Qb sigma",
    "f8[]": "J fzz szz mass vol0 eps_vp eps_qp hs hp cp par sums bins",
    "i4[]": "surf err wall",
    "slots f8": "gm",
    "slots vec": "gp",
    "grid vec": "gv gimp gfn gft",
    "grid f8": "gmass",
    "grid i4": "gkind",
}


def _kernel(wp: Any, func: Any, dim: int, module: str | None = None) -> Any:
    """Compile ``func`` as a Warp kernel of dimension ``dim`` (in the Warp module ``module``,
    by default ``func``'s), each argument typed by its name (:data:`_ARGS`; set here, not in
    the signature, so that type checkers never see Warp's call-expression annotations).
    The node grids are 3D arrays in either dimension (2D: a last axis of 1)."""
    f8, i4 = wp.float64, wp.int32
    vec, mat = (wp.vec2d, wp.mat22d) if dim == 2 else (wp.vec3d, wp.mat33d)
    grid, slots = wp.array3d, wp.array4d
    types = {"f8": f8, "i4": i4, "slots f8": slots(dtype=f8), "slots vec": slots(dtype=vec)}
    types |= {f"{k}[]": wp.array(dtype=t) for k, t in (("vec", vec), ("mat", mat))}
    types |= {f"{k}[]": wp.array(dtype=t) for k, t in (("f8", f8), ("i4", i4))}
    types |= {f"grid {k}": grid(dtype=t) for k, t in (("vec", vec), ("f8", f8), ("i4", i4))}
    of = {name: types[kind] for kind, names in _ARGS.items() for name in names.split()}
    func.__annotations__ = {a: of[a] for a in inspect.signature(func).parameters}
    return wp.kernel(func, module=module)


@cache
def _kernels() -> tuple[Any, dict[str, Any]]:
    """Import Warp and build the three 2D kernels (once per process).

    The returned dict also holds the ``wp.func`` s the kernels of both dimensions call
    (:func:`_stage_kernels`), among them the cap return under ``"cap_return"`` (``(p*, q*,
    eps_v^p, K', G', hs, hp, cp) -> (p, q, surface code)``) and the return of either soil
    model under ``"pq_return"``: one return for both.
    """
    wp = importlib.import_module("warp")
    wp.init()
    # forward only: nothing differentiates through the solver, and the cap return's Newton
    # loops would otherwise get adjoints too
    wp.set_module_options({"enable_backward": False}, module=__name__)
    f8 = wp.float64
    arr_f = wp.array(dtype=f8)

    def bspline(xs):  # pragma: no cover - runs inside Warp
        """Quadratic B-spline weights of the 3 nodes from the fractional position ``xs``."""
        return wp.vec3d(
            f8(0.5) * (f8(1.5) - xs) * (f8(1.5) - xs),
            f8(0.75) - (xs - f8(1.0)) * (xs - f8(1.0)),
            f8(0.5) * (xs - f8(0.5)) * (xs - f8(0.5)),
        )

    bspline.__annotations__ = {"xs": f8}
    bspline = wp.func(bspline)

    # ---------------------------------------------------------------- the cap return
    # constitutive._return_cap and _newton per particle, the same arithmetic in the same
    # order. cp holds the model's constants, constitutive._cap_coefficients:
    # 0 tan(beta), 1 d, 2 alpha, 3 R, 4 c_a, 5 1 - alpha/cos(beta), 6 sin(beta), 7 R d,
    # 8 1 + R tan(beta), 9 R^2, 10 c_a^2, 11 c_a/R, 12 tan(beta)^2, 13 the apex -d/tan(beta),
    # 14 R/c_a, 15 (R/c_a)^2
    vec3, vec4 = wp.vec3d, wp.vec4d

    def hardening(x, hs, hp):  # pragma: no cover - runs inside Warp
        """DruckerPragerCap.hardening: np.interp, extrapolated along the last segment."""
        n = hs.shape[0]
        out = hp[0]
        if x > hs[n - 1]:
            slope = (hp[n - 1] - hp[n - 2]) / (hs[n - 1] - hs[n - 2])
            out = hp[n - 1] + slope * (x - hs[n - 1])
        elif x == hs[n - 1]:
            out = hp[n - 1]
        elif x >= hs[0]:
            j = int(0)  # noqa: RUF046, UP018 (Warp: a variable, not a constant, in the loop)
            for k in range(1, n - 1):
                if hs[k] <= x:
                    j = k
            if hs[j] == x:
                out = hp[j]
            else:
                slope = (hp[j + 1] - hp[j]) / (hs[j + 1] - hs[j])
                out = slope * (x - hs[j]) + hp[j]
        return out

    def hardening_slope(x, hs, hp):  # pragma: no cover - runs inside Warp
        """DruckerPragerCap.hardening_slope: the segment's slope, 0 below the table."""
        n = hs.shape[0]
        out = f8(0.0)
        if x >= hs[0]:
            j = int(0)  # noqa: RUF046, UP018 (Warp: a variable, not a constant, in the loop)
            for k in range(1, n - 1):
                if hs[k] <= x:
                    j = k
            out = (hp[j + 1] - hp[j]) / (hs[j + 1] - hs[j])
        return out

    def div0(a, b):  # pragma: no cover - runs inside Warp
        """constitutive._div: a / b, 0 where b is 0."""
        out = f8(0.0)
        if b != f8(0.0):
            out = a / b
        return out

    def cap_pa(e, hs, hp, cp):  # pragma: no cover - runs inside Warp
        """DruckerPragerCap.cap_position."""
        return (hardening(e, hs, hp) - cp[7]) / cp[8]

    def resid(which, x, ptr, qtr, e0, K, ratio, hs, hp, cp):  # pragma: no cover
        """constitutive._cap_residual at x = (p, q, dgamma K') [Pa]; its 4th entry is p_a."""
        p = x[0]
        q = x[1]
        lam = x[2]
        tb = cp[0]
        pa = cap_pa(e0 + (ptr - p) / K, hs, hp, cp)
        base = cp[1] + pa * tb
        gp = f8(0.0)
        gq = f8(0.0)
        F = f8(0.0)
        if which == CAP:
            u = p - pa
            w = cp[3] * q / cp[4]
            g = wp.sqrt(u * u + w * w)
            gp = div0(u, g)
            gq = div0(cp[9] * q, cp[10] * g)
            F = g - cp[3] * base
        else:
            s = (pa - p) * tb
            v = q / cp[4]
            g = wp.sqrt(s * s + v * v)
            gp = div0(-(pa - p) * cp[12], g)
            gq = div0(q, cp[10] * g)
            if which == SHEAR:
                F = q - p * tb - cp[1]
            else:
                z = q - cp[5] * base
                F = wp.sqrt((p - pa) * (p - pa) + z * z) - cp[2] * base
        return vec4(p - ptr + lam * gp, q - qtr + ratio * lam * gq, F, pa)

    def jacobian(which, x, ptr, e0, K, ratio, hs, hp, cp):  # pragma: no cover
        """constitutive._cap_jacobian, plus 1e-300 on the diagonal (as the reference adds)."""
        p = x[0]
        q = x[1]
        lam = x[2]
        tb = cp[0]
        eps = e0 + (ptr - p) / K
        pa = cap_pa(eps, hs, hp, cp)
        a = hardening_slope(eps, hs, hp) / (K * cp[8])
        ap = f8(1.0) + a
        base = cp[1] + pa * tb
        gp = f8(0.0)
        gq = f8(0.0)
        gp_p = f8(0.0)
        gp_q = f8(0.0)
        gq_p = f8(0.0)
        gq_q = f8(0.0)
        F_p = f8(0.0)
        F_q = f8(0.0)
        if which == CAP:
            u = p - pa
            w = cp[3] * q / cp[4]
            g = wp.sqrt(u * u + w * w)
            g3 = g * g * g
            gp = div0(u, g)
            gq = div0(cp[9] * q, cp[10] * g)
            gp_p = div0(ap * w * w, g3)
            gp_q = div0(-u * w * cp[14], g3)
            gq_p = div0(-cp[14] * w * u * ap, g3)
            gq_q = div0(cp[15] * u * u, g3)
            F_p = div0(u * ap, g) + cp[3] * tb * a
            F_q = div0(w * cp[14], g)
        else:
            s = (pa - p) * tb
            v = q / cp[4]
            g = wp.sqrt(s * s + v * v)
            g3 = g * g * g
            gp = div0(-(pa - p) * cp[12], g)
            gq = div0(q, cp[10] * g)
            gp_p = div0(ap * cp[12] * v * v, g3)
            gp_q = div0(s * tb * v, cp[4] * g3)
            gq_p = div0(ap * tb * s * v, cp[4] * g3)
            gq_q = div0(s * s, cp[10] * g3)
            if which == SHEAR:
                F_p = -tb
                F_q = f8(1.0)
            else:
                u = p - pa
                z = q - cp[5] * base
                h = wp.sqrt(u * u + z * z)
                F_p = div0(u * ap + z * cp[5] * a * tb, h) + cp[2] * a * tb
                F_q = div0(z, h)
        return wp.mat33d(
            f8(1.0) + lam * gp_p + f8(1e-300), lam * gp_q, gp,
            ratio * lam * gq_p, f8(1.0) + ratio * lam * gq_q + f8(1e-300), ratio * gq,
            F_p, F_q, f8(0.0) + f8(1e-300),
        )  # fmt: skip

    def max3(r):  # pragma: no cover - runs inside Warp
        return wp.max(wp.max(wp.abs(r[0]), wp.abs(r[1])), wp.abs(r[2]))

    def solve3(A, b):  # pragma: no cover - runs inside Warp
        """constitutive._solve3: A x = b by Gaussian elimination with partial pivoting
        (LAPACK's dgesv order); the 4th entry is 0 where A is singular (then x = 0)."""
        a00 = A[0, 0]
        a01 = A[0, 1]
        a02 = A[0, 2]
        a10 = A[1, 0]
        a11 = A[1, 1]
        a12 = A[1, 2]
        a20 = A[2, 0]
        a21 = A[2, 1]
        a22 = A[2, 2]
        b0 = b[0]
        b1 = b[1]
        b2 = b[2]
        if wp.abs(a10) > wp.abs(a00) and wp.abs(a10) >= wp.abs(a20):
            t0 = a00
            t1 = a01
            t2 = a02
            tb_ = b0
            a00 = a10
            a01 = a11
            a02 = a12
            b0 = b1
            a10 = t0
            a11 = t1
            a12 = t2
            b1 = tb_
        elif wp.abs(a20) > wp.abs(a00):
            t0 = a00
            t1 = a01
            t2 = a02
            tb_ = b0
            a00 = a20
            a01 = a21
            a02 = a22
            b0 = b2
            a20 = t0
            a21 = t1
            a22 = t2
            b2 = tb_
        out = vec4(f8(0.0), f8(0.0), f8(0.0), f8(0.0))
        if a00 != f8(0.0):
            r = f8(1.0) / a00
            l1 = a10 * r
            l2 = a20 * r
            a11 = a11 - l1 * a01
            a12 = a12 - l1 * a02
            b1 = b1 - l1 * b0
            a21 = a21 - l2 * a01
            a22 = a22 - l2 * a02
            b2 = b2 - l2 * b0
            if wp.abs(a21) > wp.abs(a11):
                t1 = a11
                t2 = a12
                tb_ = b1
                a11 = a21
                a12 = a22
                b1 = b2
                a21 = t1
                a22 = t2
                b2 = tb_
            if a11 != f8(0.0):
                l3 = a21 * (f8(1.0) / a11)
                a22 = a22 - l3 * a12
                b2 = b2 - l3 * b1
                if a22 != f8(0.0):
                    x2 = b2 / a22
                    b1 = b1 - x2 * a12
                    b0 = b0 - x2 * a02
                    x1 = b1 / a11
                    b0 = b0 - x1 * a01
                    x0 = b0 / a00
                    out = vec4(x0, x1, x2, f8(1.0))
        return out

    def newton(which, ptr, qtr, e0, K, G, hb0, x0, hs, hp, cp):  # pragma: no cover
        """constitutive._newton for one point: (p, q, dgamma K', ok)."""
        scale = wp.max(wp.max(wp.max(wp.abs(ptr), qtr), hb0), f8(1.0))
        ratio = f8(3.0) * G / K
        x = x0
        r = resid(which, x, ptr, qtr, e0, K, ratio, hs, hp, cp)
        ok = bool(False)  # noqa: UP018 (Warp: a variable, not a constant, in the loop)
        for _it in range(CAP_NEWTON_ITERATIONS):
            norm0 = max3(r)
            ok = norm0 / scale < f8(_NEWTON_TOL)
            if ok:
                break
            A = jacobian(which, x, ptr, e0, K, ratio, hs, hp, cp)
            sol = solve3(A, vec3(-r[0], -r[1], -r[2]))
            d0 = sol[0]
            d1 = sol[1]
            d2 = sol[2]
            big = wp.max(wp.max(wp.abs(d0), wp.abs(d1)), wp.abs(d2)) / scale
            fac = wp.min(f8(1.0), f8(0.5) / wp.max(big, f8(1e-300)))
            d0 = d0 * fac
            d1 = d1 * fac
            d2 = d2 * fac
            upper = True  # the transition's iterate on the circle's upper half
            if which == TRANSITION:
                pa0 = cap_pa(e0 + (ptr - x[0]) / K, hs, hp, cp)
                upper = x[1] - cp[5] * (cp[1] + pa0 * cp[0]) >= f8(0.0)
            t = f8(1.0)  # (an f8 call: a variable, not a constant)
            xn = x
            rn = r
            for b in range(_HALVINGS):
                xn = vec3(x[0] + t * d0, wp.max(x[1] + t * d1, f8(0.0)), x[2] + t * d2)
                good = True
                if which != SHEAR:  # the side condition first (cheaper than resid)
                    pa = cap_pa(e0 + (ptr - xn[0]) / K, hs, hp, cp)
                    if which == CAP:
                        good = xn[0] >= pa
                    else:
                        good = xn[1] - cp[5] * (cp[1] + pa * cp[0]) >= f8(0.0) or not upper
                if good or b == _HALVINGS - 1:  # (the last try's residual is the next's)
                    rn = resid(which, xn, ptr, qtr, e0, K, ratio, hs, hp, cp)
                    good = good and max3(rn) < norm0
                if good:
                    break
                t = f8(0.5) * t
            if xn[0] == x[0] and xn[1] == x[1] and xn[2] == x[2]:
                break  # a fixed point: the remaining iterations would repeat this one
            x = xn
            r = rn
        okf = f8(0.0)
        if ok and x[2] >= f8(-1e-12) * scale:
            okf = f8(1.0)
        return vec4(x[0], x[1], x[2], okf)

    def in_region(which, p, q, e, hs, hp, cp):  # pragma: no cover - runs inside Warp
        """constitutive._in_region."""
        pa = cap_pa(e, hs, hp, cp)
        p_tan = pa - cp[2] * (cp[1] + pa * cp[0]) * cp[6]
        tol = f8(1e-9) * wp.max(wp.abs(pa), f8(1.0))
        out = False
        if which == CAP:
            out = p >= pa - tol
        elif which == TRANSITION:
            upper = q - cp[5] * (cp[1] + pa * cp[0]) >= -tol
            out = p >= p_tan - tol and p <= pa + tol and upper
        else:
            out = p <= p_tan + tol and q > f8(0.0)
        return out

    def first_candidate(ptr, qtr, pa0, ratio, cp):  # pragma: no cover - runs inside Warp
        """constitutive._first_candidate."""
        tb = cp[0]
        base = cp[1] + pa0 * tb
        pt = pa0 - cp[2] * base * cp[6]
        qt = pt * tb + cp[1]
        s = (pa0 - pt) * tb
        v = qt / cp[4]
        g = wp.sqrt(s * s + v * v)
        n_p = div0(-(pa0 - pt) * cp[12], g)
        n_q = ratio * div0(qt, cp[10] * g)
        cross = (ptr - pt) * n_q - (qtr - qt) * n_p
        out = int(TRANSITION)
        if ptr >= pa0:
            out = int(CAP)
        elif cross < f8(0.0):
            out = int(SHEAR)
        return out

    def cap_return(ptr, qtr, e0, K, G, hs, hp, cp):  # pragma: no cover - runs inside Warp
        """constitutive._return_cap for one point: (p, q, surface code)."""
        tb = cp[0]
        d = cp[1]
        al = cp[2]
        R = cp[3]
        sinb = cp[6]
        hb0 = hardening(e0, hs, hp)
        pa0 = (hb0 - cp[7]) / cp[8]
        base = d + pa0 * tb
        p_tan = pa0 - al * base * sinb
        env = f8(0.0)
        if ptr <= p_tan:
            env = ptr * tb + d
        elif ptr <= pa0:
            env = cp[5] * base + wp.sqrt(
                wp.max((al * base) * (al * base) - (ptr - pa0) * (ptr - pa0), f8(0.0))
            )
        else:
            env = cp[11] * wp.sqrt(
                wp.max((R * base) * (R * base) - (ptr - pa0) * (ptr - pa0), f8(0.0))
            )
        outside = ptr < cp[13] or ptr > pa0 + R * base
        tol = f8(1e-9) * wp.max(hb0, wp.abs(ptr))
        out = vec3(ptr, qtr, f8(ELASTIC))
        if outside or qtr > env + tol:
            # the trial state's candidate first, then the others in the order cap,
            # transition, shear; a converged end state outside its region starts the next
            out = vec3(cp[13], f8(0.0), f8(APEX))
            first = first_candidate(ptr, qtr, pa0, f8(3.0) * G / K, cp)
            guess = vec3(ptr, qtr, f8(0.0))
            which = int(first)
            for stage in range(4):
                if stage == 1:
                    which = int(CAP)
                elif stage == 2:
                    which = int(TRANSITION)
                elif stage == 3:
                    which = int(SHEAR)
                if stage == 0 or which != first:
                    res = newton(which, ptr, qtr, e0, K, G, hb0, guess, hs, hp, cp)
                    if res[3] != f8(0.0):
                        guess = vec3(res[0], res[1], res[2])
                        if in_region(which, res[0], res[1], e0 + (ptr - res[0]) / K, hs, hp, cp):
                            out = vec3(res[0], res[1], f8(which))
                            break
        return out

    hardening.__annotations__ = {"x": f8, "hs": arr_f, "hp": arr_f}
    hardening = wp.func(hardening)
    hardening_slope.__annotations__ = {"x": f8, "hs": arr_f, "hp": arr_f}
    hardening_slope = wp.func(hardening_slope)
    div0.__annotations__ = {"a": f8, "b": f8}
    div0 = wp.func(div0)
    cap_pa.__annotations__ = {"e": f8, "hs": arr_f, "hp": arr_f, "cp": arr_f}
    cap_pa = wp.func(cap_pa)
    resid.__annotations__ = {
        "which": wp.int32, "x": vec3, "ptr": f8, "qtr": f8, "e0": f8, "K": f8, "ratio": f8,
        "hs": arr_f, "hp": arr_f, "cp": arr_f,
    }  # fmt: skip
    resid = wp.func(resid)
    jacobian.__annotations__ = {
        "which": wp.int32, "x": vec3, "ptr": f8, "e0": f8, "K": f8, "ratio": f8,
        "hs": arr_f, "hp": arr_f, "cp": arr_f,
    }  # fmt: skip
    jacobian = wp.func(jacobian)
    max3.__annotations__ = {"r": vec4}
    max3 = wp.func(max3)
    solve3.__annotations__ = {"A": wp.mat33d, "b": vec3}
    solve3 = wp.func(solve3)
    newton.__annotations__ = {
        "which": wp.int32, "ptr": f8, "qtr": f8, "e0": f8, "K": f8, "G": f8, "hb0": f8,
        "x0": vec3, "hs": arr_f, "hp": arr_f, "cp": arr_f,
    }  # fmt: skip
    newton = wp.func(newton)
    in_region.__annotations__ = {
        "which": wp.int32, "p": f8, "q": f8, "e": f8, "hs": arr_f, "hp": arr_f, "cp": arr_f,
    }  # fmt: skip
    in_region = wp.func(in_region)
    first_candidate.__annotations__ = {
        "ptr": f8, "qtr": f8, "pa0": f8, "ratio": f8, "cp": arr_f,
    }  # fmt: skip
    first_candidate = wp.func(first_candidate)
    cap_return.__annotations__ = {
        "ptr": f8, "qtr": f8, "e0": f8, "K": f8, "G": f8, "hs": arr_f, "hp": arr_f, "cp": arr_f,
    }  # fmt: skip
    cap_return = wp.func(cap_return)

    def pq_return(ptr, qtr, e0, K, G, tb, tp, d, cut, tcut, cap, hs, hp, cp):  # pragma: no cover
        """The return in (p, q) of either soil model: (p, q, surface code).

        ``cap == 0``: the linear Drucker-Prager cone (``tb``, ``tp`` the tangents of beta and
        psi, ``d`` the cohesion term, apex and an optional tension cut-off ``tcut``);
        otherwise :func:`cap_return`. Moduli ``K``, ``G`` as the kernel passes them.
        """
        out = vec3(ptr, qtr, f8(ELASTIC))
        if cap != 0:
            out = cap_return(ptr, qtr, e0, K, G, hs, hp, cp)
        else:
            pn = ptr
            qn = qtr
            code = int(ELASTIC)
            f = qtr - ptr * tb - d
            if f > f8(0.0):
                code = int(SHEAR)
                dg = f / (f8(3.0) * G + K * tb * tp)
                qn = qtr - f8(3.0) * G * dg
                pn = ptr + K * tp * dg
                if qn < f8(0.0):
                    pn = -d / tb
                    qn = f8(0.0)
                    code = int(APEX)
            if cut != 0 and pn < -tcut:
                pn = -tcut
                qn = wp.min(qn, -tcut * tb + d)
                code = int(TENSION)
            out = vec3(pn, qn, f8(code))
        return out

    pq_return.__annotations__ = {
        "ptr": f8, "qtr": f8, "e0": f8, "K": f8, "G": f8, "tb": f8, "tp": f8, "d": f8,
        "cut": wp.int32, "tcut": f8, "cap": wp.int32, "hs": arr_f, "hp": arr_f, "cp": arr_f,
    }  # fmt: skip
    pq_return = wp.func(pq_return)

    def principal_return(
        e, evp, K, G, Jn, Jt, tb, tp, d, cut, tcut, cap, hs, hp, cp
    ):  # pragma: no cover
        """The return on the trial principal logarithmic strains ``e`` (2D and 3D G2P).

        Moduli ``K / J``, ``G / J`` (Cauchy stress); returns the new principal strains, the
        principal stresses [Pa], the new ``eps_v^p``, the ``eps_q^p`` increment and the code.
        """
        Kj = K / Jn
        Gj = G / Jn
        e1 = e[0]
        e2 = e[1]
        e3 = e[2]
        ev = e1 + e2 + e3
        d1 = e1 - ev / f8(3.0)
        d2 = e2 - ev / f8(3.0)
        d3 = e3 - ev / f8(3.0)
        ptr = -Kj * ev
        qtr = wp.sqrt(f8(6.0)) * Gj * wp.sqrt(d1 * d1 + d2 * d2 + d3 * d3)
        res = pq_return(ptr, qtr, evp, Kj, Gj, tb, tp, d, cut, tcut, cap, hs, hp, cp)
        pn = res[0]
        qn = res[1]
        code = int(res[2])
        n1 = e1
        n2 = e2
        n3 = e3
        s1 = -ptr + f8(2.0) * Gj * d1
        s2 = -ptr + f8(2.0) * Gj * d2
        s3 = -ptr + f8(2.0) * Gj * d3
        if code != int(ELASTIC):
            scale = f8(0.0)
            if qtr > f8(0.0):
                scale = qn / qtr
            n1 = d1 * scale - pn / Kj / f8(3.0)
            n2 = d2 * scale - pn / Kj / f8(3.0)
            n3 = d3 * scale - pn / Kj / f8(3.0)
            s1 = -pn + f8(2.0) * Gj * d1 * scale
            s2 = -pn + f8(2.0) * Gj * d2 * scale
            s3 = -pn + f8(2.0) * Gj * d3 * scale
            evp = evp + (ptr - pn) / Kj
        if Jt > Jn:  # the opening cut off is no dilation of the point's own
            evp = evp + wp.log(Jt / Jn)
        dq = (qtr - qn) / (f8(3.0) * Gj)
        return vec3(n1, n2, n3), vec3(s1, s2, s3), evp, dq, code

    principal_return.__annotations__ = {
        "e": vec3, "evp": f8, "K": f8, "G": f8, "Jn": f8, "Jt": f8, "tb": f8, "tp": f8,
        "d": f8, "cut": wp.int32, "tcut": f8, "cap": wp.int32, "hs": arr_f, "hp": arr_f,
        "cp": arr_f,
    }  # fmt: skip
    principal_return = wp.func(principal_return)

    def rim_friction(par, rx, ry):  # pragma: no cover - runs inside Warp
        """``mu (1 - exp(-|j| / K_j))`` at a rim node ``(rx, ry)`` from the wheel's centre,
        ``j`` the interface slip (:func:`terramech.continuum.contact.interface_slip`; ``par``
        as the grid kernels', :meth:`RigidWheel.kernel_parameters`)."""
        th = wp.atan2(rx, -ry)
        te = wp.min(wp.max(par[10], th), th + par[11])
        ds = wp.sin(te) - wp.sin(th)
        jd = par[7] * (par[13] * (te - th) - par[14] * ds)
        return par[8] * (f8(1.0) - wp.exp(-wp.abs(jd) / par[12]))

    rim_friction.__annotations__ = {"par": arr_f, "rx": f8, "ry": f8}
    rim_friction = wp.func(rim_friction)

    # wp.funcs, not kernels (fast3d's kernels call them)
    kernels = {"cap_return": cap_return, "pq_return": pq_return, "bspline": bspline}
    kernels |= {"principal_return": principal_return, "rim_friction": rim_friction}
    kernels |= _stage_kernels(wp, 2, kernels, __name__)
    return wp, kernels


def _stage_kernels(wp: Any, dim: int, funcs: dict[str, Any], module: str) -> dict[str, Any]:
    """The step's kernels for the spatial dimension ``dim`` (2 or 3), compiled into the Warp
    module ``module``: one source for both dimensions, ``dim`` a compile-time constant
    (``wp.static``), so that each dimension's kernel does the arithmetic of its own in the
    same order as if it were written out for it. ``funcs``: the ``wp.func`` s they call."""
    f8 = wp.float64
    vec, mat = (wp.vec2d, wp.mat22d) if dim == 2 else (wp.vec3d, wp.mat33d)
    wmat = wp.types.matrix(shape=(dim, 3), dtype=f8)
    bspline, rim_friction = funcs["bspline"], funcs["rim_friction"]
    principal_return = funcs["principal_return"]
    sym_eig: Any = funcs.get("sym_eig")  # 3D's eigensolver (fast3d), called behind wp.static

    def cell(xs):  # pragma: no cover - runs inside Warp
        """The base node of the 3^d-node stencil around ``xs`` [dx] (3D indices, 2D: k 0),
        the position from it [dx] and the B-spline weights (row a: along axis a)."""
        b = wp.vec3i(0)
        fx = vec(xs)
        W = wmat()
        for a in range(dim):
            b[a] = int(wp.floor(xs[a] - f8(0.5)))
            fx[a] = xs[a] - f8(b[a])
            W[a] = bspline(fx[a])
        return b, fx, W

    def weight(W, fx, o, dx):  # pragma: no cover - runs inside Warp
        """The weight of the stencil's node ``o`` and its offset from the particle [m]."""
        w = W[0, o[0]] * W[1, o[1]]
        if wp.static(dim == 3):
            w = w * W[2, o[2]]
        dpos = vec(f8(0.0))
        for a in range(dim):
            dpos[a] = (f8(o[a]) - fx[a]) * dx
        return w, dpos

    cell.__annotations__ = {"xs": vec}
    cell = wp.func(cell)
    weight.__annotations__ = {"W": wmat, "fx": vec, "o": wp.vec3i, "dx": f8}
    weight = wp.func(weight)

    def p2g(x, v, C, sigma, J, mass, vol0, dx, dt, start, slot, gm, gp, err):  # pragma: no cover
        p = wp.tid() + start
        inv = f8(1.0) / dx
        xs = x[p] * inv
        b, fx, W = cell(xs)
        off = False
        for a in range(dim):
            off = off or b[a] < 0 or b[a] + 2 >= gm.shape[a + 1]
        if off:
            err[0] = 1  # off the grid (or not finite): the solver's step raises
            return
        m = mass[p]
        affine = (-dt * f8(4.0) * inv * inv * vol0[p] * J[p]) * sigma[p] + m * C[p]
        mv = m * v[p]
        for i in range(3):
            for j in range(3):
                for k in range(wp.static(3 ** (dim - 2))):
                    o = wp.vec3i(i, j, k)
                    w, dpos = weight(W, fx, o, dx)
                    n = b + o
                    wp.atomic_add(gm, slot, n[0], n[1], n[2], w * m)
                    wp.atomic_add(gp, slot, n[0], n[1], n[2], w * (mv + affine * dpos))

    def grid(
        gm,
        gp,
        slots,
        row0,
        dx,
        dt,
        gravity,
        par,
        sticky,
        sym,
        pad,
        lo,
        hix,
        hiy,
        hiz,
        gv,
        gimp,
        gmass,
        gfn,
        gft,
        gkind,
    ):  # pragma: no cover
        r, j, k = wp.tid()
        i = r + row0
        if sym != 0 and k < pad:
            return  # a ghost: folded into, and written by, its mirror node's thread
        m = f8(0.0)
        mom = vec(f8(0.0))
        for s in range(slots):
            m += gm[s, i, j, k]
            mom += gp[s, i, j, k]
            gm[s, i, j, k] = f8(0.0)
            gp[s, i, j, k] = vec(f8(0.0))
        wgt = f8(1.0)
        mirror = wp.int32(-1)
        # 3D: the fold about the symmetry plane (a node k dx above it adds its mirror ghost);
        # a wp.static test on its own (in an 'and' the 2D kernel would compile the body)
        if wp.static(dim == 3):  # noqa: SIM102
            if sym != 0:
                if k == pad:
                    m = f8(2.0) * m
                    mom = vec(f8(2.0) * mom[0], f8(2.0) * mom[1], f8(0.0))
                    wgt = f8(0.5)
                elif k <= 2 * pad:
                    mirror = 2 * pad - k
                    mg = f8(0.0)
                    mo = vec(f8(0.0))
                    for s in range(slots):
                        mg += gm[s, i, j, mirror]
                        mo += gp[s, i, j, mirror]
                        gm[s, i, j, mirror] = f8(0.0)
                        gp[s, i, j, mirror] = vec(f8(0.0))
                    m = m + mg
                    mom = mom + vec(mo[0], mo[1], -mo[2])
        vel = vec(f8(0.0))
        if m > f8(0.0):
            vel = mom / m
            vel[1] = vel[1] - dt * gravity
        vel = vel * par[0]  # the damping factor exp(-damping dt), or 1
        pos = wp.vec3d(f8(i) * dx, f8(j) * dx, f8(k) * dx)
        # rigid wheel (par: 1, active, cx, cy, vy, V, Omega, R, mu, law, entry angle,
        # travelled angle, K_j, A, B; RigidWheel.kernel_parameters; 3D: 15, the face's z):
        # grid-node contact with Coulomb or regularised friction (terramech.continuum.contact)
        fn = vec(f8(0.0))
        ft = vec(f8(0.0))
        kind = wp.int32(0)
        if par[1] != f8(0.0) and m > f8(0.0):
            rx = pos[0] - par[2]
            ry = pos[1] - par[3]
            dist = wp.sqrt(rx * rx + ry * ry)
            drim = par[7] - dist
            inside = drim > f8(0.0)
            face = False  # 3D: the side face, by the nearer surface
            if wp.static(dim == 3):
                dface = par[15] - pos[2]
                inside = inside and dface > f8(-0.5) * dx
                face = dface < drim
            if inside and (face or dist > f8(0.0)):
                n = vec(f8(0.0))
                n[0] = rx / dist
                n[1] = ry / dist
                if wp.static(dim == 3):  # noqa: SIM102
                    if face:
                        n = vec(f8(0.0), f8(0.0), f8(1.0))
                vw = vec(f8(0.0))
                vw[0] = par[5] + par[6] * ry
                vw[1] = par[4] - par[6] * rx
                vr = vel - vw
                vn = wp.dot(vr, n)
                if vn < f8(0.0):
                    vt = vr - vn * n
                    vtn = f8(0.0)
                    if wp.static(dim == 3):
                        vtn = wp.sqrt(wp.dot(vt, vt))
                    else:
                        vtn = wp.sqrt(vt[0] * vt[0] + vt[1] * vt[1])
                    keep = f8(0.0)
                    if vtn > f8(0.0):
                        mu = par[8]
                        if par[9] != f8(0.0) and not face:  # the rim's regularised law
                            mu = rim_friction(par, rx, ry)
                        keep = wp.max(f8(0.0), f8(1.0) - mu * -vn / vtn)
                    vt_new = vt * keep
                    vel = vw + vt_new
                    mw = m * wgt
                    fn = (mw * vn / dt) * n
                    ft = -(mw / dt) * (vt_new - vt)
                    kind = 1
                    if face:
                        kind = 2
        gfn[i, j, k] = fn
        gft[i, j, k] = ft
        gkind[i, j, k] = kind
        # the walls (slip: the component into a wall zeroed; sticky: every component on one)
        before = vel
        eps = f8(1e-9) * dx
        hi = wp.vec3d(hix, hiy, hiz)
        wall = False
        for a in range(dim):
            low = pos[a] <= lo + eps and (a < 2 or sym == 0)  # (no wall on the plane)
            high = pos[a] >= hi[a] - eps
            wall = wall or low or high
            if sticky == 0:
                if low and vel[a] < f8(0.0):
                    vel[a] = f8(0.0)
                if high and vel[a] > f8(0.0):
                    vel[a] = f8(0.0)
        if sticky != 0 and wall:
            vel = vec(f8(0.0))
        gimp[i, j, k] = (m * wgt) * (vel - before)
        gmass[i, j, k] = m * wgt
        if wp.static(dim == 3):
            if sym != 0 and k == pad:
                vel[2] = f8(0.0)  # the plane: normal velocity zero
            if mirror >= 0:
                gv[i, j, mirror] = vec(vel[0], vel[1], -vel[2])
        gv[i, j, k] = vel

    def g2p(
        gv,
        dx,
        dt,
        K,
        G,
        tb,
        tp,
        d,
        cut,
        tcut,
        start,
        x,
        v,
        C,
        Fe,
        Qb,
        J,
        fzz,
        sigma,
        szz,
        eps_vp,
        eps_qp,
        surf,
        cap,
        hs,
        hp,
        cp,
        slabs,
        n,
        err,
    ):  # pragma: no cover
        # particle chunks dealt round-robin to the host threads (start: this thread's
        # number), so that the costly cap returns under a wheel are shared among them
        t = wp.tid()
        p = ((t // _G2P_CHUNK) * slabs + start) * _G2P_CHUNK + t % _G2P_CHUNK
        if p >= n:
            return
        inv = f8(1.0) / dx
        xs = x[p] * inv
        b, fx, W = cell(xs)
        off = False
        for a in range(dim):
            off = off or b[a] < 0 or b[a] + 2 >= gv.shape[a]
        if off:
            err[0] = 1
            return
        vn = vec(f8(0.0))
        B = mat(f8(0.0))
        for i in range(3):
            for j in range(3):
                for k in range(wp.static(3 ** (dim - 2))):
                    o = wp.vec3i(i, j, k)
                    w, dpos = weight(W, fx, o, dx)
                    nd = b + o
                    vi = gv[nd[0], nd[1], nd[2]]
                    vn += w * vi
                    B += w * wp.outer(vi, dpos)
        Cn = f8(4.0) * inv * inv * B
        v[p] = vn
        C[p] = Cn
        x[p] = x[p] + dt * vn
        L = wp.identity(n=wp.static(dim), dtype=f8) + dt * Cn
        Jt = J[p] * wp.determinant(L)
        Jn = wp.min(Jt, f8(MAX_VOLUME_RATIO))  # separation: constitutive.limit_volume_ratio
        J[p] = Jn
        F = L * Fe[p]
        # the trial principal log strains e and directions U (columns) of b = F F^T
        e = wp.vec3d(f8(0.0))
        U = mat(f8(0.0))
        if wp.static(dim == 2):
            # closed form; the out-of-plane log strain ln fe_zz the third principal value
            b2 = F * wp.transpose(F)
            half = f8(0.5) * (b2[0, 0] - b2[1, 1])
            r = wp.sqrt(half * half + b2[0, 1] * b2[0, 1])
            mid = f8(0.5) * (b2[0, 0] + b2[1, 1])
            # the first eigenvector (c, s) from a row of b - lambda_2 I or of b - lambda_1 I,
            # whichever has no cancellation (no atan2, cos, sin); (1, 0) where b is isotropic
            c = f8(1.0)
            s = f8(0.0)
            if r > f8(0.0):
                if half >= f8(0.0):
                    c = half + r
                    s = b2[0, 1]
                else:
                    c = b2[0, 1]
                    s = r - half
                inv_u = f8(1.0) / wp.sqrt(c * c + s * s)
                c = c * inv_u
                s = s * inv_u
            e = wp.vec3d(f8(0.5) * wp.log(mid + r), f8(0.5) * wp.log(mid - r), wp.log(fzz[p]))
            U = mat(c, -s, s, c)
        else:  # Jacobi rotations, warm-started from the last step's directions
            lam, U = sym_eig(F * wp.transpose(F), Qb[p])
            Qb[p] = U
            for a in range(3):
                e[a] = f8(0.5) * wp.log(lam[a])
        # either soil model's return, in Cauchy stress (moduli K / J and G / J)
        nn, sp, evp, dq, code = principal_return(
            e, eps_vp[p], K, G, Jn, Jt, tb, tp, d, cut, tcut, cap, hs, hp, cp
        )
        eps_vp[p] = evp
        eps_qp[p] = eps_qp[p] + dq
        plastic = code != int(ELASTIC)
        surf[p] = code
        if wp.static(dim == 2):
            szz[p] = sp[2]
            if plastic:
                fzz[p] = wp.exp(nn[2])
        # F_e = U diag(exp(eps_new - eps)) U^T F_e*, sigma = U diag(sigma_i) U^T
        Ut = wp.transpose(U)
        P = wp.outer(Ut[0], Ut[0])
        S = wp.exp(nn[0] - e[0]) * P
        T = sp[0] * P
        for a in range(1, dim):
            P = wp.outer(Ut[a], Ut[a])
            S = S + wp.exp(nn[a] - e[a]) * P
            T = T + sp[a] * P
        if plastic:
            Fe[p] = S * F
        else:  # an elastic step keeps the trial state: F_e = F_e* (2D: fe_zz unchanged)
            Fe[p] = F
        sigma[p] = T

    out = {"p2g": p2g, "grid": grid, "g2p": g2p}
    return {k: _kernel(wp, f, dim, module) for k, f in out.items()}


def _cap_constants(m: DruckerPrager | DruckerPragerCap) -> tuple[int, Array, Array, Array]:
    """The G2P kernel's cap arguments: flag, hardening table and the constants ``cp``.

    ``cp`` is the reference's own array (``constitutive._cap_coefficients``), so the kernel
    starts from the reference's bits. A linear Drucker-Prager model gets flag 0 and
    placeholders.
    """
    if not isinstance(m, DruckerPragerCap):
        return 0, np.array([0.0, 1.0]), np.zeros(2), np.zeros(16)
    hs = np.asarray(m.hardening_strain, dtype=float)
    hp = np.asarray(m.hardening_pressure, dtype=float)
    return 1, hs, hp, _cap_coefficients(m)


#: What :class:`WarpMPM` reads from a body (the :class:`~terramech.continuum.wheel.RigidWheel`).
_BODY_API = ("advance", "kernel_parameters")
#: Length of the grid kernel's parameter array: the damping factor, then the wheel's entries
#: (:meth:`RigidWheel.kernel_parameters <terramech.continuum.wheel.RigidWheel.kernel_parameters>`).
_NPAR = 15


#: The kernels' particle arrays by name, in order (2D has no ``Qb``, 3D no ``fzz``, ``szz``).
_STATE = ("x", "v", "C", "Fe", "Qb", "J", "fzz", "sigma", "szz", "eps_vp", "eps_qp", "mass", "vol0")


def _default_threads() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def _copy(name: str, doc: str) -> Any:
    """A property reading the particle array ``name`` back as a numpy copy (``doc``)."""
    return property(lambda self: self._get(name), doc=doc)


class _HostStepper(ParticleSums):
    """What the 2D and 3D Warp solvers share: the set-up (checks, device arrays, the recorded
    launches), stepping a duration, the host threads and the state's numpy copies.

    The subclass calls :meth:`_begin`, puts its particle arrays in ``_s`` (name -> Warp
    array), calls :meth:`_grids` and :meth:`_record`, and defines :meth:`step`.
    """

    #: The wheel a solver couples (for messages) and what it reads from it.
    _BODY: tuple[str, tuple[str, ...]]
    dt: float
    dx: float
    device: str
    threads: int
    n_particles: int
    bodies: list[Any]
    _wp: Any
    _k: dict[str, Any]
    _pool: ThreadPoolExecutor | None
    _barrier: threading.Barrier | None
    _cmds: list[list[Any]]
    _s: dict[str, Any]

    def _begin(self, ref: Any, threads: int | None, device: str, kernels: Any) -> Any:
        """Check the reference's model and bodies, take its settings, pick the device and
        the host threads; returns the warp module."""
        name, (wheel, api) = type(self).__name__, self._BODY
        if not isinstance(ref.model, DruckerPrager | DruckerPragerCap):
            raise ParameterError(
                f"{name} implements the DruckerPrager and DruckerPragerCap models; "
                f"got {type(ref.model).__name__}"
            )
        if len(ref.bodies) > 1 or any(not all(hasattr(b, a) for a in api) for b in ref.bodies):
            raise ParameterError(
                f"{name} couples at most one rigid wheel (a {wheel}) through bodies; "
                f"got {[type(b).__name__ for b in ref.bodies]}"
            )
        self.bodies = list(ref.bodies)
        self.damping = float(ref.damping)
        wp, self._k = kernels()
        self._wp = wp
        self.device = _warp_device(wp, device)
        t = (_default_threads() if threads is None else int(threads)) if self._on_cpu else 1
        if t < 1:
            raise ParameterError(f"threads must be >= 1, got {threads}")
        self.n_particles = ref.n_particles
        self.threads = max(1, min(t, self.n_particles))
        self.dt, self.dx, self.time = float(ref.dt), float(ref.dx), float(ref.time)
        self.lo, self.hi = float(ref.lo), tuple(float(h) for h in ref.hi)
        self.x0 = np.array(ref.x0, float)
        return wp

    @property
    def _on_cpu(self) -> bool:
        return self.device.startswith("cpu")

    def _put(self, a: Any, dtype: Any) -> Any:
        """A float64 Warp array of ``a`` on the device."""
        return self._wp.array(np.ascontiguousarray(a, dtype=float), dtype=dtype, device=self.device)

    def _put_state(self, ref: Any, **own: Any) -> None:
        """The particle arrays on the device, ``_s`` (the names and order of :data:`_STATE`):
        the reference's and, by kernel name, the dimension's ``own``."""
        wp, names = self._wp, [n for n in _STATE if n not in ("Qb", "fzz", "szz")]
        vec, mat = (wp.vec2d, wp.mat22d) if ref.x.shape[1] == 2 else (wp.vec3d, wp.mat33d)
        types = {"x": vec, "v": vec, "C": mat, "Fe": mat, "Qb": mat, "sigma": mat}
        src = {n: getattr(ref, n) for n in names} | own
        self._s = {n: self._put(src[n], types.get(n, wp.float64)) for n in _STATE if n in src}

    def _grids(self, shape: tuple[int, ...], vec: Any, npar: int) -> None:
        """The device's grids: private P2G grids (one a slab), node velocity, wall impulse,
        node mass, contact forces and kinds; the parameter, surface-code and error arrays.
        ``_kg``: the grids by the kernels' names as they take them (2D: a last axis of 1)."""
        wp, dev, f8 = self._wp, self.device, self._wp.float64
        self._gm = wp.zeros((self.threads, *shape), dtype=f8, device=dev)
        self._gp = wp.zeros((self.threads, *shape), dtype=vec, device=dev)
        self._gv, self._gimp, self._gfn, self._gft = (
            wp.zeros(shape, dtype=vec, device=dev) for _ in range(4)
        )
        self._gmass = wp.zeros(shape, dtype=f8, device=dev)
        self._gkind = wp.zeros(shape, dtype=wp.int32, device=dev)
        names = ("gm", "gp", "gv", "gimp", "gmass", "gfn", "gft", "gkind")
        self._kg = {n: getattr(self, f"_{n}") for n in names}
        if len(shape) == 2:
            self._kg = {n: g.reshape((*g.shape, 1)) for n, g in self._kg.items()}
        self._par = wp.zeros(npar, dtype=f8, device=dev)
        self._surf = wp.zeros(self.n_particles, dtype=wp.int32, device=dev)
        self._err = wp.zeros(1, dtype=wp.int32, device=dev)  # a particle left the grid

    def _wall_nodes_of(self, nodes: Array, low: int) -> NDArray[np.int_]:
        """The nodes the grid kernel's walls act on (its own test, with a wider margin): the
        wall impulse is exactly zero elsewhere, so wall_force sums only these (a sum over the
        whole grid cost about 5 % of a 2D step at dx 10 mm). ``low``: the axes with a wall at
        ``lo`` (the first ones; 3D's symmetry plane has none)."""
        tol = 1e-6 * self.dx
        wall = np.zeros(len(nodes), bool)
        for a, hi in enumerate(self.hi):
            wall |= nodes[:, a] >= hi - tol
            if a < low:
                wall |= nodes[:, a] <= self.lo + tol
        return np.flatnonzero(wall)

    def _record(self, ref: Any, sym: int = 0, pad: int = 0) -> None:
        """Record each slab's P2G, grid and G2P launches and start the host threads.

        ``ref``: the reference solver (model, gravity, walls); ``sym``, ``pad``: 3D's
        symmetry plane (on or off) and its ghost layers. The particle arrays one dimension's
        G2P does not use (2D: ``Qb``; 3D: ``fzz``, ``szz``) go in empty.
        """
        wp, dev, T, s, g, m = self._wp, self.device, self.threads, self._s, self._kg, ref.model
        shape = g["gv"].shape
        names = _STATE[:-2]  # (the G2P takes no mass and vol0)
        empty = {
            n: wp.zeros(0, dtype=s["Fe" if n == "Qb" else "J"].dtype, device=dev) for n in names
        }
        g2p_state = [s.get(n, empty[n]) for n in names]
        if isinstance(m, DruckerPrager):
            tb = float(np.tan(np.radians(m.friction_angle)))
            tp = float(np.tan(np.radians(m.dilation_angle)))
            cut = m.tension_cutoff
        else:  # the cap's constants go in through the cp array
            tb, tp, cut = 0.0, 0.0, None
        flag, hs, hp, cp = _cap_constants(m)
        f8 = wp.float64
        self._cap = {"hs": self._put(hs, f8), "hp": self._put(hp, f8), "cp": self._put(cp, f8)}
        model = [m.bulk_modulus, m.shear_modulus, tb, tp, m.cohesion, int(cut is not None)]
        model.append(float(cut or 0.0))
        pcut = np.linspace(0, self.n_particles, T + 1).astype(int)
        rcut = np.linspace(0, shape[0], T + 1).astype(int)
        self._cmds = []
        for k in range(T):
            a, b = int(pcut[k]), int(pcut[k + 1])
            r0, r1 = int(rcut[k]), int(rcut[k + 1])
            p_in = [s["x"], s["v"], s["C"], s["sigma"], s["J"], s["mass"], s["vol0"]]
            p_in += [self.dx, self.dt, a, k, g["gm"], g["gp"], self._err]
            g_in = [g["gm"], g["gp"], T, r0, self.dx, self.dt, float(ref.gravity), self._par]
            g_in += [int(ref.walls == "sticky"), sym, pad, self.lo, *(*self.hi, 0.0)[:3]]
            g_in += [g[n] for n in ("gv", "gimp", "gmass", "gfn", "gft", "gkind")]
            q_in = [g["gv"], self.dx, self.dt, *model, k, *g2p_state]
            q_in += [self._surf, flag, self._cap["hs"], self._cap["hp"], self._cap["cp"], T]
            q_in += [self.n_particles, self._err]
            n_g2p = len(range(k, -(-self.n_particles // _G2P_CHUNK), T)) * _G2P_CHUNK
            dims = [b - a, (r1 - r0, *shape[1:]), n_g2p]
            args = [p_in, g_in, q_in]
            self._cmds.append(
                [
                    wp.launch(self._k[name], dim=d, inputs=i, device=dev, record_cmd=True)
                    for name, d, i in zip(("p2g", "grid", "g2p"), dims, args, strict=True)
                ]
            )
        self._pool = ThreadPoolExecutor(max_workers=T - 1) if T > 1 else None
        self._barrier = threading.Barrier(T) if T > 1 else None

    def step(self) -> None:  # pragma: no cover - defined by the solvers
        raise NotImplementedError

    def _work(self, k: int) -> None:
        """Slab ``k``'s three launches, a barrier among the slabs before the second and third."""
        try:
            for stage, cmd in enumerate(self._cmds[k]):
                if stage and self._barrier is not None:
                    self._barrier.wait()
                if cmd is not None:  # (a thread may have no G2P chunk: Warp records None)
                    cmd.launch()
        except BaseException:
            if self._barrier is not None:  # release the other slabs' threads
                self._barrier.abort()
            raise

    def _launch_slabs(self) -> None:
        """Run every slab's launches: slab 0 on the calling thread, the others on the pool.

        Slab 0 runs here rather than on a pool thread: handing it to a pool thread and waiting
        for it cost two thread wake-ups per step (about 5 % of a 2D step at dx 10 mm).
        """
        if self._pool is None:
            self._work(0)
            return
        futures = [self._pool.submit(self._work, k) for k in range(1, self.threads)]
        try:
            self._work(0)
        finally:
            wait(futures)
        for f in futures:
            f.result()

    def _launch_checked(self, t: float, err: Any = None) -> None:
        """Run the step to ``t`` [s]; raise where a particle left the grid (``err``: the
        error flag's host view, or None to copy it)."""
        self._launch_slabs()
        if (self._err.numpy() if err is None else err)[0]:
            raise TerramechError(
                f"particles left the grid in the step to t = {t:.6g} s (dx {self.dx} m): the "
                "soil state is no longer finite or the box is too small; the state is lost"
            )

    def run(self, duration: float) -> None:
        """Advance by ``duration`` [s] (whole steps)."""
        for _ in range(int(np.ceil(duration / self.dt - 1e-9))):
            self.step()
        self._wp.synchronize_device(self.device)

    def close(self) -> None:
        """Stop the host threads (the object cannot step afterwards)."""
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None

    def _get(self, name: str) -> Array:
        self._wp.synchronize_device(self.device)
        return np.array(self._s[name].numpy(), dtype=float)

    # ------------------------------------------------------------------ state (numpy copies)
    x = _copy("x", "Particle positions [m], (n, d).")
    v = _copy("v", "Particle velocities [m s^-1], (n, d).")
    C = _copy("C", "APIC affine velocity matrices [s^-1], (n, d, d).")
    Fe = _copy("Fe", "Elastic deformation gradients (2D: in-plane) [-], (n, d, d).")
    J = _copy("J", "Total volume ratios det F [-], (n,).")
    sigma = _copy("sigma", "Cauchy stresses (2D: in-plane), tension positive [Pa], (n, d, d).")
    eps_vp = _copy("eps_vp", "Plastic volumetric strains, compaction positive [-], (n,).")
    eps_qp = _copy("eps_qp", "Accumulated equivalent plastic shear strains [-], (n,).")
    mass = _copy("mass", "Particle masses [kg] (2D: per metre out of plane [kg m^-1]), (n,).")

    @property
    def surface(self) -> NDArray[np.int_]:
        """Where each particle's return mapping of the last step ended, (n,) [-].

        The codes of :class:`~terramech.continuum.ReturnResult`: 0 elastic, 1 shear, 2 apex,
        3 transition, 4 cap, 5 tension cut-off (all 0 before the first step).
        """
        self._wp.synchronize_device(self.device)
        return np.array(self._surf.numpy(), dtype=int)

    @property
    def grid_mass(self) -> float:
        """Total grid mass of the last step, nodes weighted [kg] (2D: [kg m^-1])."""
        self._wp.synchronize_device(self.device)
        return float(np.asarray(self._gmass.numpy(), float).sum())


class WarpMPM(_HostStepper):
    """The :class:`~terramech.continuum.ReferenceMPM` step in Warp kernels (DP or cap, a wheel).

    Parameters
    ----------
    reference : ReferenceMPM
        Supplies the settings (soil, box, ``dx``, ``dt``, gravity, walls, damping) and the
        current particle state, which is copied; it must have a
        :class:`~terramech.continuum.DruckerPrager` or
        :class:`~terramech.continuum.DruckerPragerCap` model (the cap's hardening table goes
        to the device as two arrays) and at most one ``bodies`` entry, a
        :class:`~terramech.continuum.wheel.RigidWheel` (shared, not copied: it advances with
        this solver; :attr:`damping` [s^-1] may be changed between steps).
    threads : int or None
        CPU only: host threads, each launching the P2G kernel over its own slab into a
        private grid and the G2P kernel over its share of particle chunks [-]; None uses the
        cores this process may run on. Ignored (1) on CUDA.
    device : str
        A Warp device, ``"cpu"`` or ``"cuda"`` / ``"cuda:0"``.

    Notes
    -----
    The particle state is read back with the properties (copies, as numpy arrays). The time
    step, particle order and units are the reference's.
    """

    _BODY = ("continuum.wheel.RigidWheel", _BODY_API)

    def __init__(
        self, reference: ReferenceMPM, *, threads: int | None = None, device: str = "cpu"
    ) -> None:
        ref = reference
        wp = self._begin(ref, threads, device, _kernels)
        self.nx, self.ny = int(ref.nx), int(ref.ny)
        self._put_state(ref, fzz=ref.fe_zz, szz=ref.sigma_zz)
        self._grids((self.nx, self.ny), wp.vec2d, _NPAR)
        ii, jj = np.divmod(np.arange(self.nx * self.ny), self.ny)
        self._nodes = np.stack([ii * self.dx, jj * self.dx], axis=1)
        self._wall_nodes = self._wall_nodes_of(self._nodes, low=2)
        self._record(ref)
        # On the CPU a Warp array's .numpy() is a view of its memory: keep the views the host
        # reads and writes every step (the per-step .numpy() and .assign() calls cost about
        # 5 % of a 2D step at dx 10 mm); on CUDA they are copies and are made each step.
        self._views = (
            {"par": self._par.numpy(), "err": self._err.numpy()}
            | {"gfn": self._gfn.numpy().reshape(-1, 2), "gft": self._gft.numpy().reshape(-1, 2)}
            | {"gimp": self._gimp.numpy().reshape(-1, 2)}
            if self._on_cpu
            else None
        )

    # ------------------------------------------------------------------ stepping
    def step(self) -> None:
        """Advance one explicit step of length ``dt`` [s].

        With a wheel in :attr:`bodies` the grid kernel projects the node velocities on it
        (its centre, vertical velocity, ``V`` and ``Omega`` at the end of the step), and the
        wheel then sums the per-node forces and advances itself in Python
        (:meth:`RigidWheel.advance <terramech.continuum.wheel.RigidWheel.advance>`), as in
        the reference.

        Raises
        ------
        TerramechError
            Where a particle has left the grid (or its position is not finite): the kernels
            skip it rather than write outside their arrays, so the state is not the
            reference's any more (which fails with an indexing error there).
        """
        dt = self.dt
        t = self.time + dt
        views = self._views
        par = np.zeros(_NPAR) if views is None else views["par"]
        par[0] = math.exp(-self.damping * dt) if self.damping > 0 else 1.0
        par[1:] = 0.0
        for body in self.bodies:
            par[1:] = body.kernel_parameters(t)
        if views is None:
            self._par.assign(par)
        self._launch_checked(t, None if views is None else views["err"])
        for body in self.bodies:
            if views is None:
                self._wp.synchronize_device(self.device)
                fn = np.asarray(self._gfn.numpy(), float).reshape(-1, 2)
                ft = np.asarray(self._gft.numpy(), float).reshape(-1, 2)
            else:  # the threads have finished: the views hold this step's forces
                fn, ft = views["gfn"], views["gft"]
            idx = np.flatnonzero((fn[:, 0] != 0.0) | (fn[:, 1] != 0.0))  # the contact nodes
            body.advance(t, dt, self.damping, self._nodes[idx], fn[idx], ft[idx])
        self.time = t

    # ------------------------------------------------------------------ state (numpy copies)
    fe_zz = _copy("fzz", "Out-of-plane elastic stretches [-], (n,).")
    sigma_zz = _copy("szz", "Out-of-plane Cauchy stresses [Pa], (n,).")

    @property
    def wall_force(self) -> Array:
        """Force of the box walls on the soil in the last step [N m^-1], (2,)."""
        if self._views is not None:
            imp = self._views["gimp"][self._wall_nodes]
        else:
            self._wp.synchronize_device(self.device)
            imp = np.asarray(self._gimp.numpy(), float).reshape(-1, 2)[self._wall_nodes]
        return np.asarray(imp.sum(axis=0) / self.dt)

    # ------------------------------------------------------------------ state (checkpoints)
    def get_state(self) -> dict[str, Array]:
        """The whole evolving state, as numpy copies, for a checkpoint.

        Returns
        -------
        dict of str to ndarray
            Every particle array of the kernels under its kernel name (``x``, ``v``, ``C``,
            ``Fe``, ``J``, ``fzz``, ``sigma``, ``szz``, ``eps_vp``, ``eps_qp``, ``mass``,
            ``vol0``; the properties' units), ``x0`` [m], the last step's per-node wall
            impulse ``grid_impulse`` [kg m s^-1 m^-1] and node masses ``grid_node_mass``
            [kg m^-1] (behind :attr:`wall_force` and :attr:`grid_mass`), and the scalars
            ``time`` [s] and ``damping`` [s^-1] as 0-d arrays. The private P2G grids are
            not included: the grid kernel leaves them cleared after every step.
        """
        self._wp.synchronize_device(self.device)
        out = {k: np.array(a.numpy(), dtype=float) for k, a in self._s.items()}
        out["x0"] = np.array(self.x0, dtype=float)
        out["grid_impulse"] = np.array(self._gimp.numpy(), dtype=float)
        out["grid_node_mass"] = np.array(self._gmass.numpy(), dtype=float)
        out["time"] = np.array(float(self.time))
        out["damping"] = np.array(float(self.damping))
        return out

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a state returned by :meth:`get_state` of an identically built solver.

        The arrays are copied into the existing device arrays (the recorded kernel launches
        keep pointing at them), so stepping continues exactly as the saved solver would have.

        Parameters
        ----------
        state : mapping of str to array_like
            Exactly the keys of :meth:`get_state`, with the same shapes.

        Raises
        ------
        ParameterError
            Missing or unknown keys, or arrays of another shape.
        """
        grids = {"grid_impulse": self._gimp, "grid_node_mass": self._gmass}
        targets = {**self._s, **grids}
        check_state_keys(self, state, {*targets, "x0", "time", "damping"})
        self._wp.synchronize_device(self.device)
        arrays = {k: np.ascontiguousarray(state[k], dtype=float) for k in targets}
        bad = [k for k, a in arrays.items() if a.shape != targets[k].numpy().shape]
        x0 = np.asarray(state["x0"], dtype=float)
        if x0.shape != self.x0.shape:
            bad.append("x0")
        if bad:
            raise ParameterError(
                f"state arrays have other shapes than this WarpMPM's (another bed or dx?): {bad}"
            )
        for k, a in arrays.items():
            targets[k].assign(a)
        self.x0 = x0.copy()
        self.time = float(np.asarray(state["time"]))
        self.damping = float(np.asarray(state["damping"]))
        self._wp.synchronize_device(self.device)
