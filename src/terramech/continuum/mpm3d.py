"""A small 3D explicit MLS-MPM in plain vectorised numpy, with a symmetry plane (the reference).

The 3D sibling of :class:`~terramech.continuum.ReferenceMPM`: the same moving least squares
MPM (Hu et al. 2018) with APIC transfers (Jiang et al. 2015) and quadratic B-spline weights on
a dense regular grid, written the plain way (particle-to-grid scatter with
:func:`numpy.bincount`, one array operation per stage), now with the 3 x 3 x 3 = 27-node
stencil and full 3D Hencky elasticity with the principal-space return mapping of
:func:`terramech.continuum.update_stress` (``d = 3``: the three principal stretches of the
elastic deformation gradient; plane strain is the 2D special case with a fixed third stretch).
Axes follow the 2D wheel: ``x`` is the direction of travel, ``y`` points up (gravity ``-y``),
``z`` runs across the wheel.

**Half domain.** By default the face ``z = lo`` of the box is a **symmetry plane**: the soil
fills ``z`` in ``[0, Z]`` of a problem that is mirror-symmetric about ``z = 0`` (a wheel
centred on the plane: the 3D half domain, as the CEL paper's ABAQUS model). The plane is
imposed exactly on the grid by **mirror ghost nodes**: after P2G the grid is folded about the
plane — a node at ``z = lo + k dx`` (``k >= 1``) receives the mass and the reflected momentum
``(p_x, p_y, -p_z)`` of its mirror node ``z = lo - k dx`` (what the mirror particles would have
scattered there), a node on the plane receives its own contribution twice (so ``p_z = 0``
there exactly) — and after the grid update the ghost nodes are set to the reflected velocities
of their partners. This is algebraically the scatter and gather of the mirror image of every
particle, so a half-domain run equals the symmetric full-domain run to round-off
(``tests/continuum/test_3d.py`` checks it), and the plane acts as a slip wall: ``v_z = 0`` on
it, tangential motion free. Nodes on the plane count half (their mass is both halves'), ghost
nodes not at all, in every force and mass sum (:attr:`ReferenceMPM3D.node_weight`). With
``symmetry=False`` the face ``z = lo`` is an ordinary box wall.

One step of length ``dt``:

1. Weights ``w`` of the 27 nodes around each particle (quadratic B-splines, spacing ``dx``).
2. P2G: node mass ``sum w m`` and momentum ``sum w (m v + (m C - dt V sigma 4/dx^2)(x_i -
   x_p))`` with ``V = V0 J`` the current volume and ``sigma`` the Cauchy stress; then the fold
   about the symmetry plane.
3. Grid: velocity = momentum / mass, ``- dt g e_y``, the optional damping factor
   ``exp(-damping dt)``; contact with rigid ``bodies`` (before the walls); the box walls
   (``slip``: the velocity component into a wall zeroed; ``sticky``: every component on a wall
   node); ``v_z = 0`` on the symmetry plane; the ghost nodes mirrored. The walls' grid impulse
   gives :attr:`ReferenceMPM3D.wall_force`.
4. G2P: ``v_p = sum w v_i``, ``C_p = 4/dx^2 sum w v_i (x_i - x_p)^T``, ``x_p += dt v_p``.
5. ``F_e <- (I + dt C) F_e``, ``J <- det(I + dt C) J`` and the return mapping
   (:func:`elastic_update`: :func:`~terramech.continuum.return_mapping` on the principal
   stretches of ``F_e``).

Everything is per half domain: masses [kg], forces [N] (no "per metre" as in 2D). The step is
the 2D reference's own code (``continuum/_mpm_core.py``, dimension-generic); this module adds
the symmetry plane's fold and mirror and the 3D return mapping.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from terramech.continuum._mpm_core import _GridMPM, geostatic_strains, grid_nodes
from terramech.continuum.constitutive import (
    DruckerPrager,
    DruckerPragerCap,
    ReturnResult,
    return_mapping,
)

__all__ = ["ReferenceMPM3D", "elastic_update"]

Array = NDArray[np.float64]
Model = DruckerPrager | DruckerPragerCap

#: The reflection about the symmetry plane z = const, applied to vectors.
_FLIP = np.array([1.0, 1.0, -1.0])


def elastic_update(
    model: Model, Fe_trial: Array, J: Array, eps_vp: Array
) -> tuple[Array, Array, ReturnResult]:
    """Return-map 3D trial elastic deformation gradients (Hencky, principal space).

    The 3D case of :func:`terramech.continuum.update_stress`, from the eigen-decomposition
    of the left Cauchy-Green tensor ``b = F_e* F_e*^T = U diag(lambda) U^T`` (in place of
    the SVD of ``F_e*``: the same principal directions, about half the cost in numpy):
    principal log strains ``eps = ln(lambda) / 2``, the return of
    :func:`~terramech.continuum.return_mapping`, then
    ``F_e = U diag(exp(eps_new - eps)) U^T F_e*`` and ``sigma = U diag(sigma_i) U^T``.

    Parameters
    ----------
    model : DruckerPrager or DruckerPragerCap
        The soil.
    Fe_trial : ndarray (n, 3, 3)
        Trial elastic deformation gradients [-].
    J : ndarray (n,)
        Total volume ratios det F [-].
    eps_vp : ndarray (n,)
        Plastic volumetric strains before the step, compaction positive [-].

    Returns
    -------
    Fe : ndarray (n, 3, 3)
        Returned elastic deformation gradients [-].
    sigma : ndarray (n, 3, 3)
        Cauchy stresses, tension positive [Pa].
    result : ReturnResult
        The principal values of the return.

    Examples
    --------
    >>> from terramech.continuum import DruckerPrager, update_stress
    >>> soil = DruckerPrager(youngs_modulus=1e6, poisson_ratio=0.3, friction_angle=30.0)
    >>> F = np.eye(3) + np.random.default_rng(0).normal(0.0, 0.05, (4, 3, 3))
    >>> Fe, sigma, res = elastic_update(soil, F, np.linalg.det(F), np.zeros(4))
    >>> _, sigma_svd, _, _ = update_stress(soil, F, np.linalg.det(F), np.zeros(4))
    >>> bool(np.abs(sigma - sigma_svd).max() < 1e-9 * np.abs(sigma).max())
    True
    """
    b = Fe_trial @ np.swapaxes(Fe_trial, 1, 2)
    lam, U = np.linalg.eigh(b)
    e = 0.5 * np.log(lam)
    res = return_mapping(model, e, J, eps_vp)
    Ut = np.swapaxes(U, 1, 2)
    Fe = U @ (np.exp(res.strain - e)[:, :, None] * Ut) @ Fe_trial
    sigma = U @ (res.stress[:, :, None] * Ut)
    return Fe, sigma, res


@dataclass
class ReferenceMPM3D(_GridMPM):
    """3D MLS-MPM soil in a rigid box with an optional symmetry plane, pure numpy.

    Parameters
    ----------
    model : DruckerPrager or DruckerPragerCap
        The soil's constitutive model.
    density : float
        Initial mass density [kg m^-3].
    box : tuple of float
        Inner length (x), height (y) and width (z) of the rigid box [m]; the soil starts at
        its floor, at the ``x = lo`` end wall and at the ``z = lo`` face (the symmetry plane).
    dx : float
        Grid spacing [m].
    soil_size : tuple of float
        Length, height and width of the initial soil block [m], placed at the box's
        ``(lo, lo, lo)`` corner (each may equal the box's).
    particles_per_cell : int
        Particles per cell per direction [-] (2 gives 8 per cell).
    gravity : float
        Downward (``-y``) gravitational acceleration [m s^-2].
    walls : {"slip", "sticky"}
        The box walls: both end walls (x), the floor and the top (y), the far side wall
        ``z = lo + box[2]``, and the near one where ``symmetry`` is off.
    symmetry : bool
        The face ``z = lo`` is a symmetry plane (mirror ghost nodes; ``v_z = 0`` on it), so the
        box holds half of a problem symmetric about it; False makes it a box wall.
    k0 : float or None
        Coefficient of lateral earth pressure [-] for a geostatic initial stress
        ``sigma_yy = -rho g (H - y)``, ``sigma_xx = sigma_zz = k0 sigma_yy``; None starts
        stress free.
    cfl : float
        Time step as a fraction of ``dx / c`` with ``c = sqrt((K + 4/3 mu) / rho)`` [-].
    damping : float
        Global velocity damping rate [s^-1] (0 for none).
    bodies : list
        Rigid bodies coupled through the grid, each with a method
        ``contact(sim, grid_mass, grid_velocity, nodes)`` that projects the node velocities
        [m s^-1] in place after gravity and damping and before the walls (see
        :class:`terramech.continuum.wheel3d.RigidWheel3D`); it must skip nodes whose
        :attr:`node_weight` is 0 (the ghosts) and weight its forces by it.

    Attributes
    ----------
    wall_force : ndarray (3,)
        Force the box walls exerted on the soil in the last step, from the grid impulses of
        the wall projection, for the half domain [N] (the symmetry plane is not a wall).
    grid_mass : float
        Total grid mass of the last step, nodes weighted by :attr:`node_weight` [kg]
        (equals :meth:`total_mass`: the B-spline weights partition unity).
    node_weight : ndarray (nn,)
        Share of each grid node that belongs to the simulated half [-]: 1, 1/2 on the
        symmetry plane, 0 for the ghost nodes beyond it (all 1 without symmetry).

    Examples
    --------
    >>> from terramech.continuum import DruckerPrager
    >>> soil = DruckerPrager(youngs_modulus=326e3, poisson_ratio=0.0, friction_angle=40.0)
    >>> sim = ReferenceMPM3D(soil, density=1255.0, box=(0.2, 0.3, 0.1), dx=0.05,
    ...                      soil_size=(0.2, 0.2, 0.1), gravity=0.0)
    >>> sim.n_particles, round(sim.total_mass(), 3)
    (256, 5.02)
    >>> sim.step(); round(sim.grid_mass, 3)
    5.02
    """

    symmetry: bool = True
    k0: float | None = None
    cfl: float = 0.4
    damping: float = 0.0
    bodies: list[Any] = field(default_factory=list)
    time: float = field(init=False, default=0.0)
    wall_force: Array = field(init=False, repr=False)
    grid_mass: float = field(init=False, default=0.0)

    pad: int = field(init=False, default=3)

    def __post_init__(self) -> None:
        self._setup(tuple(self.box), tuple(self.soil_size), dim=3)
        self.nodes = grid_nodes(self.grid_shape, self.dx)
        kk = np.arange(self.nx * self.ny * self.nz) % self.nz
        self.node_weight = np.ones(self.nx * self.ny * self.nz)
        if self.symmetry:
            self.node_weight[kk < self.pad] = 0.0
            self.node_weight[kk == self.pad] = 0.5
        if self.k0 is not None:
            self._geostatic(self.soil_size[1])

    # ------------------------------------------------------------------ set-up
    def _geostatic(self, height: float) -> None:
        """Geostatic stress ``sigma_yy = -rho g depth``, ``sigma_xx = sigma_zz = k0 sigma_yy``."""
        depth = self.lo + height - self.x[:, 1]
        k0 = float(self.k0 if self.k0 is not None else 0.0)
        s, e = geostatic_strains(depth, self.density, self.gravity, k0, self.model)
        for a in range(3):
            self.Fe[:, a, a] = np.exp(e[:, a])
            self.sigma[:, a, a] = s[:, a]
        self.J = np.exp(e.sum(axis=1))

    # ------------------------------------------------------------------ stepping

    def _mirror(self, gv: Array) -> None:
        """Set the ghost nodes to the reflected velocities of their mirror nodes."""
        P = self.pad
        v3 = gv.reshape(self.nx, self.ny, self.nz, 3)
        v3[:, :, P - 1 :: -1] = v3[:, :, P + 1 : 2 * P + 1] * _FLIP

    # ------------------------------------------------------------------ hooks of the step
    def _nodes(self) -> Array:
        return self.nodes

    def _fold(self, gm: Array, gp: Array) -> None:
        """Fold the ghost nodes' mass and reflected momentum onto their mirror nodes."""
        if not self.symmetry:
            return
        P = self.pad
        m3 = gm.reshape(self.nx, self.ny, self.nz)
        p3 = gp.reshape(self.nx, self.ny, self.nz, 3)
        ghost, real = slice(P - 1, None, -1), slice(P + 1, 2 * P + 1)
        m3[:, :, real] += m3[:, :, ghost]
        p3[:, :, real] += p3[:, :, ghost] * _FLIP
        m3[:, :, P] *= 2.0
        p3[:, :, P, :2] *= 2.0
        p3[:, :, P, 2] = 0.0
        m3[:, :, ghost] = m3[:, :, real]

    def _node_weight(self) -> Array:
        return self.node_weight

    def _wall_masks(self, nodes: Array, eps: float) -> tuple[list[Any], list[Any]]:
        low, high = super()._wall_masks(nodes, eps)
        if self.symmetry:
            low[2] = np.zeros(nodes.shape[0], dtype=bool)  # the plane is not a box wall
        return low, high

    def _after_walls(self, gv: Array, nodes: Array, eps: float) -> None:
        if self.symmetry:
            gv[nodes[:, 2] <= self.lo + eps, 2] = 0.0  # the plane: v_z = 0, tangential free
            self._mirror(gv)

    def _return_map(self, Fe_trial: Array) -> ReturnResult:
        """Full 3D Hencky return (:func:`elastic_update`)."""
        self.Fe, self.sigma, res = elastic_update(self.model, Fe_trial, self.J, self.eps_vp)
        return res
