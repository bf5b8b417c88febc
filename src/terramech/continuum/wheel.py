"""A rigid wheel at prescribed slip on 2D plane-strain MPM soil (the numpy reference).

The wheel is an analytic rigid circle (level set ``phi(x) = |x - c| - R``) coupled to the soil of
a :class:`~terramech.continuum.ReferenceMPM` through **grid-node contact** (the rigid-body
coupling of MLS-MPM, Hu et al. 2018), applied in the grid update after gravity and before the
box walls. Everything in 2D is **per metre out of plane**; the wheel's forces are the per-metre
values times its width ``b`` (a plane-strain wheel of width ``b``: no side faces, no edge flow).

Kinematics (S296 slip)
----------------------
The wheel centre moves forward (+x) at the prescribed speed ``V(t)`` and turns in the rolling
sense (clockwise, ``omega_z = -Omega``) at ``Omega(t) = V(t) / (R (1 - s))`` with ``s`` the
ASAE S296 travel reduction ``s = 1 - V / (Omega R)`` and the wheel radius ``R`` as the zero
condition (a locked wheel is ``s = -inf``, ``Omega = 0``). The CEL paper's Equation 1 is the SAE
slip ``xi = (Omega R - V) / V = s / (1 - s)``; convert a value of the CEL paper with
:func:`terramech.kinematics.travel_reduction_from_longitudinal_slip` (``xi = 0.23`` is
``s = 0.187``). The CEL paper says it set its speeds to match Block's (1991) slips, and Table 2's
11.1 % and 23 % are Block's values; whether those are S296 or SAE is stage 4's question.

The centre's vertical position is a **free degree of freedom**: with wheel mass ``m`` (per metre
``m / b``), load ``W(t)`` (per metre ``W / b``, the wheel's own weight included, as in the
CEL paper) and contact force ``F`` from the soil,
``m/b dv_y/dt = F_y - W(t)/b``, integrated explicitly (symplectic Euler) with the MPM step;
the sinkage is an output. Gravity acts on the soil only. While the simulation's global damping
is on (``load_damping`` of :func:`simulate_wheel`, loading phases only) it damps ``v_y`` at the
same rate.

Schedule (smooth ramps from rest)
---------------------------------
``settle`` (soil alone under gravity, the wheel resting on the surface without load), ``load``
ramp ``W(t) = W S((t - t_1) / T_load)``, ``hold`` (full load, at rest), ``speed`` ramp
``V(t) = V S(...)``, then the roll at constant ``V`` over ``roll_distance``. ``S`` is ABAQUS's
SMOOTH STEP ``S(tau) = tau^3 (10 - 15 tau + 6 tau^2)`` (zero first and second derivatives at
both ends). ``Omega`` follows ``V`` so the slip is constant from the first movement.

Contact (grid-node projection with Coulomb friction)
----------------------------------------------------
At every grid node ``i`` with mass ``m_i > 0`` inside the circle (``phi(x_i) < 0``) with outward
normal ``n = (x_i - c) / |x_i - c|``, wheel surface velocity ``v_w = (V + Omega r_y, v_y - Omega
r_x)`` (``r = x_i - c``) and relative velocity ``v_r = v_i - v_w``, ``v_n = v_r . n``:
if ``v_n < 0`` (approaching) the normal part is removed and the tangential part
``v_t = v_r - v_n n`` is reduced by Coulomb friction,
``v_t <- v_t max(0, 1 - mu |v_n| / |v_t|)`` (sticking when ``|v_t| <= mu |v_n|``); separating
nodes are left free. The impulse on the soil is ``m_i (v_i' - v_i)``; the **force on the
wheel** is its negative over ``dt``, split per node into a **normal** part
``F_n = m_i v_n n / dt`` (compressive: it points into the wheel) and a **tangential** part
``F_t = -m_i (v_t' - v_t) / dt`` (the friction, at most ``mu |F_n|``). Normal forces pass
through the centre, so a frictionless wheel (``mu = 0``) carries no torque.

Outputs, each step (per metre; :meth:`RigidWheel.history` scales by ``b``): vertical force
``F_y``, net traction ``NT = F_x`` (the soil's horizontal force on the wheel, positive forward),
axle torque ``T = sum (r_x F_y - r_y F_x)`` (the contact torque about the axle, which the axle
balances; positive in the rolling sense, so ``T > 0`` drives), sinkage
``z = y_surface - (y_c - R)`` and the horizontal parts of the normal and tangential forces split
by sign: ``normal_forward`` + ``tangential_forward`` drive the wheel (the CEL paper's
soil-strength-driving and friction-driving), ``normal_backward`` + ``tangential_backward`` are
the CEL paper's motion resistance; the last step's per-node forces are in :attr:`RigidWheel.nodes`
for the circumferential distributions.

Regularised rim friction (``friction_law="regularised"``)
--------------------------------------------------------
The Coulomb limit ``mu |v_n|`` above becomes ``mu_eff |v_n|`` per node, with
``mu_eff = mu (1 - exp(-|j| / K_j))`` and ``j`` the slip displacement of the soil against the
rim since it entered the contact, from the steady rolling kinematics at the node's angle with
the entry angle of the previous step's front-most contact node (Wong's rim shear
displacement; :mod:`terramech.continuum.contact` has the formulas and the reasons).
``K_j`` is ``slip_modulus``. The same arithmetic runs in the Warp grid kernel.

Distributions and steady state
------------------------------
Each step the wheel bins its per-node forces by angle from the bottom dead centre (normal
pressure, rim shear stress and the horizontal parts of both) and sums them in blocks of
steps, so :meth:`WheelRun.distributions` averages them over any window of whole blocks
(the CEL paper's Fig. 7). :meth:`WheelRun.steady_state` finds where the net traction becomes
stationary (MSER-5 truncation and a batch-means drift test, :func:`steady_window`) and
warns (:class:`SteadyStateWarning`) when it does not, and
(:class:`VerticalBalanceWarning`) when the mean vertical contact force there misses the load
by more than 1 % (a wheel still sinking, or bouncing on a soft soil).

Known limits: the grid contact acts at nodes, so the soil particles stop about ``dx`` short of
the rim (a gap of order ``dx`` that shrinks with ``dx``; sinkage converges with the grid);
pure Coulomb contact makes net traction almost independent of slip once the rim slides over
the whole contact (hence the regularised law).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from terramech import catalogue
from terramech._validation import check_range
from terramech.continuum.contact import (
    FRICTION_LAWS,
    NO_ENTRY,
    _mobilised,
    _slip_displacement,
    slip_coefficients,
)
from terramech.continuum.fast import WarpMPM, check_device
from terramech.continuum.materials import BetaPolicy, beta_calibration, material_model
from terramech.continuum.mpm_reference import ReferenceMPM
from terramech.curve import TractionCurve
from terramech.errors import ParameterError
from terramech.kinematics import ZeroCondition, check_slip, slip_index_from_travel_reduction

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = [
    "DEFAULT_BED_DEPTH",
    "DEFAULT_ROLL_DISTANCE",
    "FAR_WALL_CLEARANCE",
    "HISTORY_UNITS",
    "VERTICAL_BALANCE_RTOL",
    "FarWallWarning",
    "RigidWheel",
    "RimDistributions",
    "SteadyState",
    "SteadyStateWarning",
    "VerticalBalanceWarning",
    "WheelRun",
    "batch_mean",
    "default_bed",
    "mser_truncation",
    "simulate_wheel",
    "smooth_step",
    "steady_window",
    "wheel_traction_curve",
]

Array = NDArray[np.float64]

#: Per-step history columns and their units (whole-wheel values: per metre times the width).
HISTORY_UNITS: dict[str, str] = {
    "time": "s",
    "x": "m",
    "y": "m",
    "vertical_velocity": "m s^-1",
    "speed": "m s^-1",
    "angular_speed": "rad s^-1",
    "load": "N",
    "vertical_force": "N",
    "net_traction": "N",
    "torque": "N m",
    "sinkage": "m",
    "normal_x": "N",
    "normal_y": "N",
    "tangential_x": "N",
    "tangential_y": "N",
    "normal_forward": "N",
    "normal_backward": "N",
    "tangential_forward": "N",
    "tangential_backward": "N",
    "contact_length": "m",
    "contact_nodes": "-",
    "floor_force": "N",
}
_FLOOR = list(HISTORY_UNITS).index("floor_force")


def smooth_step(tau: ArrayLike) -> Array:
    """ABAQUS's SMOOTH STEP amplitude ``tau^3 (10 - 15 tau + 6 tau^2)``, clipped to [0, 1].

    Parameters
    ----------
    tau : array_like
        Normalised time of the ramp [-]; 0 before it, 1 after it.

    Returns
    -------
    ndarray
        The amplitude [-], with zero first and second derivatives at both ends.

    Examples
    --------
    >>> smooth_step([-1.0, 0.0, 0.5, 1.0, 2.0]).tolist()
    [0.0, 0.0, 0.5, 1.0, 1.0]
    """
    if isinstance(tau, float | int):  # the solvers' per-step calls: no array round trip
        x = min(max(float(tau), 0.0), 1.0)
        return np.asarray(x**3 * (10.0 - 15.0 * x + 6.0 * x * x))
    t = np.clip(np.asarray(tau, dtype=float), 0.0, 1.0)
    return np.asarray(t**3 * (10.0 - 15.0 * t + 6.0 * t * t))


@dataclass
class RigidWheel:
    """A rigid circular wheel at prescribed speed and slip, free to sink, on MPM soil.

    Add it to :attr:`ReferenceMPM.bodies <terramech.continuum.ReferenceMPM>`; the simulation
    calls :meth:`contact` in every grid update. See the module docstring for the formulas.

    Parameters
    ----------
    radius : float
        Wheel radius R [m] (also the slip's reference radius).
    width : float
        Wheel width b [m]; 2D per-metre forces are multiplied by it.
    load : float
        Vertical load W on the whole wheel, its own weight included [N].
    slip : float
        ASAE S296 travel reduction s = 1 - V / (Omega R) [-], s < 1; ``-inf`` locks the wheel.
    speed : float
        Forward speed V of the centre during the roll [m s^-1].
    friction : float
        Coulomb friction coefficient mu between rim and soil [-].
    center : tuple of float
        Initial centre (x, y) [m], grid coordinates (the soil starts at ``sim.lo``).
    surface : float
        Height of the undeformed soil surface [m], grid coordinates; sinkage is measured from it.
    mass : float or None
        Wheel mass m [kg] (inertia of the vertical degree of freedom); None takes
        ``W / 9.81``, the mass whose weight is the load.
    settle_time, load_time, hold_time, speed_time : float
        Durations [s] of the schedule's phases: soil settling, load ramp, hold at full load,
        speed ramp.
    friction_law : {"coulomb", "regularised"}
        Rim friction: Coulomb's ``mu``, or ``mu (1 - exp(-|j| / K_j))`` with the interface
        slip ``j`` of :func:`~terramech.continuum.contact.interface_slip`.
    slip_modulus : float
        K_j of the regularised law [m] (unused by Coulomb's). The default 25 mm is the
        Janosi-Hanamoto K of a sandy loam (``shibly2005-sandy-loam`` in terramech's
        catalogue; Wong's sandy loams lie around 1-5 cm), taken for the rim-soil interface
        for want of a measured interface value: an assumption, not a calibration.
    bin_width : float
        Angular width of the circumferential distribution bins [deg], rounded so that a
        whole number of bins covers the circle.

    Attributes
    ----------
    nodes : dict of str to ndarray
        The last step's contact nodes: ``angle`` [rad] from the bottom dead centre (> 0
        ahead), ``position`` [m], ``normal`` and ``tangential`` forces on the wheel [N], and
        ``friction`` (the coefficient that limited each node) [-].
    rotation, travel : float
        Angle turned [rad] and distance travelled [m] since the start.
    entry_angle : float
        Angle of the last step's front-most contact node [rad]; ``NO_ENTRY`` (< -pi) if none.

    Examples
    --------
    >>> w = RigidWheel(radius=0.3, width=0.2, load=1000.0, slip=0.2, speed=0.1,
    ...                friction=0.4, center=(0.5, 0.6), surface=0.3)
    >>> round(w.angular_speed_at(10.0), 4), round(w.mass, 2)  # Omega = V / (R (1 - s))
    (0.4167, 101.94)
    """

    radius: float
    width: float
    load: float
    slip: float
    speed: float
    friction: float
    center: tuple[float, float]
    surface: float
    mass: float | None = None
    settle_time: float = 0.1
    load_time: float = 0.4
    hold_time: float = 0.0
    speed_time: float = 0.2
    friction_law: Literal["coulomb", "regularised"] = "coulomb"
    slip_modulus: float = 0.025
    bin_width: float = 5.0
    nodes: dict[str, Array] = field(init=False, repr=False, default_factory=dict)

    #: Completed distribution blocks kept before pairs are merged (an even number).
    BLOCKS: ClassVar[int] = 512
    #: The binned quantities of :meth:`RimDistributions`, in the order of the block sums.
    BINNED: ClassVar[tuple[str, ...]] = (
        "pressure",
        "shear_stress",
        "normal_x_stress",
        "tangential_x_stress",
    )

    def __post_init__(self) -> None:
        check_range("radius", self.radius, unit="m", gt=0.0)
        check_range("width", self.width, unit="m", gt=0.0)
        check_range("load", self.load, unit="N", ge=0.0)
        check_range("speed", self.speed, unit="m s^-1", ge=0.0)
        check_range("friction", self.friction, unit="-", ge=0.0)
        s = float(check_slip(self.slip))
        if s >= 1.0:
            raise ParameterError(f"slip must be < 1 (s = 1 spins in place), got {s}")
        for name in ("settle_time", "load_time", "hold_time", "speed_time"):
            check_range(name, getattr(self, name), unit="s", ge=0.0)
        if self.mass is None:
            self.mass = self.load / 9.81
        if not self.mass > 0:
            raise ParameterError(f"mass must be > 0 kg, got {self.mass}")
        if self.friction_law not in FRICTION_LAWS:
            raise ParameterError(
                f"friction_law must be one of {FRICTION_LAWS}, got {self.friction_law!r}"
            )
        check_range("slip_modulus", self.slip_modulus, unit="m", gt=0.0)
        check_range("bin_width", self.bin_width, unit="deg", gt=0.0, le=90.0)
        a, b = slip_coefficients(self.slip)
        self._slip_ab = np.array([a, b], dtype=float)  # (an array: checkpoints hold arrays)
        self.c = np.array(self.center, dtype=float)
        self.vy = 0.0
        self.rotation = 0.0
        self.travel = 0.0
        self.entry_angle = NO_ENTRY
        self._rows: list[list[float]] = []
        # circumferential distributions: per-bin force sums over blocks of steps
        nb = max(1, round(360.0 / self.bin_width))
        self._dist_bins = nb
        self._block_steps = 1
        self._blocks = 0
        self._block_sums = np.zeros((self.BLOCKS, len(self.BINNED), nb))
        self._block_times = np.zeros((self.BLOCKS, 3))  # first and last step time, steps
        self._open_sum = np.zeros((len(self.BINNED), nb))
        self._open_times = np.zeros(3)

    # ------------------------------------------------------------------ schedule
    @property
    def roll_start(self) -> float:
        """Time at which the speed ramp ends and the roll at constant speed begins [s]."""
        return self.settle_time + self.load_time + self.hold_time + self.speed_time

    def load_at(self, t: float) -> float:
        """Applied vertical load W(t) on the whole wheel [N] at time ``t`` [s]."""
        tau = (
            (t - self.settle_time) / self.load_time
            if self.load_time > 0
            else float(t >= self.settle_time)
        )
        return float(self.load * smooth_step(tau))

    def speed_at(self, t: float) -> float:
        """Prescribed forward speed V(t) [m s^-1] at time ``t`` [s]."""
        t0 = self.settle_time + self.load_time + self.hold_time
        tau = (t - t0) / self.speed_time if self.speed_time > 0 else float(t >= t0)
        return float(self.speed * smooth_step(tau))

    def angular_speed_at(self, t: float) -> float:
        """Angular speed Omega(t) = V(t) / (R (1 - s)) [rad s^-1] at time ``t`` [s]."""
        if math.isinf(self.slip):
            return 0.0
        return self.speed_at(t) / (self.radius * (1.0 - self.slip))

    # ------------------------------------------------------------------ coupling
    def contact(self, sim: ReferenceMPM, gm: Array, gv: Array, nodes: Array) -> None:
        """Project the grid velocities on the wheel and advance the wheel by one step.

        Parameters
        ----------
        sim : ReferenceMPM
            The simulation (its ``time`` [s] at the start of the step and ``dt`` [s]).
        gm : ndarray (nn,)
            Grid node masses per metre [kg m^-1].
        gv : ndarray (nn, 2)
            Grid node velocities [m s^-1], projected in place.
        nodes : ndarray (nn, 2)
            Grid node positions [m].
        """
        r = nodes - self.c
        dist = np.hypot(r[:, 0], r[:, 1])
        cand = np.flatnonzero((gm > 0) & (dist < self.radius) & (dist > 0))
        self._project(sim, gm, gv, nodes, cand, r[cand] / dist[cand, None], r[cand])

    def _project(
        self,
        sim: Any,
        gm: Array,
        gv: Array,
        nodes: Array,
        cand: NDArray[np.int_],
        n: Array,
        rc: Array,
        face: NDArray[np.bool_] | None = None,
    ) -> None:
        """The Coulomb projection at the candidate nodes and the wheel's step (2D and 3D).

        ``cand`` are the nodes the body reaches, ``n`` their outward normals (nodes, d),
        ``rc`` their in-plane offsets from the axle [m] (nodes, 2) and ``face`` (3D) which
        of them lie on the side face; the grid velocities ``gv`` are projected in place.
        """
        dt = sim.dt
        t = sim.time + dt
        V, Om = self.speed_at(t), self.angular_speed_at(t)
        vw = np.zeros((cand.size, nodes.shape[1]))  # rigid-body velocity, no z part
        vw[:, 0], vw[:, 1] = V + Om * rc[:, 1], self.vy - Om * rc[:, 0]
        vr = gv[cand] - vw
        vn = np.einsum("ij,ij->i", vr, n)
        hit = vn < 0
        idx, rc, n, vr, vn, vw = cand[hit], rc[hit], n[hit], vr[hit], vn[hit], vw[hit]
        face = None if face is None else face[hit]
        vt = vr - vn[:, None] * n
        if vt.shape[1] == 2:
            vt_norm = np.hypot(vt[:, 0], vt[:, 1])
        else:
            vt_norm = np.sqrt(np.einsum("ij,ij->i", vt, vt))
        mu = self._friction(rc, face)
        with np.errstate(divide="ignore", invalid="ignore"):
            keep = np.where(vt_norm > 0, np.maximum(0.0, 1.0 - mu * -vn / vt_norm), 0.0)
        vt_new = vt * keep[:, None]
        gv[idx] = vw + vt_new
        weight = getattr(sim, "node_weight", None)  # 3D: 1/2 on the symmetry plane
        m = gm[idx] if weight is None else gm[idx] * weight[idx]
        fn = (m * vn / dt)[:, None] * n  # force of the soil on the wheel, normal part
        ft = -(m / dt)[:, None] * (vt_new - vt)  # tangential (friction) part
        self.advance(t, dt, sim.damping, nodes[idx], fn, ft, face)

    @property
    def travelled_angle(self) -> float:
        """``max(rotation, travel / R)`` [rad]: how far a soil point can have moved along the
        rim since the wheel began to move (the cap of the interface slip's path)."""
        return max(self.rotation, self.travel / self.radius)

    def node_friction(self, r: Array) -> float | Array:
        """The friction coefficient limiting each contact node in this step [-].

        Parameters
        ----------
        r : ndarray (k, 2)
            Node positions relative to the wheel centre [m].

        Returns
        -------
        float or ndarray (k,)
            ``mu`` (Coulomb), or ``mu (1 - exp(-|j| / K_j))`` with ``j`` from
            :func:`~terramech.continuum.contact.interface_slip` at the nodes' angles, the
            previous step's :attr:`entry_angle` and :attr:`travelled_angle`.
        """
        if self.friction_law == "coulomb":
            return self.friction
        angle = np.arctan2(r[:, 0], -r[:, 1])
        a, b = self._slip_ab
        j = _slip_displacement(
            angle, self.entry_angle, a, b, self.radius, self.travelled_angle
        )  # interface_slip, checked once in __post_init__
        return _mobilised(self.friction, j, self.slip_modulus)

    def kernel_parameters(self, t: float) -> list[float]:
        """The wheel's entries of the Warp grid kernel's parameter array, for time ``t``.

        Parameters
        ----------
        t : float
            Time at the end of the step [s].

        Returns
        -------
        list of float
            ``par[1:15]`` of :class:`~terramech.continuum.fast.WarpMPM`'s grid kernel: 1
            (a wheel), centre x, y [m], vertical velocity [m s^-1], ``V`` [m s^-1],
            ``Omega`` [rad s^-1], R [m], mu [-], the law (0 Coulomb, 1 regularised), the
            entry angle [rad], the travelled angle [rad], K_j [m] and the coefficients A, B
            of :func:`~terramech.continuum.contact.slip_coefficients` [-].
        """
        a, b = (float(v) for v in self._slip_ab)
        c, law = self.c, float(FRICTION_LAWS.index(self.friction_law))
        wheel = [1.0, float(c[0]), float(c[1]), float(self.vy), self.speed_at(t)]
        wheel += [self.angular_speed_at(t), float(self.radius), float(self.friction), law]
        wheel += [float(self.entry_angle), self.travelled_angle, float(self.slip_modulus)]
        return [*wheel, a, b]

    def _friction(self, r: Array, face: NDArray[np.bool_] | None = None) -> float | Array:
        """Friction coefficient of each contact node [-] (:meth:`node_friction`; 3D adds the
        side face's)."""
        return self.node_friction(r)

    #: 2 (plane strain, per metre) or 3 (the half wheel of :mod:`~terramech.continuum.wheel3d`).
    DIMENSION: ClassVar[int] = 2
    #: The history's columns (:meth:`history`).
    HISTORY: ClassVar[dict[str, str]] = HISTORY_UNITS

    @property
    def _scale(self) -> tuple[float, float]:
        """Solver forces to the history's (2D: per metre times the width [m]; 3D: 1) and the
        share of the load and mass the simulated body carries (3D: the half wheel's 1/2)."""
        return (float(self.width), 1.0) if self.DIMENSION == 2 else (1.0, 0.5)

    def advance(
        self,
        t: float,
        dt: float,
        damping: float,
        position: Array,
        fn: Array,
        ft: Array,
        face: NDArray[np.bool_] | None = None,
    ) -> None:
        """Sum the per-node contact forces and advance the wheel to time ``t`` (one step).

        The second half of :meth:`contact`, shared with the Warp solvers
        (:class:`~terramech.continuum.fast.WarpMPM`,
        :class:`~terramech.continuum.fast3d.WarpMPM3D`), whose kernels do the projection:
        :meth:`contact_sums`, :meth:`advance_sums` and the per-node snapshot :attr:`nodes`.

        Parameters
        ----------
        t : float
            Time at the end of the step [s].
        dt : float
            Step length [s].
        damping : float
            The simulation's global damping rate in this step [s^-1].
        position : ndarray (k, d)
            Positions of the contact nodes [m], in flat node order.
        fn, ft : ndarray (k, d)
            Normal and tangential forces of the soil on the wheel at those nodes (2D: per
            metre [N m^-1]; 3D: the half wheel's [N]).
        face : ndarray (k,) of bool or None
            3D: which of them are side-face nodes (None: none).
        """
        face = np.zeros(len(position), bool) if face is None else np.asarray(face, bool)
        rc = position[:, :2] - self.c
        mu = self._friction(rc, face)  # before the entry angle and travel move on
        self.advance_sums(t, dt, damping, *self.contact_sums(position, fn, ft, face))
        self._snapshot(position, rc, fn, ft, face, mu)

    def contact_sums(
        self, position: Array, fn: Array, ft: Array, face: NDArray[np.bool_]
    ) -> tuple[Array, Array]:
        """The sums :meth:`advance_sums` advances the wheel by, from the per-node forces.

        :meth:`WarpMPM3D.contact_sums <terramech.continuum.fast3d.WarpMPM3D.contact_sums>`
        forms the same on the device.

        Parameters
        ----------
        position, fn, ft, face
            As for :meth:`advance` (``face`` an array).

        Returns
        -------
        sums : ndarray (20,)
            In the solver's units (see :meth:`advance`): force of the soil on the wheel x, y,
            torque about the axle, the normal and tangential x, y sums, the positive and
            negative parts of the normal and tangential x forces, the contact nodes [-], the
            normal and tangential z sums, the side face's tangential x sum and nodes [-] (2D:
            zeros), the rim nodes' largest and smallest x [m], largest angle [rad] (+-inf
            where there is no rim node) and nodes [-].
        bins : ndarray (4 nb,)
            The rim nodes' forces times the scale (2D: the width) binned by angle [N]: the
            normal force (compression positive), the rim shear force (positive forward at
            the bottom dead centre) and the normal and tangential x forces, bin after bin.
        """
        rc = position[:, :2] - self.c
        f = fn + ft
        F = f.sum(axis=0)
        torque = float(np.sum(rc[:, 0] * f[:, 1] - rc[:, 1] * f[:, 0]))
        # the horizontal contributions split by sign (normal: row 0, tangential: row 1)
        fx = np.stack((fn[:, 0], ft[:, 0]))
        split = np.stack((np.maximum(fx, 0.0).sum(axis=1), np.minimum(fx, 0.0).sum(axis=1)))
        if self.DIMENSION == 2:
            fn_sum, ft_sum = np.r_[fn.sum(axis=0), 0.0], np.r_[ft.sum(axis=0), 0.0]
        else:  # column by column: the 3D records' summation order
            fn_sum, ft_sum = (np.array([a[:, i].sum() for i in range(3)]) for a in (fn, ft))
        rim = ~face
        xs, rcr = position[rim, 0], rc[rim]
        angle = np.arctan2(rcr[:, 0], -rcr[:, 1])  # 0 under the axle, > 0 ahead
        ends = [xs.max(), xs.min(), angle.max()] if xs.size else [-np.inf, np.inf, -np.inf]
        sums = np.array([*F[:2], torque, *fn_sum[:2], *ft_sum[:2], *split.T.ravel(), len(rc)])
        sums = np.r_[sums, fn_sum[2], ft_sum[2], ft[face, 0].sum(), face.sum(), *ends, xs.size]
        nb, b = self._dist_bins, self._scale[0]
        if not xs.size:
            return sums, np.zeros(len(self.BINNED) * nb)
        fnb, ftb = fn[rim, :2] * b, ft[rim, :2] * b
        d = np.hypot(rcr[:, 0], rcr[:, 1])
        ex, ey = rcr[:, 0] / d, rcr[:, 1] / d  # outward normal; tangent (cos, sin) = (-ey, ex)
        values = np.concatenate(
            [
                -(fnb[:, 0] * ex + fnb[:, 1] * ey),  # normal force, compression positive
                ftb[:, 1] * ex - ftb[:, 0] * ey,  # rim shear force, positive forward at BDC
                fnb[:, 0],
                ftb[:, 0],
            ]
        )
        # arctan2's angles lie in [-pi, pi]: the bin is >= 0 and only +pi needs capping
        k = np.minimum(((angle + np.pi) * (nb / (2.0 * np.pi))).astype(int), nb - 1)
        slots = (k[None, :] + nb * np.arange(len(self.BINNED))[:, None]).ravel()
        bins = np.bincount(slots, values, minlength=nb * len(self.BINNED))
        return sums, np.asarray(bins, dtype=np.float64)

    def advance_sums(self, t: float, dt: float, damping: float, sums: Array, bins: Array) -> None:
        """Advance the wheel to time ``t`` (one step) by the step's contact sums.

        The wheel's update, its circumferential bins and its history row; host sums
        (:meth:`advance`) or the device's (:class:`~terramech.continuum.fast3d.WarpMPM3D`).

        Parameters
        ----------
        t, dt, damping : float
            As for :meth:`advance` [s], [s], [s^-1].
        sums, bins : ndarray
            The step's sums and binned rim forces, as :meth:`contact_sums` returns them.
        """
        s = sums
        V, Om = self.speed_at(t), self.angular_speed_at(t)
        b, share = self._scale
        # the wheel: prescribed x, free y (symplectic Euler), its share of load and mass
        W = self.load_at(t) * share
        assert self.mass is not None
        self.vy += dt * (s[1] - W / b) / (self.mass * share / b)
        if damping > 0:  # dynamic relaxation acts on every degree of freedom
            self.vy *= math.exp(-damping * dt)
        self.c = self.c + dt * np.array([V, self.vy])
        self.rotation += dt * Om
        self.travel += dt * V
        rim = s[19] > 0
        self.entry_angle = float(s[18]) if rim else NO_ENTRY
        self._open_sum += bins.reshape(len(self.BINNED), -1)  # and the step in the open block
        if self._open_times[2] == 0:
            self._open_times[0] = t
        self._open_times[1] = t
        self._open_times[2] += 1
        if self._open_times[2] >= self._block_steps:
            k = self._blocks
            self._block_sums[k] = self._open_sum
            self._block_times[k] = self._open_times
            self._open_sum = np.zeros_like(self._open_sum)
            self._open_times = np.zeros(3)
            self._blocks += 1
            if self._blocks == self.BLOCKS:  # merge pairs: half the blocks, twice as long
                half = self.BLOCKS // 2
                blocks, times = self._block_sums, self._block_times
                blocks[:half] = blocks[0::2] + blocks[1::2]
                blocks[half:] = 0.0
                times[:half] = np.stack(
                    [times[0::2, 0], times[1::2, 1], times[0::2, 2] + times[1::2, 2]], axis=1
                )
                times[half:] = 0.0
                self._blocks = half
                self._block_steps *= 2
        sinkage = self.surface - (self.c[1] - self.radius)
        row = [t, *self.c, self.vy, V, Om, W, *(s[[1, 0, 2]] * b), sinkage, *(s[3:11] * b)]
        row += [float(s[16] - s[17]) if rim else 0.0, s[11]]
        row.append(float("nan"))  # floor force: filled in after the walls (see record_walls)
        if self.DIMENSION == 3:  # the side face: normal_z, tangential_z, its x friction, nodes
            row += [*s[12:16]]
        self._rows.append(row)

    def _snapshot(
        self, position: Array, rc: Array, fn: Array, ft: Array, face: NDArray[np.bool_], mu: Any
    ) -> None:
        """Keep the step's per-node values in :attr:`nodes` (``rc``: the offsets from the
        axle before the step [m]; ``mu``: the friction of :meth:`_friction` [-])."""
        b = self._scale[0]
        angle = np.arctan2(rc[:, 0], -rc[:, 1])  # 0 under the axle, > 0 ahead
        self.nodes = {
            "angle": angle,
            "position": position,
            "normal": fn * b,
            "tangential": ft * b,
            "friction": np.full(angle.shape, mu) if np.isscalar(mu) else np.asarray(mu, float),
        }
        if self.DIMENSION == 3:  # 1 for the side face's nodes, 0 for the rim's
            self.nodes["face"] = face.astype(float)

    def distributions(self, t0: float, t1: float) -> RimDistributions:
        """Circumferential stress distributions averaged over the steps in ``(t0, t1]``.

        Parameters
        ----------
        t0, t1 : float
            The window [s]; only whole blocks of steps inside it are used (at most 1/256 of
            the run each), and :attr:`RimDistributions.window` states the steps covered.

        Returns
        -------
        RimDistributions
            Bin-centre angles and time-averaged normal pressure, rim shear stress and the
            horizontal parts of both on the rim area ``b R dtheta`` of each bin [Pa].

        Raises
        ------
        ParameterError
            If no whole block of steps lies inside the window.
        """
        times = np.concatenate([self._block_times[: self._blocks], self._open_times[None]])
        sums = np.concatenate([self._block_sums[: self._blocks], self._open_sum[None]])
        use = (times[:, 2] > 0) & (times[:, 0] > t0) & (times[:, 1] <= t1)
        steps = float(times[use, 2].sum())
        if steps == 0:
            raise ParameterError(
                f"no whole block of recorded steps lies in the window ({t0:.6g}, {t1:.6g}] s"
            )
        nb = self._dist_bins
        width = 2.0 * np.pi / nb
        mean = sums[use].sum(axis=0) / steps / (self.width * self.radius * width)
        first, last = float(times[use, 0].min()), float(times[use, 1].max())
        return RimDistributions(
            angle=np.degrees(-np.pi + width * (np.arange(nb) + 0.5)),
            **{name: mean[i] for i, name in enumerate(self.BINNED)},
            bin_width=float(np.degrees(width)),
            radius=float(self.radius),
            width=float(self.width),
            window=(first, last),
            steps=int(steps),
        )

    def record_walls(self, sim: Any) -> None:
        """Store the floor's vertical reaction of the last step (2D: whole wheel width) [N].

        Parameters
        ----------
        sim : ReferenceMPM, WarpMPM, ReferenceMPM3D or WarpMPM3D
            The simulation after its step (its ``wall_force``: 2D [N m^-1], 3D [N]).
        """
        if self._rows:
            self._rows[-1][_FLOOR] = float(sim.wall_force[1]) * self._scale[0]

    def history(self) -> dict[str, Array]:
        """Per-step time histories; units in :attr:`HISTORY` (2D :data:`HISTORY_UNITS`).

        Returns
        -------
        dict of str to ndarray
            One array per :attr:`HISTORY` key, one entry per step.
        """
        data = np.array(self._rows, dtype=float).reshape(-1, len(self.HISTORY))
        return {k: data[:, i] for i, k in enumerate(self.HISTORY)}


def batch_mean(values: ArrayLike, batches: int = 10) -> tuple[float, float]:
    """Mean and its standard error by batch means (for autocorrelated time series).

    Parameters
    ----------
    values : array_like
        A time series [any unit].
    batches : int
        Number of contiguous batches [-] (at least 2).

    Returns
    -------
    mean, sem : float
        The mean and ``std(batch means, ddof=1) / sqrt(batches)`` [unit of ``values``].

    Examples
    --------
    >>> m, e = batch_mean([1.0, 3.0] * 50, batches=5)
    >>> m, e
    (2.0, 0.0)
    """
    v = np.asarray(values, dtype=float)
    nb = int(min(batches, v.size))
    if nb < 2:
        raise ParameterError(f"need at least 2 values for a standard error, got {v.size}")
    means = np.array([c.mean() for c in np.array_split(v, nb)])
    return float(v.mean()), float(means.std(ddof=1) / np.sqrt(nb))


class SteadyStateWarning(UserWarning):
    """A wheel run's history did not become stationary in the averaging window."""


class VerticalBalanceWarning(SteadyStateWarning):
    """A wheel run's mean vertical contact force misses its load in the averaging window.

    The wheel is then not in vertical equilibrium there: it still sinks or rises, or it
    bounces on a soft soil and the window holds a fraction of a period. A
    :class:`SteadyStateWarning`, so filters for that class cover it.
    """


#: The vertical force balance :meth:`WheelRun.steady_state` checks: the steady vertical
#: contact force within this fraction of the load (the "within 1 %" target) [-].
VERTICAL_BALANCE_RTOL = 0.01


def mser_truncation(values: ArrayLike, batch_size: int = 5) -> tuple[int, bool]:
    """MSER-``batch_size`` truncation point of a time series (MSER-5 by default).

    Parameters
    ----------
    values : array_like
        A time series [any unit], oldest first.
    batch_size : int
        Samples per batch [-] (White's MSER-5: 5).

    Returns
    -------
    start : int
        Number of leading samples to drop: the series is taken as stationary from
        ``values[start]`` on.
    at_limit : bool
        Whether the minimum lies at the end of the search range (half the batches): the
        transient may not have ended inside the series (White's rule: too short).

    Raises
    ------
    ParameterError
        If ``batch_size < 1`` or the series has fewer than 4 batches.

    Notes
    -----
    With the batch means ``Y_1..Y_n`` (``n = N // batch_size``, a remainder at the end is
    dropped), ``MSER(d) = sum_{i > d} (Y_i - mean_{i > d} Y)^2 / (n - d)^2`` and the
    truncation is ``d* = argmin MSER(d)`` over ``0 <= d <= n / 2`` (White 1997; White,
    Cobb & Spratt 2000, the MSER-5 rule): the point that best trades the bias of the
    transient against the variance of a shorter average.

    Examples
    --------
    >>> rng = np.random.default_rng(1)
    >>> x = np.r_[np.linspace(-5.0, 0.0, 100), np.zeros(400)] + rng.normal(0, 0.1, 500)
    >>> start, at_limit = mser_truncation(x)
    >>> 90 <= start <= 110, at_limit
    (True, False)
    """
    if int(batch_size) < 1:
        raise ParameterError(f"batch_size must be >= 1, got {batch_size}")
    v = np.asarray(values, dtype=float)
    n = v.size // int(batch_size)
    if n < 4:
        raise ParameterError(
            f"MSER needs at least 4 batches of {batch_size} samples, got {v.size} samples"
        )
    y = v[: n * int(batch_size)].reshape(n, int(batch_size)).mean(axis=1)
    count = np.arange(n, 0, -1, dtype=float)  # n - d for d = 0..n-1
    s1 = np.cumsum(y[::-1])[::-1]
    s2 = np.cumsum((y * y)[::-1])[::-1]
    sq = np.maximum(s2 - s1 * s1 / count, 0.0)
    limit = n // 2
    mser = sq[: limit + 1] / count[: limit + 1] ** 2
    d = int(np.argmin(mser))
    return d * int(batch_size), d == limit


def _drift(values: Array, batches: int) -> tuple[float, float]:
    """Linear drift of the batch means across a series and its two-sided p-value.

    Returns the fitted change from the first to the last sample [unit of ``values``] and
    the p-value of a zero slope (Student t, ``batches - 2`` degrees of freedom); NaN, NaN
    when there are fewer than 3 batches.
    """
    nb = int(min(batches, values.size))
    if nb < 3:
        return float("nan"), float("nan")
    parts = np.array_split(values, nb)
    y = np.array([c.mean() for c in parts])
    centre = np.cumsum([0] + [c.size for c in parts[:-1]]) + np.array([c.size for c in parts]) / 2
    xc = centre - centre.mean()
    slope = float(np.dot(xc, y - y.mean()) / np.dot(xc, xc))
    resid = y - y.mean() - slope * xc
    ssr = float(np.dot(resid, resid))
    se = math.sqrt(ssr / (nb - 2) / float(np.dot(xc, xc)))
    if se == 0.0:
        p = 1.0 if slope == 0.0 else 0.0
    else:  # two-sided Student t, nb - 2 degrees of freedom
        from scipy.stats import t as student_t

        p = float(min(1.0, 2.0 * student_t.sf(abs(slope) / se, nb - 2)))
    return slope * values.size, p


def _stationary(v: Array, batches: int, alpha: float, rtol: float) -> tuple[bool, float, float]:
    """The drift test of :func:`steady_window` on a whole series: (stationary, drift, p)."""
    if int(batches) < 3:
        raise ParameterError(f"batches must be >= 3 for the drift test, got {batches}")
    check_range("alpha", alpha, unit="-", gt=0.0, lt=1.0)
    check_range("rtol", rtol, unit="-", ge=0.0)
    drift, p = _drift(v, int(batches))
    if not np.isfinite(p):
        return False, drift, p
    small = abs(drift) <= rtol * abs(float(v.mean()))
    return bool(p >= alpha or small), drift, p


def steady_window(
    values: ArrayLike,
    *,
    batches: int = 10,
    batch_size: int = 5,
    alpha: float = 0.01,
    rtol: float = 0.02,
) -> tuple[int, bool, float, float]:
    """Where a time series becomes stationary, and whether it is stationary from there on.

    Parameters
    ----------
    values : array_like
        A time series [any unit], oldest first, equally spaced in time.
    batches : int
        Batches of the drift test (and of the standard error) [-], at least 3.
    batch_size : int
        Samples per batch of the MSER truncation [-].
    alpha : float
        Significance level of the drift test [-].
    rtol : float
        Drift tolerated across the window, as a fraction of the window's mean [-]: a
        statistically significant drift smaller than this does not count (a long, quiet
        history shows every slow creep as significant); 0 for the bare test.

    Returns
    -------
    start : int
        First sample of the stationary part (:func:`mser_truncation`).
    reached : bool
        False when the MSER minimum sits at its search limit (the transient may run on) or
        the batch means of ``values[start:]`` drift: a linear fit to the ``batches`` batch
        means has a slope significantly non-zero at level ``alpha`` (two-sided t test)
        and the fitted change across the window exceeds ``rtol`` times its mean.
    drift : float
        The fitted change across ``values[start:]`` [unit of ``values``].
    p_value : float
        The drift test's p-value [-].

    Raises
    ------
    ParameterError
        If ``batches < 3``, ``alpha`` is not in (0, 1), ``rtol < 0`` or the series is too
        short for MSER.

    Notes
    -----
    Batch means of contiguous batches are nearly independent once a batch is much longer
    than the series' correlation time, which the t test assumes; with strongly correlated
    batches it rejects too often, so ``reached = False`` means "not shown stationary".

    Examples
    --------
    >>> rng = np.random.default_rng(2)
    >>> noise = rng.normal(0.0, 1.0, 600)
    >>> s, ok, drift, p = steady_window(np.r_[np.linspace(-20, 0, 100), np.zeros(500)] + noise)
    >>> 80 <= s <= 120, ok
    (True, True)
    >>> steady_window(np.linspace(0.0, 10.0, 600) + noise)[1]  # a ramp never settles
    False
    """
    v = np.asarray(values, dtype=float)
    start, at_limit = mser_truncation(v, batch_size)
    ok, drift, p = _stationary(v[start:], batches, alpha, rtol)
    return start, ok and not at_limit, drift, p


@dataclass(frozen=True)
class SteadyState(Mapping[str, tuple[float, float]]):
    """Steady-state means of a wheel run (:meth:`WheelRun.steady_state`), a mapping.

    ``state[name]`` is ``(mean, standard error of the mean)`` of the history ``name`` over
    :attr:`window` [its unit, :data:`HISTORY_UNITS`]; the standard error is by batch means.

    Attributes
    ----------
    stats : dict of str to (float, float)
        The means and standard errors.
    window : tuple of float
        The averaging window (t0, t1] [s].
    method : str
        ``"auto"`` (detected), ``"second-half"`` (of the roll) or ``"given"``.
    reached : bool
        Whether the detection quantity is stationary in the window (:func:`steady_window`);
        False comes with a :class:`SteadyStateWarning`.
    quantity : str
        The history the detection and the drift test used.
    drift : float
        Its fitted linear change across the window [its unit].
    p_value : float
        The drift test's p-value [-].
    samples, batches : int
        Steps in the window and batches of the standard error [-].
    alpha, rtol : float
        The drift test's significance level and tolerated relative drift [-].
    """

    stats: dict[str, tuple[float, float]]
    window: tuple[float, float]
    method: str
    reached: bool
    quantity: str
    drift: float
    p_value: float
    samples: int
    batches: int
    alpha: float
    rtol: float

    def __getitem__(self, key: str) -> tuple[float, float]:
        return self.stats[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self.stats)

    def __len__(self) -> int:
        return len(self.stats)

    def __repr__(self) -> str:
        m, e = self.stats.get(self.quantity, (float("nan"), float("nan")))
        return (
            f"SteadyState({self.method} window ({self.window[0]:.4g}, {self.window[1]:.4g}] s, "
            f"reached={self.reached}, {self.quantity} {m:.4g} +- {e:.2g}, "
            f"drift {self.drift:.3g}, p={self.p_value:.2g})"
        )


@dataclass(frozen=True)
class RimDistributions:
    """Stress distributions along the rim, time-averaged (the CEL paper's Fig. 7).

    Every stress is a force of the bin's contact nodes divided by the rim area
    ``b R dtheta`` of the bin (the nodes lie up to ``dx`` inside the rim), averaged over the
    steps of :attr:`window` (bins without contact in a step count as zero).

    Attributes
    ----------
    angle : ndarray
        Bin centres, angle from the bottom dead centre, positive ahead of the axle [deg].
    pressure : ndarray
        Normal pressure on the rim, compression positive [Pa].
    shear_stress : ndarray
        Rim shear stress, along the tangent ``(cos theta, sin theta)`` (positive drives at
        the bottom dead centre) [Pa].
    normal_x_stress, tangential_x_stress : ndarray
        Horizontal (travel-direction) parts of the normal and the tangential contact stress,
        positive forward [Pa]: their integrals ``b R int . dtheta`` are the pressure's
        (soil strength's) and the friction's contributions to net traction.
    bin_width : float
        Bin width [deg].
    radius, width : float
        Wheel radius R and width b [m].
    window : tuple of float
        Times of the first and last step averaged [s].
    steps : int
        Steps averaged [-].
    """

    angle: Array
    pressure: Array
    shear_stress: Array
    normal_x_stress: Array
    tangential_x_stress: Array
    bin_width: float
    radius: float
    width: float
    window: tuple[float, float]
    steps: int

    #: Units of the array attributes.
    UNITS: ClassVar[dict[str, str]] = {
        "angle": "deg",
        "pressure": "Pa",
        "shear_stress": "Pa",
        "normal_x_stress": "Pa",
        "tangential_x_stress": "Pa",
    }

    def horizontal_forces(self) -> dict[str, float]:
        """The distributions integrated over the rim: mean horizontal forces [N].

        Returns
        -------
        dict of str to float
            ``normal_x`` (pressure), ``tangential_x`` (friction) and their sum
            ``net_traction``, each ``b R sum(stress) dtheta`` over the bins; equal to the
            mean of the histories over the same steps.
        """
        k = self.width * self.radius * np.radians(self.bin_width)
        nx = float(self.normal_x_stress.sum() * k)
        tx = float(self.tangential_x_stress.sum() * k)
        return {"normal_x": nx, "tangential_x": tx, "net_traction": nx + tx}

    def plot(
        self,
        ax: Axes | None = None,
        quantities: Sequence[str] = ("normal_x_stress", "tangential_x_stress"),
    ) -> Axes:
        """Plot distributions against the angle from the bottom dead centre [kPa vs deg].

        Parameters
        ----------
        ax : matplotlib Axes or None
            Where to draw; None makes a new figure.
        quantities : sequence of str
            Attributes to plot (default: the contributions to net traction, as the CEL paper's
            Fig. 7; ``("pressure", "shear_stress")`` for the stresses themselves).

        Returns
        -------
        matplotlib Axes
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7.0, 4.2), constrained_layout=True)
        labels = {
            "pressure": "normal pressure",
            "shear_stress": "rim shear stress",
            "normal_x_stress": "pressure (soil strength), horizontal part",
            "tangential_x_stress": "friction, horizontal part",
        }
        used = np.zeros(self.angle.shape, dtype=bool)
        for name in quantities:
            if name not in self.UNITS or name == "angle":
                raise ParameterError(
                    f"quantity must be one of {sorted(set(self.UNITS) - {'angle'})}, got {name!r}"
                )
            y = np.asarray(getattr(self, name))
            used |= y != 0
            ax.step(self.angle, y / 1e3, where="mid", label=labels[name])
        if np.any(used):
            lo, hi = self.angle[used].min(), self.angle[used].max()
            pad = 2.0 * self.bin_width
            ax.set_xlim(lo - pad, hi + pad)
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.axvline(0.0, color="0.6", lw=0.8)
        ax.set_xlabel("angle from the bottom dead centre, > 0 ahead of the axle [deg]")
        ax.set_ylabel("stress [kPa]")
        ax.set_title(
            f"rim stresses, mean over t = {self.window[0]:.3g}-{self.window[1]:.3g} s "
            f"({self.steps} steps)"
        )
        ax.grid(True, alpha=0.3)
        ax.legend()
        return ax


@dataclass(frozen=True)
class WheelRun:
    """The result of :func:`simulate_wheel`: time histories and the steady state.

    Attributes
    ----------
    history : dict of str to ndarray
        Per-step histories (:data:`HISTORY_UNITS`; whole-wheel forces = per metre x width).
    roll_start : float
        Time the roll at constant speed began [s].
    window : tuple of float
        The fixed window (t0, t1] [s]: the second half of the roll
        (``steady_state(window="second-half")``; the default detects its own).
    parameters : dict
        Wheel, soil, grid and schedule (JSON-safe).
    wheel : RigidWheel
        The wheel after the run (its last per-node contact forces in ``nodes``).
    sim : ReferenceMPM or WarpMPM
        The soil after the run (the solver that ran it).
    """

    history: dict[str, Array]
    roll_start: float
    window: tuple[float, float]
    parameters: dict[str, Any]
    wheel: RigidWheel = field(repr=False)
    sim: ReferenceMPM | WarpMPM = field(repr=False)

    def _window(
        self,
        window: Literal["auto", "second-half"] | tuple[float, float],
        batches: int,
        alpha: float,
        rtol: float,
        quantity: str,
    ) -> tuple[tuple[float, float], str, bool, float, float, str]:
        t = self.history["time"]
        y = self.history[quantity]
        limit = ""
        if isinstance(window, str) and window == "auto":
            roll = np.flatnonzero(t > self.roll_start)
            if roll.size < 40:
                raise ParameterError(
                    f"window='auto' needs at least 40 steps of roll at constant speed, the run "
                    f"has {roll.size}: roll further or give the window"
                )
            start, reached, drift, p = steady_window(
                y[roll], batches=batches, alpha=alpha, rtol=rtol
            )
            _, at_limit = mser_truncation(y[roll])
            if at_limit:
                limit = "; the MSER-5 truncation sits at its limit (half the roll)"
            i0 = int(roll[start])
            t0 = 0.5 * (t[i0 - 1] + t[i0]) if i0 > 0 else float(t[0]) - 1.0
            return (float(t0), float(t[-1])), "auto", reached, drift, p, limit
        if isinstance(window, str) and window == "second-half":
            w, method = self.window, "second-half"
        elif not isinstance(window, str) and len(window) == 2:
            w, method = (float(window[0]), float(window[1])), "given"
        else:
            raise ParameterError(
                f"window must be 'auto', 'second-half' or a (t0, t1) pair [s], got {window!r}"
            )
        sel = (t > w[0]) & (t <= w[1])
        reached, drift, p = _stationary(y[sel], batches, alpha, rtol)
        return w, method, reached, drift, p, limit

    def steady_state(
        self,
        window: Literal["auto", "second-half"] | tuple[float, float] = "auto",
        batches: int = 10,
        *,
        alpha: float = 0.01,
        rtol: float = 0.02,
        quantity: str = "net_traction",
    ) -> SteadyState:
        """Mean and standard error (batch means) of every history over the steady window.

        Parameters
        ----------
        window : {"auto", "second-half"} or (float, float)
            ``"auto"``: from where ``quantity`` becomes stationary in the roll at constant
            speed (MSER-5 truncation, :func:`mser_truncation`) to the end; ``"second-half"``:
            the second half of the roll (:attr:`window`); or a given (t0, t1] [s].
        batches : int
            Number of batches for the standard error and the drift test [-].
        alpha : float
            Significance level of the drift test [-] (:func:`steady_window`).
        rtol : float
            Drift tolerated across the window as a fraction of its mean [-]
            (:func:`steady_window`).
        quantity : str
            The history whose stationarity is detected and tested.

        Returns
        -------
        SteadyState
            A mapping history name -> (mean, standard error of the mean) [its unit], with
            the window, whether a steady state was reached, the drift and its p-value.

        Warns
        -----
        SteadyStateWarning
            If ``quantity`` is not shown stationary in the window (the means are then of a
            drifting history).
        VerticalBalanceWarning
            If the mean vertical contact force misses the load by more than
            :data:`VERTICAL_BALANCE_RTOL` (1 %) in the window.
        """
        if quantity not in self.history:
            raise ParameterError(
                f"quantity must be one of {sorted(self.history)}, got {quantity!r}"
            )
        w, method, reached, drift, p, limit = self._window(window, batches, alpha, rtol, quantity)
        t = self.history["time"]
        sel = (t > w[0]) & (t <= w[1])
        stats = {k: batch_mean(v[sel], batches) for k, v in self.history.items()}
        if not reached:
            warnings.warn(
                f"{quantity} reached no steady state in the {method} window "
                f"({w[0]:.4g}, {w[1]:.4g}] s: it drifts by {drift:.3g} "
                f"[{HISTORY_UNITS.get(quantity, '')}] across it (p = {p:.2g}){limit}; "
                "the means are of a non-stationary history (roll further)",
                SteadyStateWarning,
                stacklevel=2,
            )
        fy, fy_sem = stats.get("vertical_force", (np.nan, np.nan))
        load = stats.get("load", (np.nan, np.nan))[0]
        if load > 0.0 and abs(fy - load) > VERTICAL_BALANCE_RTOL * load:
            warnings.warn(
                f"the wheel is not in vertical equilibrium in the {method} window "
                f"({w[0]:.4g}, {w[1]:.4g}] s: its vertical contact force is {fy:.5g} +- "
                f"{fy_sem:.2g} N against the load {load:.5g} N ({(fy - load) / load:+.1%}, "
                f"more than {VERTICAL_BALANCE_RTOL:.0%}): it still sinks, or bounces on a soft "
                "soil (roll further or slower, or settle it before the roll with "
                "load_damping and hold_time)",
                VerticalBalanceWarning,
                stacklevel=2,
            )
        return SteadyState(
            stats=stats,
            window=w,
            method=method,
            reached=reached,
            quantity=quantity,
            drift=drift,
            p_value=p,
            samples=int(sel.sum()),
            batches=int(batches),
            alpha=float(alpha),
            rtol=float(rtol),
        )

    def distributions(
        self,
        window: Literal["auto", "second-half"] | tuple[float, float] = "auto",
        *,
        alpha: float = 0.01,
        rtol: float = 0.02,
    ) -> RimDistributions:
        """Time-averaged stress distributions along the rim (the CEL paper's Fig. 7).

        Parameters
        ----------
        window : {"auto", "second-half"} or (float, float)
            As :meth:`steady_state` (a given (t0, t1] [s] may be any phase, e.g. the hold
            after loading); averaged over the whole blocks of steps inside it.
        alpha, rtol : float
            The drift test's significance level and tolerance [-] (:meth:`steady_state`).

        Returns
        -------
        RimDistributions
            Normal pressure, rim shear stress and their horizontal parts per angle bin [Pa].

        Warns
        -----
        SteadyStateWarning
            With ``"auto"`` or ``"second-half"``, if net traction is not stationary there.
        """
        w, method, reached, drift, p, limit = self._window(window, 10, alpha, rtol, "net_traction")
        if not reached and method != "given":
            warnings.warn(
                f"net_traction reached no steady state in the {method} window "
                f"({w[0]:.4g}, {w[1]:.4g}] s (drift {drift:.3g} N, p = {p:.2g}){limit}",
                SteadyStateWarning,
                stacklevel=2,
            )
        return self.wheel.distributions(*w)

    def plot_split(
        self,
        ax: Axes | None = None,
        window: Literal["auto", "second-half"] | tuple[float, float] | None = "auto",
    ) -> Axes:
        """Plot the traction split's time histories against the distance rolled (Fig. 6).

        Friction-driving (``tangential_forward``), soil-strength-driving
        (``normal_forward``), motion resistance (``normal_backward + tangential_backward``,
        negative: it opposes the motion) and net traction [kN], against the distance the
        centre travelled [m], with the steady window shaded.

        Parameters
        ----------
        ax : matplotlib Axes or None
            Where to draw; None makes a new figure.
        window : {"auto", "second-half"}, (float, float) or None
            The window to shade (as :meth:`steady_state`); None shades none.

        Returns
        -------
        matplotlib Axes
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7.5, 4.5), constrained_layout=True)
        h = self.history
        dist = h["x"] - h["x"][0]
        series = {
            "friction-driving": h["tangential_forward"],
            "soil-strength-driving": h["normal_forward"],
            "motion resistance": h["normal_backward"] + h["tangential_backward"],
            "net traction": h["net_traction"],
        }
        for i, (label, y) in enumerate(series.items()):
            ax.plot(dist, y / 1e3, color=f"C{i}", lw=1.6 if label == "net traction" else 1.0,
                    label=label)  # fmt: skip
        if window is not None:
            w = self._window(window, 10, 0.01, 0.02, "net_traction")[0]
            t = h["time"]
            sel = (t > w[0]) & (t <= w[1])
            if np.any(sel):
                ax.axvspan(dist[sel][0], dist[sel][-1], color="0.9", zorder=0,
                           label="steady window")  # fmt: skip
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_xlabel("distance travelled by the wheel centre [m]")
        ax.set_ylabel("horizontal force on the wheel [kN]")
        ax.set_title(
            f"traction split, load {self.parameters['load'] / 1e3:.3g} kN, "
            f"slip {self.parameters['slip']:.3g}"
        )
        ax.grid(True, alpha=0.3)
        ax.legend()
        return ax


#: Clearance from the axle at the end of the roll to the bin's far wall, in wheel radii [-]:
#: :func:`default_bed` leaves it, and a bed or roll that leaves less warns
#: (:class:`FarWallWarning`). Measured on Block's wheel (R 0.686 m, 5.8 kN, s = 0.23, 2D
#: plane strain, docs/continuum.md): the bulldozed soil meets the wall and raises net
#: traction once the axle is about 0.5 m (0.73 R) from it.
FAR_WALL_CLEARANCE = 1.0
#: Depth of the default soil bin [m] (the CEL paper's and the feasibility note's 0.5 m).
DEFAULT_BED_DEPTH = 0.5
#: The default roll of :func:`simulate_wheel` [m], the same as ``terramech simulate``'s:
#: on Block's wheel (5.8 kN, slip 0.23, Norfolk sandy loam, Drucker-Prager, calibrated
#: beta, sticky walls, dx 20 mm, 0.15 m/s) net traction settles after about 1.0 m of roll
#: and the steady-state test passes from 1.2 m on; 2 m leaves a window of about 1 m
#: (measured 2026-12-23, docs/simulate.md; on a 0.8 m roll net traction still rose by 290 N).
DEFAULT_ROLL_DISTANCE = 2.0


class FarWallWarning(UserWarning):
    """A wheel run's averaging window ends closer to the far wall than the clearance.

    The window of :meth:`WheelRun.steady_state` ends with the roll; when the axle is then
    less than :data:`FAR_WALL_CLEARANCE` radii from the bin's far wall, the soil the wheel
    pushes ahead of it piles against the wall and the means are not the free bin's.
    """


def default_bed(
    radius: float,
    roll_distance: float,
    *,
    start: float | None = None,
    ramp_distance: float = 0.0,
) -> tuple[float, float]:
    """The default soil bin of :func:`simulate_wheel` and ``simulate_wheel_3d``.

    Parameters
    ----------
    radius : float
        Wheel radius R [m].
    roll_distance : float
        Distance rolled at constant speed after the ramps [m].
    start : float or None
        Initial x of the axle from the bin's start wall [m]; None takes R.
    ramp_distance : float
        Distance travelled during the speed ramp [m] (``V T_speed / 2`` for the smooth step).

    Returns
    -------
    length, depth : float
        ``start + ramp_distance + roll_distance + FAR_WALL_CLEARANCE R`` rounded up to a
        whole 0.1 m, and :data:`DEFAULT_BED_DEPTH` [m]: the axle ends the roll at least the
        clearance short of the far wall.

    Examples
    --------
    >>> default_bed(0.686, 2.0, ramp_distance=0.15 * 0.2 / 2)  # Block's wheel, the defaults
    (3.4, 0.5)
    >>> default_bed(0.686, 0.8, ramp_distance=0.15 * 0.2 / 2)  # 3D's and Table 2's roll
    (2.2, 0.5)
    """
    r = float(check_range("radius", radius, unit="m", gt=0.0))
    check_range("roll_distance", roll_distance, unit="m", gt=0.0)
    check_range("ramp_distance", ramp_distance, unit="m", ge=0.0)
    x0 = r if start is None else float(check_range("start", start, unit="m", gt=0.0))
    need = x0 + float(ramp_distance) + float(roll_distance) + FAR_WALL_CLEARANCE * r
    return round(math.ceil(need * 10.0 - 1e-9) / 10.0, 10), DEFAULT_BED_DEPTH


def _start_position(
    L: float, radius: float, start: float | None, ramp_distance: float, roll_distance: float
) -> float:
    """Initial x of the wheel centre [m]; the roll must end R/4 short of the far wall.

    ``ramp_distance`` [m] is travelled during the speed ramp (the smooth step averages 1/2).
    A roll that ends less than :data:`FAR_WALL_CLEARANCE` radii short of the wall warns
    (:class:`FarWallWarning`, attributed to the caller of ``simulate_wheel``).
    """
    x0 = radius if start is None else float(start)
    x_end = x0 + ramp_distance + roll_distance
    if x0 <= 0 or x_end > L - 0.25 * radius:
        raise ParameterError(
            f"the bed ({L} m) is too short: start {x0:.3g} m + speed ramp {ramp_distance:.3g} m "
            f"+ roll {roll_distance} m must end R/4 = {0.25 * radius:.3g} m short of the far wall"
            " (bed=None takes a long enough bed)"
        )
    clearance = FAR_WALL_CLEARANCE * radius
    if L - x_end < clearance * (1.0 - 1e-9):
        need = math.ceil((x_end + clearance) * 1e3 - 1e-6) / 1e3
        roll_max = math.floor((L - clearance - x0 - ramp_distance) * 1e3 + 1e-6) / 1e3
        fix = f"make the bed at least {need:g} m long (bed=None derives one)"
        if roll_max > 0:
            fix += f" or roll at most {roll_max:g} m"
        warnings.warn(
            f"the averaging window ends with the axle {L - x_end:.3g} m from the far wall "
            f"(bed {L:g} m, start {x0:.3g} m, speed ramp {ramp_distance:.3g} m, roll "
            f"{roll_distance:g} m), closer than the clearance {FAR_WALL_CLEARANCE:g} R = "
            f"{clearance:.3g} m: the soil pushed ahead of the wheel piles against the wall "
            "and biases the means (Block's wheel at 5.8 kN: net traction doubled as the axle "
            f"came from 0.5 m to 0.3 m of the wall); {fix}",
            FarWallWarning,
            stacklevel=4,
        )
    return x0


def simulate_wheel(
    material: str | Mapping[str, Any],
    *,
    load: float,
    slip: float,
    beta_policy: BetaPolicy,
    kind: Literal["cap", "drucker-prager"] = "cap",
    radius: float = 0.686,
    width: float = 0.3048,
    speed: float = 0.15,
    friction: float | None = None,
    dx: float = 0.02,
    bed: tuple[float, float] | None = None,
    headroom: float = 0.2,
    roll_distance: float = DEFAULT_ROLL_DISTANCE,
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
    solver: Literal["reference", "warp", "auto"] = "reference",
    threads: int | None = None,
    device: str = "cpu",
    progress: Any = None,
    checkpoint: Any = None,
    checkpoint_every: float | None = None,
    restart: Any = None,
    snapshots: Any = None,
    snapshot_every: float | Sequence[float] | None = None,
    friction_law: Literal["coulomb", "regularised"] = "coulomb",
    slip_modulus: float = 0.025,
) -> WheelRun:
    """Roll a rigid wheel over a 2D plane-strain soil bin at prescribed slip (numpy or Warp MPM).

    Parameters
    ----------
    material : str or mapping
        Catalogue material id or record (SI units): density, rim friction, K0, soil model.
    load : float
        Vertical load on the whole wheel [N].
    slip : float
        ASAE S296 travel reduction [-] (the CEL paper's SAE slip xi is ``s = xi / (1 + xi)``).
    beta_policy : {"raw", "plane-strain", "calibrated"}
        How the 3D beta enters the 2D model (see :func:`~terramech.continuum.material_model`);
        stated by the caller because it changes net traction by a factor of about two.
        ``"calibrated"`` (the material's 2D beta calibrated against 3D) warns
        (:class:`~terramech.errors.OutOfRangeWarning`) when ``dx`` or ``walls`` differ from
        the calibration's (:func:`~terramech.continuum.beta_calibration`).
    kind : {"cap", "drucker-prager"}
        Soil model.
    radius, width : float
        Wheel radius and width [m]; the defaults are Block's wheel (0.686 m, 0.3048 m).
    speed : float
        Forward speed [m s^-1].
    friction : float or None
        Rim friction coefficient [-]; None takes the material's ``rim_friction``.
    dx : float
        Grid spacing [m].
    bed : tuple of float or None
        Soil bin length and depth [m]; None takes :func:`default_bed`: 0.5 m deep and long
        enough that the axle ends the roll :data:`FAR_WALL_CLEARANCE` radii (one R) short of
        the far wall, rounded up to 0.1 m (3.4 m for the defaults, 2.2 m for a 0.8 m roll).
    headroom : float
        Empty grid above the soil surface [m] (room for the bulldozed soil).
    roll_distance : float
        Distance rolled at constant speed after the ramps [m]; the default
        :data:`DEFAULT_ROLL_DISTANCE` (2 m, as ``terramech simulate``) is long enough for
        the default case to reach a steady state (0.8 m was not: net traction still rose).
    start : float or None
        Initial x of the wheel centre from the bin's left wall [m]; None takes R. The roll
        must end at least R/4 short of the far wall (else :class:`ParameterError`), and
        should end one R short of it (else :class:`FarWallWarning`).
    settle_time, load_time, hold_time, speed_time : float
        Durations of the schedule's phases [s] (see :class:`RigidWheel`).
    mass : float or None
        Wheel mass [kg]; None takes load / 9.81.
    particles_per_cell : int
        Particles per cell per direction [-].
    k0 : float or None
        Geostatic K0 [-]; None takes the material's ``k0``.
    cfl : float
        Time step as a fraction of ``dx / c`` [-].
    load_damping : float
        Global velocity damping rate of the soil and of the wheel's vertical velocity
        [s^-1] during settling, load ramp and hold only (dynamic relaxation towards the
        static loaded state); switched off when the speed ramp starts, so the roll is
        undamped. 0 for none.
    walls : {"slip", "sticky"}
        The bin's floor and end walls: fixed (``"sticky"``, the default: every velocity
        component zeroed on a wall node, the CEL paper's "fixed boundary conditions on all other
        faces" and a soil bin's floor) or frictionless (``"slip"``). With slip walls only the
        end walls take the wheel's horizontal push on the soil, so the result depends on the
        bed length (docs/continuum.md, "The bin's walls").
    solver : {"reference", "warp", "auto"}
        ``"reference"``: the numpy :class:`~terramech.continuum.ReferenceMPM`; ``"warp"``:
        the same step in Warp kernels (:class:`~terramech.continuum.fast.WarpMPM`, both
        soil models, needs ``warp-lang``), which agrees with it to round-off;
        ``"auto"``: Warp where ``warp-lang`` imports and :class:`WarpMPM` takes the soil
        model, else the reference (``parameters["solver"]`` says which ran).
    threads, device : int or None, str
        ``solver="warp"`` only: host threads on the CPU (None: every core) and the Warp
        device (``"cpu"``, ``"cuda"``).
    progress : callable or None
        ``progress(t, t_end)`` with the simulated time and the end of the run [s], called
        at the start, every ``n_steps / 400`` steps and at the end (a progress bar).
    checkpoint : str or path-like or None
        Checkpoint file (one ``.npz``, :mod:`terramech.continuum.checkpoint`): the whole
        state, written every ``checkpoint_every`` and at the end of the run.
    checkpoint_every : float or None
        Simulated time between checkpoints [s]; None writes one at the end only.
    restart : str or path-like or None
        Continue from this checkpoint, bit-identically to an uninterrupted run on the same
        solver, device and thread count; a checkpoint written with other parameters than
        this call's is refused (:class:`~terramech.errors.ParameterError` naming the keys).
    snapshots : str or path-like or None
        Directory for field snapshots (PNG and ``.npz``:
        :func:`terramech.continuum.snapshots.write_snapshot`).
    snapshot_every : float, sequence of float or None
        Snapshot interval [s], or the snapshot times [s]; None takes the end of the hold
        (loaded, at rest), half way through the roll and the end.
    friction_law : {"coulomb", "regularised"}
        Rim friction (:class:`RigidWheel`): Coulomb, or regularised by the interface slip,
        ``mu (1 - exp(-|j| / K_j))`` (:mod:`terramech.continuum.contact`).
    slip_modulus : float
        K_j of the regularised law [m]; 25 mm is a sandy loam's Janosi K (an assumption).

    Returns
    -------
    WheelRun
        Time histories, :meth:`WheelRun.steady_state` (a detected window by default) and
        :meth:`WheelRun.distributions`.

    Warns
    -----
    FarWallWarning
        If the roll (so the averaging window) ends with the axle less than
        :data:`FAR_WALL_CLEARANCE` radii from the far wall; the message names the bed or roll
        that would not.

    Examples
    --------
    >>> run = simulate_wheel("norfolk-sandy-loam", load=500.0, slip=0.2, kind="drucker-prager",
    ...     beta_policy="raw", radius=0.15, width=0.2, speed=1.0, dx=0.05, bed=(0.6, 0.15),
    ...     headroom=0.1, roll_distance=0.1, settle_time=0.02, load_time=0.05,
    ...     speed_time=0.02)
    >>> sorted(run.steady_state())[:3], run.history["time"].size > 100
    (['angular_speed', 'contact_length', 'contact_nodes'], True)
    """
    return _simulate(dict(locals()))  # this call's arguments (no other local exists yet)


def _simulate(call: dict[str, Any], *, three_d: bool = False) -> WheelRun:
    """The run of :func:`simulate_wheel` and ``simulate_wheel_3d`` (``call``: its arguments)."""
    from terramech.continuum import checkpoint as _ck

    c = call
    radius, width, speed, roll, dx = (
        c[k] for k in ("radius", "width", "speed", "roll_distance", "dx")
    )
    ramp = speed * c["speed_time"] / 2.0
    check_range("speed", speed, unit="m s^-1", gt=0.0)
    bed = c["bed"]  # None: long enough for the roll
    L, H = default_bed(radius, roll, start=c["start"], ramp_distance=ramp) if bed is None else bed
    L = float(check_range("bed length", L, unit="m", gt=0.0))
    H = float(check_range("bed depth", H, unit="m", gt=0.0))
    check_range("roll_distance", roll, unit="m", gt=0.0)
    check_range("headroom", c["headroom"], unit="m", gt=0.0)
    if three_d:
        check_range("side_margin", c["side_margin"], unit="m", gt=0.0)
        check_range("width", width, unit="m", gt=0.0)
    kind, walls, policy = c["kind"], c["walls"], c["beta_policy"]
    material = c["material"]
    rec = catalogue.material(material) if isinstance(material, str) else dict(material)
    if policy == "calibrated":  # refused in 3D; in 2D it warns for another grid or walls
        if three_d:
            raise ParameterError(
                "beta_policy must be 'raw' or 'plane-strain' in 3D, got 'calibrated' (the "
                "'calibrated' 2D beta is for 2D runs: it was fitted so that 2D matches 3D)"
            )
        beta_calibration(rec, kind=kind, dx=dx, walls=walls)
    model = material_model(rec, kind=kind, beta_policy=policy)
    mu = float(rec["rim_friction"] if c["friction"] is None else c["friction"])
    k0_ = float(rec["k0"]) if c["k0"] is None else c["k0"]
    ppc, box = c["particles_per_cell"], (L, H + c["headroom"])
    soil = {"density": float(rec["density"]), "dx": dx, "particles_per_cell": ppc}
    soil |= {"walls": walls, "k0": k0_, "cfl": c["cfl"]}
    sim: Any
    if three_d:
        from terramech.continuum.mpm3d import ReferenceMPM3D
        from terramech.continuum.wheel3d import RigidWheel3D

        Z = 0.5 * width + c["side_margin"]
        sim = ReferenceMPM3D(model, box=(*box, Z), soil_size=(L, H, Z), **soil)
    else:
        sim = ReferenceMPM(model, box=box, soil_size=(L, H), **soil)
    x0 = _start_position(L, radius, c["start"], ramp, roll)
    surface = sim.lo + H
    keys = "radius width load slip speed mass settle_time load_time hold_time speed_time"
    given: dict[str, Any] = {k: c[k] for k in (*keys.split(), "friction_law", "slip_modulus")}
    given |= {"friction": mu, "surface": surface, "center": (sim.lo + x0, surface + radius)}
    wheel = RigidWheel3D(**given, plane=sim.lo) if three_d else RigidWheel(**given)
    sim.bodies.append(wheel)
    t_end = wheel.roll_start + roll / speed
    n_steps = int(np.ceil(t_end / sim.dt - 1e-9))
    t_move = wheel.settle_time + wheel.load_time + wheel.hold_time
    solver, threads, device = c["solver"], c["threads"], c["device"]
    if solver not in ("reference", "warp", "auto"):
        raise ParameterError(f"solver must be 'reference', 'warp' or 'auto', got {solver!r}")
    stepper: Any = sim
    if solver != "reference":
        warp: Any = WarpMPM
        if three_d:
            from terramech.continuum.fast3d import WarpMPM3D as warp
        if solver == "warp":
            check_device(device)  # a device this machine lacks is an error, not the reference
            stepper = warp(sim, threads=threads, device=device)
        else:
            stepper = _ck.auto_stepper(sim, threads=threads, device=device, warp=warp)
        solver = "reference" if stepper is sim else "warp"
    compared = {k: v for k, v in call.items() if k not in _ck.NOT_COMPARED}
    compared.update(
        material=_ck.material_parameters(rec),
        friction=mu,
        k0=k0_,
        start=x0,
        bed=(L, H),
        mass=wheel.mass,
        solver=solver,
        dt=sim.dt,
        particles=sim.n_particles,
        steps=n_steps,
    )
    snapshots = c.get("snapshots")
    roll_half = wheel.roll_start + 0.5 * (t_end - wheel.roll_start)
    try:
        _ck.run_steps(
            stepper,
            wheel,
            n_steps=n_steps,
            t_end=t_end,
            t_move=t_move,
            load_damping=c["load_damping"],
            parameters=compared,
            solver=solver,
            info={"threads": getattr(stepper, "threads", 1), "device": device},
            progress=c["progress"],
            checkpoint=c.get("checkpoint"),
            checkpoint_every=c.get("checkpoint_every"),
            restart=c.get("restart"),
            snapshots=snapshots,
            snapshot_times=()
            if snapshots is None
            else _ck.snapshot_schedule(
                c["snapshot_every"], t_end=t_end, defaults=[t_move, roll_half, t_end]
            ),
            bed=(L, H),
            spacing=dx / ppc,
        )
    finally:
        if stepper is not sim:
            stepper.close()
    params: dict[str, Any] = {"dimension": 3} if three_d else {}
    params |= {"material": rec.get("id", "custom"), "kind": kind, "beta_policy": policy}
    params |= {"friction_angle": float(model.friction_angle), "rim_friction": mu}
    params |= {k: c[k] for k in ("friction_law", "slip_modulus")} | {"k0": k0_}
    params |= {k: c[k] for k in ("radius", "width", "load", "slip", "speed", "dx")}
    params |= {"dt": sim.dt, "bed": [L, H]}
    if three_d:
        params |= {"side_margin": c["side_margin"], "domain_width": Z}
    params |= {"headroom": c["headroom"], "roll_distance": roll, "start": x0}
    params["schedule"] = [c[k] for k in ("settle_time", "load_time", "hold_time", "speed_time")]
    params |= {"wheel_mass": wheel.mass, "particles_per_cell": ppc}
    params |= {k: c[k] for k in ("load_damping", "walls")} | {"solver": solver}
    params |= {"particles": sim.n_particles, "steps": n_steps}
    if three_d:
        params["forces"] = "half wheel"
    return WheelRun(wheel.history(), wheel.roll_start, (roll_half, t_end), params, wheel, stepper)


def wheel_traction_curve(
    material: str | Mapping[str, Any],
    *,
    load: float,
    slips: Sequence[float],
    beta_policy: BetaPolicy,
    window: Literal["auto", "second-half"] = "auto",
    **options: Any,
) -> TractionCurve:
    """A :class:`~terramech.TractionCurve` from one 2D wheel run per slip.

    Parameters
    ----------
    material : str or mapping
        Catalogue material id or record.
    load : float
        Vertical load on the whole wheel [N].
    slips : sequence of float
        ASAE S296 travel reductions to simulate [-].
    beta_policy : {"raw", "plane-strain", "calibrated"}
        The 2D beta policy (see :func:`simulate_wheel`).
    window : {"auto", "second-half"}
        The averaging window of :meth:`WheelRun.steady_state`.
    **options
        Further keywords of :func:`simulate_wheel` (radius [m], width [m], dx [m], ...).

    Returns
    -------
    TractionCurve
        Model ``"continuum-2d"``: steady-state means over each roll's ``window``
        (``extras``: its start ``steady_start`` [s], ``steady_reached`` 1 or 0 and the net
        traction's drift across it; a note names the slips without a steady state),
        for the whole wheel (plane-strain per-metre values times the width ``b``; the CEL paper's
        half wheel is half of them). Gross traction is ``T / R`` and motion resistance
        ``GT - NT`` (S296); the CEL paper's signed split and the standard errors are in
        ``extras``. Zero condition: the wheel radius.
    """
    s = np.asarray([float(check_slip(v)) for v in slips], dtype=float)
    runs = [
        simulate_wheel(material, load=load, slip=float(v), beta_policy=beta_policy, **options)
        for v in s
    ]
    stats = [r.steady_state(window) for r in runs]
    extras = {
        "steady_start": np.array([st.window[0] for st in stats]),
        "steady_reached": np.array([float(st.reached) for st in stats]),
        "net_traction_drift": np.array([st.drift for st in stats]),
    }
    missed = [float(v) for v, st in zip(s, stats, strict=True) if not st.reached]
    p = runs[0].parameters
    notes = (
        "2D plane strain: forces are per metre of the MPM times the wheel width",
        f"2D beta policy: {beta_policy} (beta = {p['friction_angle']:.2f} deg)",
        (
            "pure Coulomb rim contact: net traction depends little on slip once the rim "
            "slides over the whole contact"
            if p["friction_law"] == "coulomb"
            else f"regularised rim friction, slip modulus K_j = {p['slip_modulus']:g} m"
        ),
        *([f"no steady state reached at slips {missed} (window {window})"] if missed else []),
    )
    return _curve("continuum-2d", s, load, runs, stats, 1.0, extras, notes)


def _curve(
    model: str,
    s: Array,
    load: float,
    runs: Sequence[WheelRun],
    stats: Sequence[SteadyState],
    factor: float,
    more: dict[str, Array],
    notes: tuple[str, ...],
) -> TractionCurve:
    """The :class:`~terramech.TractionCurve` of wheel runs at slips ``s`` [-] (2D and 3D).

    The steady-state means ``stats`` times ``factor`` (3D: 2, the whole wheel from the
    simulated half; sinkage and contact length as they are), the common ``extras`` and
    ``more`` of them.
    """

    def col(name: str, which: int = 0) -> Array:
        return np.array([st[name][which] for st in stats])

    R = float(runs[0].parameters["radius"])
    nt, torque = factor * col("net_traction"), factor * col("torque")
    gt = torque / R
    extras = {
        "net_traction_sem": factor * col("net_traction", 1),
        "torque_sem": factor * col("torque", 1),
        "sinkage_sem": col("sinkage", 1),
        "vertical_force": factor * col("vertical_force"),
        "friction_driving": factor * col("tangential_forward"),
        "soil_strength_driving": factor * col("normal_forward"),
        "contact_motion_resistance": -factor
        * (col("normal_backward") + col("tangential_backward")),
    } | more
    units = {"sinkage_sem": "m", "torque_sem": "N m", "steady_start": "s", "steady_reached": "-"}
    p = dict(runs[0].parameters)
    p.pop("slip")
    return TractionCurve(
        model=model,
        slip=s,
        load=np.full_like(s, load),
        sinkage=col("sinkage"),
        contact_length=col("contact_length"),
        gross_traction=gt,
        motion_resistance=gt - nt,
        net_traction=nt,
        torque=torque,
        rolling_radius=np.full_like(s, R),
        slip_index=slip_index_from_travel_reduction(s, R),
        zero_condition=ZeroCondition(R, "rigid wheel radius (geometric)"),
        parameters={"options": p},
        extras=extras,
        extra_units={k: units.get(k, "N") for k in extras},
        notes=notes,
    )
