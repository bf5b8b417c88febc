"""The step of :class:`~terramech.continuum.mpm3d.ReferenceMPM3D` as NVIDIA Warp kernels.

The 3D counterpart of :mod:`terramech.continuum.fast`, with the same structure: one source for
the CPU and a CUDA GPU, float64, Warp imported only when a :class:`WarpMPM3D` is built. It
covers both soil models of :mod:`terramech.continuum.constitutive`, the linear
Drucker-Prager and the modified Drucker-Prager/Cap, in the box with the symmetry plane and one
:class:`~terramech.continuum.wheel3d.RigidWheel3D` (rim and side-face contact in the grid
kernel, the wheel's own update in Python).

What the two solvers share is written once in :mod:`terramech.continuum.fast`: the host side
(``_HostStepper``: checks, device arrays, the slabs' recorded launches, host threads, state
copies), the kernels' argument types (``_kernel``), the B-spline weights, the rim's friction
law, the whole return on the principal strains (``principal_return``, with the soil models'
``pq_return`` and ``cap_return``) and the three step kernels themselves
(``fast._stage_kernels``: one source, the dimension a compile-time constant, the parts below
behind ``wp.static`` tests, compiled into this module). Particular to 3D:

1. **P2G** (kernel ``p2g``): the 27 nodes around a particle, as in 2D (slabs into private grids
   on the CPU, one atomic launch on CUDA).
2. **Grid** (kernel ``grid``): the 2D update plus the **fold** about the symmetry
   plane (a node ``k`` dx above the plane adds the mass and the reflected momentum of its
   mirror ghost ``k`` dx below, a node on the plane doubles its own; the ghost's thread does
   nothing), the wheel's side face (rim or face by the nearer surface, as
   :meth:`RigidWheel3D.contact <terramech.continuum.wheel3d.RigidWheel3D.contact>`; the
   per-node forces weighted by the node weight, the node's kind kept), ``v_z = 0`` on the
   plane and the ghost written as the mirror of its node. With ``reductions="device"``
   (CUDA's default) the kernels ``contact_sums`` and ``wall_sum`` then add the wheel's
   contact sums, its angle-binned rim forces and the wall force up on the device (atomic
   adds into small arrays), and only those come back.
3. **G2P** (kernel ``g2p``): the principal stretches and directions of ``b = F_e* F_e*^T`` by
   cyclic **Jacobi rotations** (``sym_eig``, here: float64 Givens rotations until the
   off-diagonal part is below 1e-36 of the diagonal, at most 10 sweeps; the reference's
   LAPACK ``eigh`` to round-off),
   **warm-started** from the particle's directions of the step before (``Q_b``): ``b``
   changes by ``dt C`` a step, so two sweeps finish instead of three or four; a rotation
   whose angle is below 1e-3 takes ``tan`` and ``cos`` from their series (to 1e-17), one
   whose element is already below the threshold is skipped. Only the directions' order and
   signs depend on the start, and nothing computed from them does; the rotations keep them
   orthogonal to round-off (``|Q_b^T Q_b - I|`` below 4e-14 after 1360 steps of a wheel run).
   Then ``principal_return``, ``F_e = Q diag(exp(eps_new - eps)) Q^T F_e*`` and
   ``sigma = Q diag(sigma_i) Q^T``; particles are dealt to the host threads in chunks of 64,
   round-robin, as in 2D.

The particles, the time step, the grid, the node weights and the initial state come from a
:class:`~terramech.continuum.mpm3d.ReferenceMPM3D`; the two then agree to round-off, and with
the cap every particle's return ends on the reference's surface (``tests/continuum/test_3d.py``
states the tolerances). A particle that leaves the grid (or whose position is not finite)
makes :meth:`WarpMPM3D.step` raise rather than write outside the grid arrays.
``device="cuda"`` is written (the atomic adds of the single launch) but **untested**: no GPU
was available to this stage.
"""

