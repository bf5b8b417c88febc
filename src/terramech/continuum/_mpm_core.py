"""The explicit MLS-MPM step of the numpy reference, once for 2D and 3D.

:class:`~terramech.continuum.ReferenceMPM` (2D plane strain) and
:class:`~terramech.continuum.ReferenceMPM3D` share every stage of a step but the return
mapping: the spatial dimension ``d`` is the last axis of every particle and node array
(``x`` (n, d), ``C`` (n, d, d), the grid's momenta (nodes, d)), the B-spline stencil has
``3^d`` nodes, and the grid is a dense row-major block of :attr:`_GridMPM.grid_shape`. A
subclass sets up the particles, the grid and ``dt`` (:meth:`_GridMPM._setup`), and supplies the
return mapping (:meth:`_GridMPM._return_map`, plane strain with its out-of-plane stretch in 2D,
full 3D Hencky in 3D) and, in 3D, the symmetry plane's fold and mirror hooks.

One step is the one written out in :mod:`terramech.continuum.mpm_reference`: weights, P2G,
grid update (gravity ``-y``, damping, bodies' contact, box walls), G2P, deformation and stress.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, Literal

import numpy as np
from numpy.typing import NDArray

from terramech.continuum.constitutive import (
    DruckerPrager,
    DruckerPragerCap,
    ReturnResult,
    limit_volume_ratio,
)
from terramech.errors import ParameterError

Array = NDArray[np.float64]


def stencil_offsets(dim: int) -> NDArray[np.int_]:
    """Offsets of the ``3^dim`` quadratic B-spline stencil nodes from the base node [-].

    Parameters
    ----------
    dim : int
        Spatial dimension (2 or 3).

    Returns
    -------
    ndarray (3^dim, dim) of int
        The offsets in row-major order (the last axis fastest).

    Examples
    --------
    >>> stencil_offsets(2)[:4].tolist()
    [[0, 0], [0, 1], [0, 2], [1, 0]]
    """
    grids = np.meshgrid(*[np.arange(3)] * dim, indexing="ij")
    return np.stack(grids, axis=-1).reshape(3**dim, dim)


def determinant(L: Array) -> Array:
    """Determinants of a stack of 2 x 2 or 3 x 3 matrices, by the explicit expansion [-].

    Examples
    --------
    >>> float(determinant(np.array([[[2.0, 1.0], [1.0, 3.0]]]))[0])
    5.0
    """
    if L.shape[-1] == 2:
        return L[:, 0, 0] * L[:, 1, 1] - L[:, 0, 1] * L[:, 1, 0]
    return (
        L[:, 0, 0] * (L[:, 1, 1] * L[:, 2, 2] - L[:, 1, 2] * L[:, 2, 1])
        - L[:, 0, 1] * (L[:, 1, 0] * L[:, 2, 2] - L[:, 1, 2] * L[:, 2, 0])
        + L[:, 0, 2] * (L[:, 1, 0] * L[:, 2, 1] - L[:, 1, 1] * L[:, 2, 0])
    )


def grid_nodes(shape: tuple[int, ...], dx: float) -> Array:
    """Positions of the nodes of a dense row-major grid of spacing ``dx`` [m], (nodes, dim)."""
    index = np.unravel_index(np.arange(int(np.prod(shape))), shape)
    return np.asarray(np.stack(index, axis=1) * dx, dtype=np.float64)


def geostatic_strains(
    depth: Array, density: float, gravity: float, k0: float, model: Any
) -> tuple[Array, Array]:
    """Principal geostatic stresses and the Hencky strains that carry them (J = 1 to first order).

    Parameters
    ----------
    depth : ndarray (n,)
        Depth below the soil surface [m].
    density, gravity, k0 : float
        Density [kg m^-3], gravity [m s^-2], lateral earth pressure coefficient [-].
    model : DruckerPrager or DruckerPragerCap
        Supplies the bulk and shear moduli [Pa].

    Returns
    -------
    stress : ndarray (n, 3)
        ``(sigma_h, sigma_v, sigma_h)`` with ``sigma_v = -rho g depth`` and
        ``sigma_h = k0 sigma_v`` [Pa], in the order (x, y, z).
    strain : ndarray (n, 3)
        The principal log strains of the elastic deformation gradient [-].
    """
    sv = -density * gravity * depth
    sh = k0 * sv
    s = np.stack([sh, sv, sh], axis=1)
    mean = s.mean(axis=1, keepdims=True)
    e = (s - mean) / (2.0 * model.shear_modulus) + mean / (3.0 * model.bulk_modulus)
    return s, e


def check_state_keys(owner: Any, state: Any, expected: set[str]) -> None:
    """Refuse a state (:meth:`_GridMPM.set_state`) whose keys are not ``expected``."""
    missing, unknown = sorted(expected - set(state)), sorted(set(state) - expected)
    if missing or unknown:
        raise ParameterError(
            f"state does not fit this {type(owner).__name__}: missing {missing or 'none'}, "
            f"unknown {unknown or 'none'}"
        )


class ParticleSums:
    """Sums over the particles, shared by the numpy and the Warp solvers in 2D and 3D.

    The solver holds ``x`` and ``x0`` [m] (n, dim), ``v`` [m s^-1] (n, dim) and ``mass``
    (per metre out of plane in 2D) (n,), as attributes or properties.
    """

    x0: Array

    if TYPE_CHECKING:  # attributes of the numpy solvers, read-only properties of Warp's

        @property
        def x(self) -> Array: ...

        @property
        def v(self) -> Array: ...

        @property
        def mass(self) -> Array: ...

    def total_mass(self) -> float:
        """Total particle mass [kg] (2D: per metre out of plane, [kg m^-1])."""
        return float(self.mass.sum())

    def momentum(self) -> Array:
        """Total particle momentum [kg m s^-1] (2D: per metre out of plane), shape (dim,)."""
        return (self.mass[:, None] * self.v).sum(axis=0)

    def displacement(self) -> Array:
        """Particle displacements from the start [m], shape (n, dim)."""
        return self.x - self.x0


class _GridState(ParticleSums):
    """The attributes :class:`_GridMPM`'s step reads that its subclasses set (or declare)."""

    x: Array
    v: Array
    mass: Array
    damping: float
    cfl: float
    bodies: list[Any]
    time: float
    wall_force: Array
    grid_mass: float
    pad: int
    lo: float
    hi: tuple[float, ...]
    nx: int
    ny: int
    nz: int


