"""A rigid wheel with side faces at prescribed slip on 3D half-domain MPM soil.

The 3D counterpart of :mod:`terramech.continuum.wheel`, on the half domain of
:class:`~terramech.continuum.mpm3d.ReferenceMPM3D` (or its Warp port
:class:`~terramech.continuum.fast3d.WarpMPM3D`): the wheel is centred on the symmetry plane
``z = 0`` and **only its half ``z`` in ``[0, b/2]`` is simulated** — a rigid cylinder of radius
``R`` with its axis along ``z``, a curved rim and one flat side face ``z = b/2``. Axes as in 2D:
``x`` travel, ``y`` up, ``z`` across the wheel.

**Every force and torque of the histories is the half wheel's** (as the CEL paper reports its
0.85 kN, "for one-half of the rigid wheel"); the half wheel carries half the load,
``W(t) / 2``, and has half the mass. The whole wheel's values are twice these:
:func:`wheel_traction_curve_3d` builds its :class:`~terramech.TractionCurve` from ``2 x``
the half-wheel steady state.

Kinematics, schedule and free vertical degree of freedom are the 2D wheel's
(:class:`~terramech.continuum.wheel.RigidWheel`, whose schedule :class:`RigidWheel3D`
inherits): ASAE S296 slip ``Omega = V / (R (1 - s))``, settle / load ramp / hold / speed ramp
/ roll with ABAQUS's SMOOTH STEP, ``(m/2) dv_y/dt = F_y - W(t)/2`` integrated with the MPM
step, damped with the soil while ``load_damping`` is on.

Contact (grid-node projection with Coulomb friction)
----------------------------------------------------
The half wheel is the level set ``phi = max(r - R, z - z_f)`` with ``r = |(x, y) - c|`` the
distance from the axle and ``z_f = b/2`` the side face (in grid coordinates: the symmetry
plane's ``z`` plus ``b/2``). A grid node with mass on the simulated side (node weight > 0) is in
contact when it lies **inside** the half wheel (``r < R`` and ``z < z_f``) or in the
**half-cell layer just outside the face** (``r < R`` and ``z_f <= z < z_f + dx/2``); its
outward normal is the gradient of the nearer surface:

- **rim** where ``R - r <= z_f - z``: ``n = ((x, y) - c) / r``, radial, in the ``x-y`` plane;
- **side face** where ``z_f - z < R - r`` (every node of the outer layer): ``n = +e_z``.

Inside the body this is the rim's 2D rule with the face added the same way (a node projected
on the surface it is nearest to). The nearest-surface choice matters: the nodes inside the disc
just behind the face get their mass from the soil *beside* the wheel, and the radial rim
normal there would act on that soil through the wheel's flat side (stopping its vertical
motion); with the face normal only its motion into the face is stopped. The outer layer makes
the node plane nearest the face always take part, wherever the face falls between node
planes: with inside nodes alone, a face lying on a node plane would leave its nearest contact
nodes a whole ``dx`` inside, where the soil beside the face hardly reaches them (in the test of
a sunk wheel the face then carried 0.5 % of the at-rest lateral pressure, against 38 % with
the layer). As for the rim, the soil stops within about ``dx`` of the face.

At a contact node with wheel velocity ``v_w = (V + Omega r_y, v_y - Omega r_x, 0)`` (a
rigid-body velocity: the same formula on rim and face) and relative velocity ``v_r = v_i -
v_w``, ``v_n = v_r . n``: where ``v_n < 0`` (approaching) the normal part is removed and the
tangential part ``v_t = v_r - v_n n`` is reduced by Coulomb friction, ``v_t <- v_t max(0, 1 -
mu |v_n| / |v_t|)``, the same ``mu`` on both surfaces; separating nodes stay free. Forces on
the wheel, per node, ``F_n = w_i m_i v_n n / dt`` and ``F_t = -w_i m_i (v_t' - v_t) / dt`` with
``w_i`` the node weight (1/2 on the symmetry plane, whose node mass is both halves').
Rim normals pass through the axle and face normals are parallel to it, so a frictionless wheel
carries no torque. The rim may use the 2D wheel's regularised friction instead
(``friction_law="regularised"``: ``mu (1 - exp(-|j| / K_j))`` with the interface slip ``j`` at
the node's angle, :mod:`terramech.continuum.contact`); the side face stays Coulomb (the
interface-slip kinematics are the rim's).

Histories (:data:`HISTORY_UNITS_3D`, half wheel): the 2D names and meanings
(:data:`~terramech.continuum.wheel.HISTORY_UNITS`: ``vertical_force``, ``net_traction``,
``torque`` in the rolling sense, ``sinkage``, the horizontal normal and tangential parts split
by sign — the CEL paper's soil-strength-driving, friction-driving and motion resistance —,
``contact_length`` over the rim nodes, ``floor_force``), plus ``normal_z`` (the face's
normal force, ``< 0``: the soil beside the wheel pushes it towards the plane),
``tangential_z``, ``side_tangential_x`` (the face's share of ``tangential_x``) and
``side_contact_nodes``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any, ClassVar, Literal

import numpy as np
from numpy.typing import NDArray

from terramech._validation import check_range
from terramech.continuum.wheel import (
    HISTORY_UNITS,
    RigidWheel,
    RimDistributions,
    WheelRun,
    _curve,
    _simulate,
)
from terramech.curve import TractionCurve
from terramech.errors import ParameterError
from terramech.kinematics import check_slip

__all__ = [
    "HISTORY_UNITS_3D",
    "RigidWheel3D",
    "simulate_wheel_3d",
    "wheel_traction_curve_3d",
]

Array = NDArray[np.float64]

#: Per-step history columns of the 3D half wheel and their units: the 2D columns (same
#: meanings, half-wheel values) and the side face's.
HISTORY_UNITS_3D: dict[str, str] = {
    **HISTORY_UNITS,
    "normal_z": "N",
    "tangential_z": "N",
    "side_tangential_x": "N",
    "side_contact_nodes": "-",
}


@dataclass
class RigidWheel3D(RigidWheel):
    """A rigid cylinder (half wheel: rim and one side face) at prescribed slip on 3D soil.

    Add it to :attr:`ReferenceMPM3D.bodies <terramech.continuum.mpm3d.ReferenceMPM3D>`; the
    simulation calls :meth:`contact` in every grid update. The parameters are
    :class:`~terramech.continuum.wheel.RigidWheel`'s, read for the whole wheel (``load``,
    ``mass``, ``width``); the simulated half carries ``load / 2`` with mass ``mass / 2``, and
    **every force in** :meth:`history` **and** :attr:`nodes` **is the half wheel's** [N].

    Parameters
    ----------
    radius, width, load, slip, speed, friction, center, surface, mass
        As for :class:`~terramech.continuum.wheel.RigidWheel`: radius R [m], the whole
        wheel's width b [m], load on the whole wheel [N], S296 slip [-], speed [m s^-1],
        Coulomb coefficient of rim and face [-], axle position (x, y) [m] and undeformed
        surface height [m] in grid coordinates, whole-wheel mass [kg] (None: load / 9.81).
    settle_time, load_time, hold_time, speed_time : float
        The schedule's phases [s].
    plane : float
        ``z`` of the symmetry plane [m] in grid coordinates (the simulation's ``lo``); the
        half wheel occupies ``z`` in ``[plane, plane + b/2]``.

    Examples
    --------
    >>> w = RigidWheel3D(radius=0.3, width=0.2, load=1000.0, slip=0.2, speed=0.1,
    ...                  friction=0.4, center=(0.5, 0.6), surface=0.3, plane=0.15)
    >>> round(w.angular_speed_at(10.0), 4), w.face, w.half_load_at(10.0)
    (0.4167, 0.25, 500.0)
    """

    plane: float = 0.0

    DIMENSION: ClassVar[int] = 3
    HISTORY: ClassVar[dict[str, str]] = HISTORY_UNITS_3D

    def __post_init__(self) -> None:
        super().__post_init__()
        check_range("plane", self.plane, unit="m")

    @property
    def face(self) -> float:
        """``z`` of the side face, ``plane + width / 2`` [m] (grid coordinates)."""
        return float(self.plane + 0.5 * self.width)

    def half_load_at(self, t: float) -> float:
        """Load on the simulated half wheel, ``W(t) / 2`` [N], at time ``t`` [s]."""
        return 0.5 * self.load_at(t)

    # ------------------------------------------------------------------ coupling
    def contact(self, sim: Any, gm: Array, gv: Array, nodes: Array) -> None:
        """Project the grid velocities on the half wheel and advance it by one step.

        Parameters
        ----------
        sim : ReferenceMPM3D
            The simulation (``time`` [s] at the start of the step, ``dt`` [s], ``damping``
            [s^-1], ``node_weight`` [-]).
        gm : ndarray (nn,)
            Grid node masses [kg].
        gv : ndarray (nn, 3)
            Grid node velocities [m s^-1], projected in place.
        nodes : ndarray (nn, 3)
            Grid node positions [m].
        """
        if nodes.shape[1] != 3:
            raise ParameterError(
                f"RigidWheel3D needs a 3D simulation (ReferenceMPM3D), got {nodes.shape[1]}D "
                "nodes; use continuum.wheel.RigidWheel in 2D"
            )
        r = nodes[:, :2] - self.c
        dist = np.hypot(r[:, 0], r[:, 1])
        depth_rim = self.radius - dist
        depth_face = self.face - nodes[:, 2]
        reach = (depth_rim > 0) & (depth_face > -0.5 * sim.dx)  # the half-cell layer too
        cand = np.flatnonzero((gm > 0) & (sim.node_weight > 0) & reach)
        face = depth_face[cand] < depth_rim[cand]
        rim = ~face & (dist[cand] > 0)
        cand, face = cand[face | rim], face[face | rim]
        rc = r[cand]
        n = np.zeros((cand.size, 3))
        n[~face, :2] = rc[~face] / dist[cand[~face], None]
        n[face, 2] = 1.0
        self._project(sim, gm, gv, nodes, cand, n, rc, face)

    def _friction(self, r: Array, face: NDArray[np.bool_] | None = None) -> Array:
        """Friction coefficient of each contact node [-]: the rim's law on the rim
        (:meth:`~terramech.continuum.wheel.RigidWheel.node_friction`, Coulomb or
        regularised), Coulomb's ``mu`` on the side face."""
        assert face is not None
        mu = np.full(len(face), float(self.friction))
        if np.any(~face):
            mu[~face] = self.node_friction(r[~face])
        return mu

    def distributions(self, t0: float, t1: float) -> RimDistributions:
        """Circumferential stress distributions on the rim, averaged over ``(t0, t1]``.

        As :meth:`RigidWheel.distributions
        <terramech.continuum.wheel.RigidWheel.distributions>`, for the simulated half of
        the rim: stresses are the half wheel's rim-node forces over the half rim's area
        ``(b/2) R dtheta`` (the side face's nodes are not binned), and the result's ``width``
        is ``b / 2``, so its ``horizontal_forces()`` are the half wheel's rim forces.

        Parameters
        ----------
        t0, t1 : float
            The window [s] (whole blocks of steps inside it).

        Returns
        -------
        RimDistributions
        """
        d = super().distributions(t0, t1)
        return replace(
            d,
            pressure=2.0 * d.pressure,
            shear_stress=2.0 * d.shear_stress,
            normal_x_stress=2.0 * d.normal_x_stress,
            tangential_x_stress=2.0 * d.tangential_x_stress,
            width=0.5 * float(self.width),
        )


def simulate_wheel_3d(
    material: str | Mapping[str, Any],
    *,
    load: float,
    slip: float,
    kind: Literal["cap", "drucker-prager"] = "cap",
    beta_policy: Literal["raw", "plane-strain"] = "raw",
    radius: float = 0.686,
    width: float = 0.3048,
    speed: float = 0.15,
    friction: float | None = None,
    dx: float = 0.02,
    bed: tuple[float, float] | None = None,
    side_margin: float = 0.3,
    headroom: float = 0.2,
    roll_distance: float = 0.8,
    start: float | None = None,
    settle_time: float = 0.15,
    load_time: float = 0.5,
    hold_time: float = 0.0,
    speed_time: float = 0.2,
    mass: float | None = None,
    particles_per_cell: int = 2,
    k0: float | None = None,
    cfl: float = 0.4,
    load_damping: float = 0.0,
    walls: Literal["slip", "sticky"] = "sticky",
    friction_law: Literal["coulomb", "regularised"] = "coulomb",
    slip_modulus: float = 0.025,
    solver: Literal["reference", "warp", "auto"] = "reference",
    threads: int | None = None,
    device: str = "cpu",
    progress: Callable[[float, float], Any] | None = None,
) -> WheelRun:
    """Roll a rigid wheel over a 3D half-domain soil bin at prescribed slip (numpy or Warp MPM).

    The bin is ``bed[0]`` long, ``bed[1]`` deep and ``width / 2 + side_margin`` wide from the
    symmetry plane through the wheel's centre; the far side wall, both end walls and the floor
    are the box walls. Forces in the result are the **half wheel's** (see
    :mod:`terramech.continuum.wheel3d`).

    Parameters
    ----------
    material : str or mapping
        Catalogue material id or record (SI units): density, rim friction, K0, soil model.
    load : float
        Vertical load on the whole wheel [N] (the simulated half carries ``load / 2``).
    slip : float
        ASAE S296 travel reduction [-] (the CEL paper's SAE slip xi is ``s = xi / (1 + xi)``).
    kind : {"cap", "drucker-prager"}
        Soil model.
    beta_policy : {"raw", "plane-strain"}
        ``"raw"`` (the default, and what a 3D run wants: the plane-strain trap of the 2D
        model does not arise in 3D) or the 2D mapping, for comparisons.
    radius, width : float
        Wheel radius and (whole) width [m]; defaults are Block's wheel (0.686 m, 0.3048 m).
    friction : float or None
        Rim and side-face friction coefficient [-]; None takes the material's
        ``rim_friction``.
    bed : tuple of float or None
        Soil bin length and depth [m]; None takes
        :func:`~terramech.continuum.wheel.default_bed` (as in 2D).
    side_margin : float
        Soil beside the wheel, from its side face to the far side wall [m].
    roll_distance : float
        Distance rolled at constant speed after the ramps [m]: 0.8 m by default (a 3D run
        at dx 20 mm takes about half an hour; not steady in general, unlike 2D's 2 m).
    speed, dx, headroom, start, mass, particles_per_cell, k0, cfl, load_damping
        As for :func:`~terramech.continuum.wheel.simulate_wheel`: speed [m s^-1], grid
        spacing [m], empty grid above the soil [m], initial axle x [m], whole-wheel mass
        [kg], particles per cell per direction [-], K0 [-], time-step fraction [-], damping
        of the loading phases [s^-1].
    settle_time, load_time, hold_time, speed_time : float
        The schedule's phases [s] (see :class:`~terramech.continuum.wheel.RigidWheel`).
    walls : {"slip", "sticky"}
        The box walls other than the symmetry plane: fixed (``"sticky"``, the default, as the
        CEL paper fixed them) or frictionless (``"slip"``).
    friction_law, slip_modulus : str, float
        Rim friction as in 2D (Coulomb or regularised, :mod:`terramech.continuum.contact`)
        and its K_j [m]; the side face is always Coulomb.
    solver : {"reference", "warp", "auto"}
        ``"reference"``: :class:`~terramech.continuum.mpm3d.ReferenceMPM3D` (numpy);
        ``"warp"``: :class:`~terramech.continuum.fast3d.WarpMPM3D` (needs ``warp-lang``);
        ``"auto"``: Warp where it imports and takes the soil model, else the reference
        (``parameters["solver"]`` says which ran).
    threads, device : int or None, str
        Warp only: host threads on the CPU (None: every core) and the Warp device.
    progress : callable or None
        ``progress(t, t_end)`` [s], at the start, every ``n_steps / 400`` steps and the end.

    Returns
    -------
    WheelRun
        Half-wheel histories (:data:`HISTORY_UNITS_3D`) and the steady state over the
        second half of the roll; ``parameters["dimension"] = 3``.

    Warns
    -----
    FarWallWarning
        If the roll ends with the axle less than
        :data:`~terramech.continuum.wheel.FAR_WALL_CLEARANCE` radii from the far wall.

    Examples
    --------
    >>> run = simulate_wheel_3d("norfolk-sandy-loam", load=400.0, slip=0.2,
    ...     kind="drucker-prager", radius=0.15, width=0.2, speed=1.0, dx=0.05,
    ...     bed=(0.5, 0.1), side_margin=0.1, headroom=0.1, roll_distance=0.05,
    ...     settle_time=0.01, load_time=0.03, speed_time=0.01)
    >>> run.parameters["dimension"], "normal_z" in run.history
    (3, True)
    """
    return _simulate(dict(locals()), three_d=True)  # the call's arguments


def wheel_traction_curve_3d(
    material: str | Mapping[str, Any],
    *,
    load: float,
    slips: Sequence[float],
    **options: Any,
) -> TractionCurve:
    """A :class:`~terramech.TractionCurve` of the whole wheel from one 3D run per slip.

    Parameters
    ----------
    material : str or mapping
        Catalogue material id or record.
    load : float
        Vertical load on the whole wheel [N].
    slips : sequence of float
        ASAE S296 travel reductions to simulate [-].
    **options
        Further keywords of :func:`simulate_wheel_3d` (radius [m], width [m], dx [m], ...).

    Returns
    -------
    TractionCurve
        Model ``"continuum-3d"``: steady-state means over the second half of each roll for
        the **whole wheel, twice the simulated half wheel's** forces and torque (sinkage and
        contact length as simulated). Gross traction ``T / R``, motion resistance
        ``GT - NT`` (S296); the CEL paper's split, the side faces' normal force and the standard
        errors (also doubled) in ``extras``. Zero condition: the wheel radius.
    """
    s = np.asarray([float(check_slip(v)) for v in slips], dtype=float)
    runs = [simulate_wheel_3d(material, load=load, slip=float(v), **options) for v in s]
    stats = [r.steady_state() for r in runs]
    more = {"side_face_normal_force": -2.0 * np.array([st["normal_z"][0] for st in stats])}
    notes = (
        "3D half domain with a symmetry plane: forces are twice the simulated half wheel's",
        "side-face normal force: the soil's push on both flat faces, summed as magnitudes",
        "pure Coulomb rim contact: net traction depends little on slip once the rim "
        "slides over the whole contact",
    )
    return _curve("continuum-3d", s, load, runs, stats, 2.0, more, notes)