import importlib
from functools import cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from terramech.continuum import fast
from terramech.continuum.fast import _HostStepper, _kernel, warp_available
from terramech.continuum.mpm3d import ReferenceMPM3D
from terramech.errors import ParameterError

__all__ = ["WarpMPM3D", "warp_available"]

Array = NDArray[np.float64]


@cache
def _kernels() -> tuple[Any, dict[str, Any]]:
    """Import Warp and build the three 3D kernels (once per process): the step's kernels of
    :func:`terramech.continuum.fast._stage_kernels` (with this module's eigensolver, compiled
    into this Warp module) and the device reductions."""
    wp = importlib.import_module("warp")
    wp.init()
    wp.set_module_options({"enable_backward": False}, module=__name__)
    f8, vec3, mat3 = wp.float64, wp.vec3d, wp.mat33d
    shared = fast._kernels()[1]  # the wp.funcs the 2D kernels call, the returns among them

    def rotation(app, aqq, apq):  # pragma: no cover - runs inside Warp
        """Jacobi rotation (c, s, t) that zeroes a_pq (Numerical Recipes' convention).

        Skipped (the identity) where ``a_pq^2 <= 1e-36 (a_pp^2 + a_qq^2)``, the sweep's own
        threshold. Below an angle of 1e-3 (``|a_pq| < 1e-3 |a_qq - a_pp|``) ``t = tan`` and
        ``c = cos`` come from their series in ``u = a_pq / (a_qq - a_pp)``: ``t = u (1 - u^2
        + 2 u^4)`` (next term ``5 u^7``) and ``c = 1 - t^2 / 2 + 3 t^4 / 8`` (next ``5 t^6 /
        16``), both within 1e-17 relative there.
        """
        c = f8(1.0)
        s = f8(0.0)
        t = f8(0.0)
        if apq * apq > f8(1e-36) * (app * app + aqq * aqq):
            gap = aqq - app
            if wp.abs(apq) < f8(1e-3) * wp.abs(gap):
                u = apq / gap
                u2 = u * u
                t = u * (f8(1.0) - u2 * (f8(1.0) - f8(2.0) * u2))
                t2 = t * t
                c = f8(1.0) - t2 * (f8(0.5) - f8(0.375) * t2)
            else:
                th = gap / (f8(2.0) * apq)
                t = f8(1.0) / (wp.abs(th) + wp.sqrt(th * th + f8(1.0)))
                if th < f8(0.0):
                    t = -t
                c = f8(1.0) / wp.sqrt(t * t + f8(1.0))
            s = t * c
        return vec3(c, s, t)

    rotation.__annotations__ = {"app": f8, "aqq": f8, "apq": f8}
    rotation = wp.func(rotation)

    def sym_eig(b, Q0):  # pragma: no cover - runs inside Warp
        """Eigenvalues and eigenvectors (columns of Q) of a symmetric 3 x 3 matrix ``b``.

        ``Q0`` (orthogonal) is the start: the rotations diagonalise ``Q0^T b Q0`` and
        accumulate on ``Q0``'s columns, so a ``Q0`` near ``b``'s eigenvectors saves sweeps.
        """
        a = wp.transpose(Q0) * b * Q0
        dg = vec3(a[0, 0], a[1, 1], a[2, 2])  # the diagonal
        # the off-diagonal a_pq under the third index r: (a_12, a_02, a_01)
        od = vec3(
            f8(0.5) * (a[1, 2] + a[2, 1]),
            f8(0.5) * (a[0, 2] + a[2, 0]),
            f8(0.5) * (a[0, 1] + a[1, 0]),
        )
        Q = Q0
        for _sweep in range(10):
            off = od[2] * od[2] + od[1] * od[1] + od[0] * od[0]
            if off <= f8(1e-36) * (dg[0] * dg[0] + dg[1] * dg[1] + dg[2] * dg[2]):
                break
            for pair in range(3):  # (p, q) = (0, 1), (0, 2), (1, 2); r the third index
                p = pair // 2
                q = (pair + 3) // 2
                r = 2 - pair
                rot = rotation(dg[p], dg[q], od[r])
                c = rot[0]
                s = rot[1]
                dg[p] = dg[p] - rot[2] * od[r]
                dg[q] = dg[q] + rot[2] * od[r]
                od[r] = f8(0.0)
                x = od[q]  # a_pr, and od[p] is a_qr
                od[q] = c * x - s * od[p]
                od[p] = s * x + c * od[p]
                for i in range(3):
                    vp = Q[i, p]
                    Q[i, p] = c * vp - s * Q[i, q]
                    Q[i, q] = s * vp + c * Q[i, q]
        return dg, Q

    sym_eig.__annotations__ = {"b": mat3, "Q0": mat3}
    sym_eig = wp.func(sym_eig)

    kernels = fast._stage_kernels(wp, 3, shared | {"sym_eig": sym_eig}, __name__)

    def contact_sums(gfn, gft, gkind, dx, cx, cy, pi, scale, nb, sums, bins):  # pragma: no cover
        """The sums of ``RigidWheel.contact_sums`` over the contact nodes (see _SUMS)."""
        i, j, k = wp.tid()
        kind = gkind[i, j, k]
        if kind == 0:
            return
        fn = gfn[i, j, k]
        ft = gft[i, j, k]
        f = fn + ft
        x = f8(i) * dx
        rx = x - cx
        ry = f8(j) * dx - cy
        zero = f8(0.0)
        one = f8(1.0)
        wp.atomic_add(sums, 0, f[0])
        wp.atomic_add(sums, 1, f[1])
        wp.atomic_add(sums, 2, rx * f[1] - ry * f[0])
        wp.atomic_add(sums, 3, fn[0])
        wp.atomic_add(sums, 4, fn[1])
        wp.atomic_add(sums, 5, ft[0])
        wp.atomic_add(sums, 6, ft[1])
        wp.atomic_add(sums, 7, wp.max(fn[0], zero))
        wp.atomic_add(sums, 8, wp.min(fn[0], zero))
        wp.atomic_add(sums, 9, wp.max(ft[0], zero))
        wp.atomic_add(sums, 10, wp.min(ft[0], zero))
        wp.atomic_add(sums, 11, one)
        wp.atomic_add(sums, 12, fn[2])
        wp.atomic_add(sums, 13, ft[2])
        if kind == 2:  # the side face
            wp.atomic_add(sums, 14, ft[0])
            wp.atomic_add(sums, 15, one)
            return
        angle = wp.atan2(rx, -ry)  # the rim: its extent, entry angle and binned forces
        wp.atomic_max(sums, 16, x)
        wp.atomic_min(sums, 17, x)
        wp.atomic_max(sums, 18, angle)
        wp.atomic_add(sums, 19, one)
        d = wp.sqrt(rx * rx + ry * ry)
        ex = rx / d
        ey = ry / d
        b = wp.min(wp.int32((angle + pi) * scale), nb - 1)
        wp.atomic_add(bins, b, -(fn[0] * ex + fn[1] * ey))
        wp.atomic_add(bins, nb + b, ft[1] * ex - ft[0] * ey)
        wp.atomic_add(bins, 2 * nb + b, fn[0])
        wp.atomic_add(bins, 3 * nb + b, ft[0])

    def wall_sum(imp, wall, out):  # pragma: no cover
        """The wall impulse ``imp`` (the grid, flat) summed over the wall nodes ``wall``."""
        wp.atomic_add(out, 0, imp[wall[wp.tid()]])

    kernels["contact_sums"] = _kernel(wp, contact_sums, 3)
    kernels["wall_sum"] = _kernel(wp, wall_sum, 3)
    return wp, kernels