@dataclass
class _GridMPM(_GridState):
    """The dimension-generic particle state and explicit step of the numpy reference MPM.

    Its fields are the settings both references take first, in their constructors' order
    (see :class:`~terramech.continuum.ReferenceMPM`); the subclass (a dataclass) adds the
    rest (``k0``, ``cfl``, ``damping``, ``bodies``; 3D ``symmetry`` before them) and calls
    :meth:`_setup` from its ``__post_init__``; it implements :meth:`_return_map` and, where the
    grid has a symmetry plane, :meth:`_fold`, :meth:`_node_weight` and :meth:`_after_walls`.
    """

    model: DruckerPrager | DruckerPragerCap
    density: float
    box: tuple[float, ...]
    dx: float
    soil_size: tuple[float, ...]
    particles_per_cell: int = 2
    gravity: float = 9.81
    walls: Literal["slip", "sticky"] = "slip"

    #: The per-particle arrays (:meth:`keep_particles`); 2D adds its out-of-plane ones.
    PARTICLE_ARRAYS: ClassVar[tuple[str, ...]] = ("x", "x0", "vol0", "mass", "v", "C", "Fe", "J")
    PARTICLE_ARRAYS += ("eps_vp", "eps_qp", "sigma")

    # ------------------------------------------------------------------ particle sums
    @property
    def n_particles(self) -> int:
        """Number of material points [-]."""
        return int(self.x.shape[0])

    @property
    def grid_shape(self) -> tuple[int, ...]:
        """Nodes along each axis of the grid [-]: ``(nx, ny)`` or ``(nx, ny, nz)``."""
        if len(self.hi) == 2:
            return (self.nx, self.ny)
        return (self.nx, self.ny, self.nz)

    # ------------------------------------------------------------------ set-up
    def _setup(self, box: tuple[float, ...], soil_size: tuple[float, ...], dim: int) -> None:
        """Check the settings, seed the particles at the box's low corner, size grid and ``dt``."""
        if not self.dx > 0:
            raise ParameterError(f"dx must be > 0 m, got {self.dx}")
        if self.walls not in ("slip", "sticky"):
            raise ParameterError(f"walls must be 'slip' or 'sticky', got {self.walls!r}")
        if len(box) != dim or len(soil_size) != dim:
            raise ParameterError(
                f"box and soil_size need {dim} lengths ({', '.join('xyz'[:dim])}) [m], got "
                f"{box} and {soil_size}"
            )
        if not all(0 < s <= b + 1e-12 for s, b in zip(soil_size, box, strict=True)):
            raise ParameterError(f"soil_size {soil_size} m must fit in box {box} m")
        ppc = int(self.particles_per_cell)
        if ppc < 1:
            raise ParameterError(f"particles_per_cell must be >= 1, got {ppc}")
        dxp = self.dx / ppc
        axes = [(np.arange(max(1, round(s / dxp))) + 0.5) * dxp for s in soil_size]
        lattice = np.meshgrid(*axes, indexing="ij")
        origin = self.pad * self.dx
        self.x = np.stack([a.ravel() for a in lattice], axis=1) + origin
        self.x0 = self.x.copy()
        n = self.x.shape[0]
        self.vol0 = np.full(n, dxp**dim)  # 2D: per metre out of plane
        self.mass = self.density * self.vol0
        self.v = np.zeros((n, dim))
        self.C = np.zeros((n, dim, dim))
        self.Fe = np.tile(np.eye(dim), (n, 1, 1))
        self.J = np.ones(n)
        self.eps_vp = np.zeros(n)
        self.eps_qp = np.zeros(n)
        self.sigma = np.zeros((n, dim, dim))
        self.lo = origin
        self.hi = tuple(origin + b for b in box)
        shape = [round(b / self.dx) + 2 * self.pad + 1 for b in box]
        self.nx, self.ny = shape[0], shape[1]
        if dim == 3:
            self.nz = shape[2]
        m = self.model
        c = np.sqrt((m.bulk_modulus + 4.0 / 3.0 * m.shear_modulus) / self.density)
        self.dt = self.cfl * self.dx / c
        self.wall_force = np.zeros(dim)

    # ------------------------------------------------------------------ hooks
    def _nodes(self) -> Array:
        """Node positions [m], (nodes, dim)."""
        return grid_nodes(self.grid_shape, self.dx)

    def _fold(self, gm: Array, gp: Array) -> None:
        """Adjust the grid's mass and momentum after P2G (in place): nothing without symmetry."""

    def _node_weight(self) -> Array | None:
        """Share of each node in the force and mass sums [-]; None: every node counts whole."""
        return None

    def _wall_masks(self, nodes: Array, eps: float) -> tuple[list[Any], list[Any]]:
        """The nodes on each axis's low and high box wall."""
        dim = nodes.shape[1]
        low = [nodes[:, a] <= self.lo + eps for a in range(dim)]
        high = [nodes[:, a] >= self.hi[a] - eps for a in range(dim)]
        return low, high

    def _after_walls(self, gv: Array, nodes: Array, eps: float) -> None:
        """Adjust the node velocities after the walls and the sums (in place): nothing here."""

    def _return_map(self, Fe_trial: Array) -> ReturnResult:
        """Return-map the trial elastic deformation gradients; set ``Fe`` and ``sigma``."""
        raise NotImplementedError

    # ------------------------------------------------------------------ stepping
    def _weights(self) -> tuple[NDArray[np.int_], Array, Array]:
        """Base node, fractional position and quadratic B-spline weights (n, 3 offsets, dim)."""
        inv = 1.0 / self.dx
        base = np.floor(self.x * inv - 0.5).astype(int)
        fx = self.x * inv - base
        w = np.stack([0.5 * (1.5 - fx) ** 2, 0.75 - (fx - 1.0) ** 2, 0.5 * (fx - 0.5) ** 2], axis=1)
        return base, fx, w

    def _stencil(self) -> tuple[NDArray[np.int_], Array, Array]:
        """Flat node index (n, K), weight (n, K) and ``x_i - x_p`` (n, K, dim) of the stencil."""
        base, fx, w = self._weights()
        dim = self.x.shape[1]
        off = stencil_offsets(dim)
        strides = np.cumprod((*self.grid_shape[1:], 1)[::-1])[::-1]
        idx = (base @ strides)[:, None] + (off @ strides)[None, :]
        wt = w[:, off[:, 0], 0]
        for a in range(1, dim):
            wt = wt * w[:, off[:, a], a]
        dpos = (off[None, :, :] - fx[:, None, :]) * self.dx
        return idx, wt, dpos

    def step(self) -> None:
        """Advance one explicit step of length ``dt`` [s]."""
        dt, dx, inv = self.dt, self.dx, 1.0 / self.dx
        dim = self.x.shape[1]
        idx, wt, dpos = self._stencil()
        # P2G
        vol = self.vol0 * self.J
        affine = (
            -(dt * 4.0 * inv * inv) * vol[:, None, None] * self.sigma
            + self.mass[:, None, None] * self.C
        )
        nn = int(np.prod(self.grid_shape))
        flat_idx = idx.ravel()
        gm = np.asarray(
            np.bincount(flat_idx, weights=(wt * self.mass[:, None]).ravel(), minlength=nn),
            dtype=np.float64,
        )
        contrib = (self.mass[:, None] * self.v)[:, None, :] + dpos @ np.swapaxes(affine, 1, 2)
        contrib *= wt[:, :, None]
        gp = np.empty((nn, dim))
        for a in range(dim):
            gp[:, a] = np.bincount(flat_idx, weights=contrib[:, :, a].ravel(), minlength=nn)
        self._fold(gm, gp)
        # grid update
        active = gm > 0
        gv = np.zeros((nn, dim))
        gv[active] = gp[active] / gm[active, None]
        gv[active, 1] -= dt * self.gravity
        if self.damping > 0:
            gv *= np.exp(-self.damping * dt)
        nodes = self._nodes()
        for body in self.bodies:
            body.contact(self, gm, gv, nodes)
        eps = 1e-9 * dx
        low, high = self._wall_masks(nodes, eps)
        before = gv.copy()
        if self.walls == "sticky":
            gv[np.logical_or.reduce(low + high)] = 0.0
        else:
            for a in range(dim):
                gv[low[a] & (gv[:, a] < 0), a] = 0.0
                gv[high[a] & (gv[:, a] > 0), a] = 0.0
        share = self._node_weight()
        wm = gm if share is None else share * gm
        self.wall_force = (wm[:, None] * (gv - before)).sum(axis=0) / dt
        self.grid_mass = float(wm.sum())
        self._after_walls(gv, nodes, eps)
        # G2P
        wv = wt[:, :, None] * gv[idx]  # (n, K, dim)
        self.v = wv.sum(axis=1)
        self.C = (4.0 * inv * inv) * (np.swapaxes(wv, 1, 2) @ dpos)
        self.x = self.x + dt * self.v
        # deformation and stress
        L = np.eye(dim) + dt * self.C
        self.J, opening = limit_volume_ratio(self.J * determinant(L))  # separation
        res = self._return_map(L @ self.Fe)
        self.eps_vp = res.eps_vp + opening
        self.eps_qp = self.eps_qp + res.eps_qp_increment
        self.time += dt

    def run(self, duration: float) -> None:
        """Advance by ``duration`` [s] (whole steps)."""
        for _ in range(int(np.ceil(duration / self.dt - 1e-9))):
            self.step()

    # ------------------------------------------------------------------ state (checkpoints)
    #: The scalar parts of :meth:`get_state` (stored as 0-d arrays).
    STATE_SCALARS: ClassVar[tuple[str, ...]] = ("time", "damping", "grid_mass")

    def get_state(self) -> dict[str, Array]:
        """The whole evolving state, as numpy copies, for a checkpoint.

        Returns
        -------
        dict of str to ndarray
            Every array attribute (the particles' ``x``, ``x0``, ``v``, ``C``, ``Fe``,
            ``J``, ``eps_vp``, ``eps_qp``, ``sigma``, ``mass``, ``vol0``, in 2D ``fe_zz``
            and ``sigma_zz``, in 3D the grid's ``nodes`` and ``node_weight``, and the last
            step's ``wall_force``; SI units as the attributes) and the scalars ``time``
            [s], ``damping`` [s^-1] and ``grid_mass`` [kg m^-1 in 2D, kg in 3D] as 0-d
            arrays. The settings (model, box, ``dx``, ``dt``, ...) are the constructor's and
            the bodies keep their own state.

        Examples
        --------
        >>> from terramech.continuum import DruckerPrager, ReferenceMPM
        >>> soil = DruckerPrager(youngs_modulus=1e6, poisson_ratio=0.3, friction_angle=30.0)
        >>> a = ReferenceMPM(soil, density=1000.0, box=(0.2, 0.2), dx=0.05, soil_size=(0.2, 0.1))
        >>> b = ReferenceMPM(soil, density=1000.0, box=(0.2, 0.2), dx=0.05, soil_size=(0.2, 0.1))
        >>> a.run(0.01)
        >>> b.set_state(a.get_state())
        >>> a.step(); b.step()
        >>> bool(np.array_equal(a.x, b.x)), bool(a.time == b.time)
        (True, True)
        """
        arrays = {k: v for k, v in vars(self).items() if isinstance(v, np.ndarray)}
        out = {k: np.array(v, copy=True) for k, v in arrays.items()}
        for k in self.STATE_SCALARS:
            out[k] = np.array(float(getattr(self, k)))
        return out

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore a state returned by :meth:`get_state` of an identically built simulation.

        Parameters
        ----------
        state : mapping of str to array_like
            Exactly the keys of :meth:`get_state`, with the same shapes.

        Raises
        ------
        ParameterError
            Missing or unknown keys, or arrays of another shape (another bed or ``dx``).
        """
        mine = {k: v for k, v in vars(self).items() if isinstance(v, np.ndarray)}
        check_state_keys(self, state, set(mine) | set(self.STATE_SCALARS))
        arrays = {k: np.asarray(state[k]) for k in mine}
        bad = [k for k, a in arrays.items() if a.shape != mine[k].shape]
        if bad:
            raise ParameterError(
                f"state arrays have other shapes than this {type(self).__name__}'s (another "
                "bed, dx or particles per cell?): "
                + ", ".join(f"{k} {arrays[k].shape} != {mine[k].shape}" for k in bad)
            )
        for k, a in arrays.items():
            setattr(self, k, np.array(a, dtype=mine[k].dtype, copy=True))
        for k in self.STATE_SCALARS:
            setattr(self, k, float(np.asarray(state[k])))

    def keep_particles(self, mask: NDArray[np.bool_]) -> None:
        """Keep only the particles where ``mask`` is True (e.g. to carve a body's cavity).

        Parameters
        ----------
        mask : ndarray (n,) of bool
            Which particles to keep [-].
        """
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != (self.n_particles,):
            raise ParameterError(
                f"mask must have one entry per particle ({self.n_particles}), got {mask.shape}"
            )
        for name in self.PARTICLE_ARRAYS:
            setattr(self, name, getattr(self, name)[mask])
