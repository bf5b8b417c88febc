"""A small 2D plane-strain explicit MLS-MPM in plain vectorised numpy (the reference).

Moving least squares MPM (Hu et al. 2018) with APIC transfers (Jiang et al. 2015) and
quadratic B-spline weights on a dense regular grid, written the plain way: particle-to-grid
scatter with :func:`numpy.bincount`, one particle loop per stage as array operations. It is the
"reference MPM written the plain way": later stages check their fast kernels
against it and time them against it. Rigid bodies (the wheel of
:mod:`terramech.continuum.wheel`) couple in through grid-node contact in step 3. The step
is written once for 2D and 3D (``continuum/_mpm_core.py``, the dimension the last array axis):
:class:`~terramech.continuum.ReferenceMPM3D` runs the same code with its own return mapping.

One step of length ``dt``:

1. Weights ``w`` of the 3 x 3 nodes around each particle (quadratic B-splines, spacing dx).
2. P2G: node mass ``sum w m`` and momentum ``sum w (m v + (m C - dt V sigma 4/dx^2) (x_i - x_p))``,
   with ``V = V0 J`` the current volume and ``sigma`` the Cauchy stress (``4/dx^2`` is the
   inverse of the quadratic B-spline's inertia tensor ``dx^2/4``).
3. Grid: velocity = momentum / mass, plus ``dt g``; walls of the box: ``sticky`` (all
   components zero) or ``slip`` (the normal component into the wall zeroed); optional
   global viscous damping ``v *= exp(-damping dt)`` for quasi-static settling. Contact with
   rigid ``bodies`` is projected before the walls; the walls' grid impulses give
   :attr:`wall_force`.
4. G2P: ``v_p = sum w v_i``, ``C_p = 4/dx^2 sum w v_i (x_i - x_p)^T``, ``x_p += dt v_p``.
5. ``F_e <- (I + dt C) F_e``, ``J <- det(I + dt C) J``, and the return mapping of
   :func:`terramech.continuum.update_stress` (Cauchy stress, hardening variable).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from terramech.continuum._mpm_core import _GridMPM, geostatic_strains
from terramech.continuum.constitutive import ReturnResult, update_stress

__all__ = ["ReferenceMPM"]

Array = NDArray[np.float64]


@dataclass
class ReferenceMPM(_GridMPM):
    """2D plane-strain MLS-MPM soil in a rigid box, pure numpy.

    Parameters
    ----------
    model : DruckerPrager or DruckerPragerCap
        The soil's constitutive model.
    density : float
        Initial mass density [kg m^-3].
    box : tuple of float
        Inner width and height of the rigid box [m]; the soil starts at its floor.
    dx : float
        Grid spacing [m].
    soil_size : tuple of float
        Width and height of the initial soil block [m], placed at the box's lower left
        corner (width may equal the box width).
    particles_per_cell : int
        Particles per cell per direction [-] (2 gives 4 per cell).
    gravity : float
        Downward gravitational acceleration [m s^-2].
    walls : {"slip", "sticky"}
        Side walls and floor.
    k0 : float or None
        Coefficient of lateral earth pressure [-] for a geostatic initial stress
        ``sigma_v = -rho g (H - y)``, ``sigma_h = k0 sigma_v`` (also out of plane); None
        starts stress free.
    cfl : float
        Time step as a fraction of ``dx / c`` with ``c = sqrt((K + 4/3 mu) / rho)`` [-].
    damping : float
        Global velocity damping rate [s^-1] (0 for none).
    bodies : list
        Rigid bodies coupled through the grid, each with a method
        ``contact(sim, grid_mass, grid_velocity, nodes)`` that projects the node velocities
        [m s^-1] in place after gravity and damping and before the walls (see
        :class:`terramech.continuum.wheel.RigidWheel`); empty for soil alone.

    Attributes
    ----------
    wall_force : ndarray (2,)
        Force the box walls exerted on the soil in the last step, from the grid impulses of
        the wall projection, per metre out of plane [N m^-1].
    grid_mass : float
        Total grid mass of the last step, per metre out of plane [kg m^-1] (equals
        :meth:`total_mass`: the B-spline weights partition unity).

    Examples
    --------
    >>> from terramech.continuum import DruckerPrager
    >>> soil = DruckerPrager(youngs_modulus=326e3, poisson_ratio=0.0, friction_angle=40.0)
    >>> sim = ReferenceMPM(soil, density=1255.0, box=(0.2, 0.3), dx=0.05,
    ...                    soil_size=(0.2, 0.2), gravity=0.0)
    >>> sim.n_particles, round(sim.total_mass(), 3)
    (64, 50.2)
    """

    k0: float | None = None
    cfl: float = 0.4
    damping: float = 0.0
    bodies: list[Any] = field(default_factory=list)
    time: float = field(init=False, default=0.0)
    wall_force: Array = field(init=False, repr=False)
    grid_mass: float = field(init=False, default=0.0)

    pad: int = field(init=False, default=3)

    #: The per-particle arrays (:meth:`keep_particles`): the core's and the out-of-plane ones.
    PARTICLE_ARRAYS = (*_GridMPM.PARTICLE_ARRAYS, "fe_zz", "sigma_zz")

    def __post_init__(self) -> None:
        self._setup(tuple(self.box), tuple(self.soil_size), dim=2)
        n = self.n_particles
        self.fe_zz = np.ones(n)
        self.sigma_zz = np.zeros(n)
        if self.k0 is not None:
            self._geostatic(self.soil_size[1])

    # ------------------------------------------------------------------ set-up
    def _geostatic(self, height: float) -> None:
        """Geostatic stress ``sigma_v = -rho g depth``, ``sigma_h = sigma_zz = k0 sigma_v``."""
        depth = self.lo + height - self.x[:, 1]
        k0 = float(self.k0 if self.k0 is not None else 0.0)
        s, e = geostatic_strains(depth, self.density, self.gravity, k0, self.model)
        self.Fe[:, 0, 0] = np.exp(e[:, 0])
        self.Fe[:, 1, 1] = np.exp(e[:, 1])
        self.fe_zz = np.exp(e[:, 2])
        self.J = self.Fe[:, 0, 0] * self.Fe[:, 1, 1] * self.fe_zz
        self.sigma[:, 0, 0], self.sigma[:, 1, 1], self.sigma_zz = s[:, 0], s[:, 1], s[:, 2]
        # the cap starts where the hardening table starts (eps_vp = 0); a geostatic state
        # outside that cap compacts onto it in the first steps

    # ------------------------------------------------------------------ stepping
    def _return_map(self, Fe_trial: Array) -> ReturnResult:
        """Plane-strain return (:func:`~terramech.continuum.update_stress`, with ``fe_zz``)."""
        self.Fe, self.sigma, zz, res = update_stress(
            self.model, Fe_trial, self.J, self.eps_vp, self.fe_zz
        )
        assert zz is not None
        self.fe_zz = zz
        self.sigma_zz = res.stress[:, 2]
        return res