#: The entries of :meth:`WarpMPM3D.contact_sums`'s first array, in the order of
#: :meth:`RigidWheel.contact_sums <terramech.continuum.wheel.RigidWheel.contact_sums>`.
_SUMS = 20
_SUMS_START = np.array([0.0] * 16 + [-np.inf, np.inf, -np.inf, 0.0])


#: What :class:`WarpMPM3D` reads from a body (the
#: :class:`~terramech.continuum.wheel3d.RigidWheel3D`).
_BODY_API = ("advance", "advance_sums", "kernel_parameters", "face", "plane")


class WarpMPM3D(_HostStepper):
    """The :class:`~terramech.continuum.mpm3d.ReferenceMPM3D` step in Warp kernels.

    Parameters
    ----------
    reference : ReferenceMPM3D
        Supplies the settings (soil, box, symmetry plane, ``dx``, ``dt``, gravity, walls,
        damping) and the current particle state, which is copied; it must have a
        :class:`~terramech.continuum.DruckerPrager` or
        :class:`~terramech.continuum.DruckerPragerCap` model (the cap's hardening table goes
        to the device as two arrays) and at most one ``bodies`` entry, a
        :class:`~terramech.continuum.wheel3d.RigidWheel3D` (shared, not copied: it advances
        with this solver; :attr:`damping` [s^-1] may be changed between steps).
    threads : int or None
        CPU only: host threads, each launching the P2G kernel over its own slab into a
        private grid and the G2P kernel over its share of particle chunks [-]; None uses the
        cores this process may run on. Ignored (1) on CUDA.
    device : str
        A Warp device, ``"cpu"`` or ``"cuda"`` / ``"cuda:0"`` (CUDA: written, untested).
    reductions : {"auto", "device", "host"}
        Where the wheel's contact sums and the wall force are formed. ``"device"``: Warp
        kernels add them up on the device and only those sums come back each step
        (:meth:`contact_sums`, :meth:`bytes_per_step`); ``"host"``: the contact-kind and
        force grids (and for :attr:`wall_force` the wall-impulse grid) are copied to numpy and
        summed there. ``"auto"``: ``"device"`` on CUDA, ``"host"`` on the CPU, where the
        copy is a view and the numpy sums keep the recorded references to the digit; the two
        agree to round-off (the order of the sums).

    Notes
    -----
    The particle state is read back with the properties (numpy copies), in the reference's
    order and units (half-domain masses [kg] and forces [N]). With device reductions the
    wheel's per-node snapshot (``RigidWheel3D.nodes``) is not copied every step: it is
    filled from the last step's grids by :meth:`sync_nodes`, which :meth:`close` calls.

    Examples
    --------
    >>> from terramech.continuum import DruckerPrager
    >>> soil = DruckerPrager(youngs_modulus=326e3, poisson_ratio=0.0, friction_angle=40.0)
    >>> ref = ReferenceMPM3D(soil, density=1255.0, box=(0.3, 0.3, 0.2), dx=0.05,
    ...                      soil_size=(0.3, 0.2, 0.2), k0=0.5)
    >>> isinstance(warp_available(), bool)
    True
    >>> sim = WarpMPM3D(ref, threads=1)  # doctest: +SKIP
    >>> sim.run(0.01); sim.sigma.shape  # doctest: +SKIP
    (768, 3, 3)
    """

    _BODY = ("continuum.wheel3d.RigidWheel3D", _BODY_API)

    def __init__(
        self,
        reference: ReferenceMPM3D,
        *,
        threads: int | None = None,
        device: str = "cpu",
        reductions: str = "auto",
    ) -> None:
        ref = reference
        if not isinstance(ref, ReferenceMPM3D):
            raise ParameterError(
                f"WarpMPM3D is built from a ReferenceMPM3D, got {type(ref).__name__}"
            )
        if reductions not in ("auto", "device", "host"):
            raise ParameterError(
                f"reductions must be 'auto', 'device' or 'host', got {reductions!r}"
            )
        wp = self._begin(ref, threads, device, _kernels)
        self.reductions = (
            ("host" if self._on_cpu else "device") if reductions == "auto" else reductions
        )
        self.nx, self.ny, self.nz = int(ref.nx), int(ref.ny), int(ref.nz)
        self.symmetry = bool(ref.symmetry)
        self.pad = int(ref.pad)
        self.nodes = np.array(ref.nodes, float)
        self.node_weight = np.array(ref.node_weight, float)
        dev = self.device
        f8, vec3 = wp.float64, wp.vec3d
        # Qb: the principal directions of F_e F_e^T, the Jacobi's warm start (see sym_eig)
        self._put_state(ref, Qb=np.linalg.eigh(ref.Fe @ np.swapaxes(ref.Fe, 1, 2))[1])
        shape = (self.nx, self.ny, self.nz)
        self._grids(shape, vec3, 16)
        self._wall_nodes = self._wall_nodes_of(self.nodes, low=2 if self.symmetry else 3)
        self._dwall = wp.array(self._wall_nodes.astype(np.int32), dtype=wp.int32, device=dev)
        self._wsum = wp.zeros(1, dtype=vec3, device=dev)
        self._sums0 = wp.array(_SUMS_START, dtype=f8, device=dev)
        self._sums = wp.zeros(_SUMS, dtype=f8, device=dev)
        nb = max([int(b._dist_bins) for b in self.bodies], default=1)
        self._bins = wp.zeros(4 * nb, dtype=f8, device=dev)
        self._pre: tuple[Any, ...] | None = None  # the body's state before the last step
        self._record(ref, int(self.symmetry), self.pad)

    # ------------------------------------------------------------------ stepping
    def step(self) -> None:
        """Advance one explicit step of length ``dt`` [s].

        With a wheel in :attr:`bodies` the grid kernel projects the node velocities on it
        (its state at the end of the step, from
        :meth:`~terramech.continuum.wheel.RigidWheel.kernel_parameters`), and the wheel then
        sums the per-node forces and advances itself in Python
        (:meth:`RigidWheel3D.advance <terramech.continuum.wheel3d.RigidWheel3D.advance>`),
        as in the reference; with device reductions from the device's sums
        (:meth:`~terramech.continuum.wheel.RigidWheel.advance_sums`).

        Raises
        ------
        TerramechError
            Where a particle has left the grid (or its position is not finite): the kernels
            skip it rather than write outside their arrays, so the state is not the
            reference's any more.
        """
        dt = self.dt
        t = self.time + dt
        par = np.zeros(16)
        par[0] = np.exp(-self.damping * dt) if self.damping > 0 else 1.0
        for body in self.bodies:
            par[1:15] = body.kernel_parameters(t)
            par[15] = body.face
        self._par.assign(par)
        self._launch_checked(t)
        for body in self.bodies:
            if self.reductions == "device":
                self._pre = (body.entry_angle, body.rotation, body.travel, body.c.copy())
                body.advance_sums(t, dt, self.damping, *self.contact_sums(body))
            else:
                idx, fn, ft, face = self._contact_nodes()
                body.advance(t, dt, self.damping, self.nodes[idx], fn, ft, face)
        self.time = t

    def _contact_nodes(self) -> tuple[NDArray[np.int_], Array, Array, NDArray[np.bool_]]:
        """The last step's contact nodes (flat indices, in order), their normal and tangential
        forces on the half wheel [N] and which are the side face's: the grids copied."""
        self._wp.synchronize_device(self.device)
        kind = np.asarray(self._gkind.numpy()).ravel()
        idx = np.flatnonzero(kind)  # the contact nodes, in flat node order
        fn = np.asarray(self._gfn.numpy(), float).reshape(-1, 3)[idx]
        ft = np.asarray(self._gft.numpy(), float).reshape(-1, 3)[idx]
        return idx, fn, ft, kind[idx] == 2

    def contact_sums(self, body: Any) -> tuple[Array, Array]:
        """The contact sums of the last step, added up on the device (Warp atomic adds).

        Parameters
        ----------
        body : RigidWheel3D
            The wheel, in its state before its advance (its centre [m] and bins).

        Returns
        -------
        sums, bins : ndarray (20,), ndarray (4 nb,)
            The sums and binned rim forces :meth:`RigidWheel.contact_sums
            <terramech.continuum.wheel.RigidWheel.contact_sums>` forms from the per-node
            forces, in its order (the half wheel's forces [N]).
        """
        wp, nb = self._wp, int(body._dist_bins)
        wp.copy(self._sums, self._sums0)
        self._bins.zero_()
        shape = (self.nx, self.ny, self.nz)
        args = [self._gfn, self._gft, self._gkind, self.dx, float(body.c[0]), float(body.c[1])]
        args += [np.pi, nb / (2.0 * np.pi), nb, self._sums, self._bins]
        wp.launch(self._k["contact_sums"], dim=shape, inputs=args, device=self.device)
        return np.array(self._sums.numpy(), float), np.array(self._bins.numpy()[: 4 * nb], float)

    def sync_nodes(self) -> None:
        """Fill the wheel's per-node snapshot (``nodes``) from the last step's grids.

        With device reductions :meth:`step` does not copy the contact grids; this does, once,
        and builds the snapshot :meth:`RigidWheel3D.advance
        <terramech.continuum.wheel3d.RigidWheel3D.advance>` would have left (the friction
        from the wheel's state before that step). :meth:`close` calls it.
        """
        if self.reductions != "device" or self._pre is None:
            return
        for body in self.bodies:
            idx, fn, ft, face = self._contact_nodes()
            position = self.nodes[idx]
            now = (body.entry_angle, body.rotation, body.travel, body.c)
            body.entry_angle, body.rotation, body.travel, body.c = self._pre
            try:
                rc = position[:, :2] - body.c
                mu = body._friction(rc, face)
            finally:
                body.entry_angle, body.rotation, body.travel, body.c = now
            body._snapshot(position, rc, fn, ft, face, mu)

    def close(self) -> None:
        """Fill the wheel's snapshot (:meth:`sync_nodes`) and stop the host threads."""
        self.sync_nodes()
        super().close()

    def bytes_per_step(self) -> dict[str, int]:
        """Bytes a wheel step moves between host and device, by :attr:`reductions` [B].

        Returns
        -------
        dict
            ``"to_device"`` (the parameter array), ``"to_host"`` (the error flag and either
            the contact sums and bins or the contact-kind and force grids; with the floor
            force of ``record_walls``, the wall sum or the wall-impulse grid) and ``"total"``.
        """
        nodes = self.nx * self.ny * self.nz
        up = self._par.size * 8
        down = 4  # the error flag
        if self.bodies and self.reductions == "device":
            down += 8 * (_SUMS + 4 * int(self.bodies[0]._dist_bins)) + 24
        elif self.bodies:
            down += nodes * (4 + 24 + 24) + nodes * 24
        return {"to_device": up, "to_host": down, "total": up + down}

    # ------------------------------------------------------------------ state (numpy copies)
    @property
    def wall_force(self) -> Array:
        """Force of the box walls on the soil in the last step, half domain [N], (3,)."""
        if self.reductions == "device":
            self._wsum.zero_()
            flat = self._gimp.flatten()
            args = [flat, self._dwall, self._wsum]
            n = self._wall_nodes.size
            self._wp.launch(self._k["wall_sum"], dim=n, inputs=args, device=self.device)
            return np.array(self._wsum.numpy()[0], float) / self.dt
        self._wp.synchronize_device(self.device)
        imp = np.asarray(self._gimp.numpy(), float).reshape(-1, 3)[self._wall_nodes]
        return imp.sum(axis=0) / self.dt
