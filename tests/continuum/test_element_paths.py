"""Element tests: material points on drained triaxial (compression, extension) and undrained paths.

A conventional (stress-controlled) triaxial test drives the axial log strain in increments
and holds the lateral stress at the confining pressure: each increment solves for the lateral
strain that gives ``sigma_2 = sigma_3 = -sigma_c`` (vectorised regula falsi over a few
confining pressures at once), through :func:`terramech.continuum.return_mapping` with the
total volume ratio ``J`` of the path. An isotropic leg solves for the volumetric strain that
gives a target pressure. Principal directions are fixed, so log strains add and the plastic
strain is the total log strain minus the returned elastic one: the checks below measure
plastic strains from the path, not from the model's bookkeeping.

Checks, each against the model's own functions (``hardening``, ``cap_position``, ``surfaces``,
``envelope``), never against the catalogue's table numbers (which may change):

- linear Drucker-Prager: the peak deviator equals the cone's prediction at each confinement,
  ``q_f = (sigma_c tan(beta) + d) / (1 - tan(beta) / 3)`` (the path ``p = sigma_c + q/3`` meets
  ``q = p tan(beta) + d``), is reached and kept (perfect plasticity: ``q/p`` stays on the cone's
  slope ``tan(beta) + d/p``), and the plastic flow dilates as ``d eps_v^p / d eps_q^p =
  tan(psi)``;
- the cap: an isotropic leg follows the hardening law ``p = p_b(eps_v^p)`` on the cap and is
  elastic below ``p_b(0)``; a triaxial leg from the normally consolidated state compacts and
  hardens, stays on the composite yield surface at the cap position ``p_a`` of its measured
  plastic volumetric strain, flows normally to the cap (associated flow), and ends on the
  surface, below the shear line, with that ``p_a``;
- triaxial extension (the cone): with ABAQUS's K = 1 the same cone bounds extension, met at
  ``q_f = (sigma_c tan(beta) + d) / (1 + tan(beta) / 3)``, with the same flow rule;
- undrained (constant total volume) shear: the cone keeps ``p`` while elastic and, on the cone,
  raises it by ``(K / J) tan(psi) d eps_q^p`` (the plastic dilation taken back elastically);
  the cap's normally consolidated soil is contractive, ``p`` falls while the cap hardens, and
  the path stops at the cap's top ``p = p_a``, where associated flow on the cap is isochoric.
"""

from collections.abc import Callable

import numpy as np
import pytest

from terramech.continuum import DruckerPrager, invariants, material_model, return_mapping
from terramech.continuum.constitutive import CAP, ELASTIC, SHEAR, TRANSITION

Array = np.ndarray


def _solve_increasing(f: Callable[[Array], Array], lo: Array, hi: Array, tol: Array) -> Array:
    """Roots of the increasing residuals ``f`` (vectorised Illinois regula falsi)."""
    flo, fhi = f(lo), f(hi)
    for _ in range(60):  # widen the brackets that miss the root
        low, high = flo > 0, fhi < 0
        if not (low.any() or high.any()):
            break
        w = hi - lo
        lo, hi = np.where(low, lo - w, lo), np.where(high, hi + w, hi)
        flo, fhi = f(lo), f(hi)
    else:
        raise AssertionError("no bracket")
    kept = np.zeros(lo.shape)
    for _ in range(200):
        denom = fhi - flo
        safe = np.where(denom > 0, denom, 1.0)
        x = np.where(denom > 0, (lo * fhi - hi * flo) / safe, 0.5 * (lo + hi))
        fx = f(x)
        if np.all(np.abs(fx) <= tol):
            return x
        up = fx > 0
        side = np.where(up, 1.0, -1.0)
        hi, fhi = np.where(up, x, hi), np.where(up, fx, fhi)
        lo, flo = np.where(up, lo, x), np.where(up, flo, fx)
        flo = np.where(up & (kept == 1.0), 0.5 * flo, flo)  # Illinois: the same end kept twice
        fhi = np.where(~up & (kept == -1.0), 0.5 * fhi, fhi)
        kept = side
    raise AssertionError("regula falsi did not converge")


class MaterialPoints:
    """Material points on coaxial paths (principal axes fixed), one row per point."""

    def __init__(self, model, n):
        self.model = model
        self.elastic = np.zeros((n, 3))  # principal elastic log strains [-]
        self.total = np.zeros((n, 3))  # principal total log strains [-]
        self.eps_vp = np.zeros(n)  # the model's plastic volumetric strain [-]
        self.rows = []

    def _try(self, de):
        total = self.total + de
        J = np.exp(total.sum(axis=1))
        return return_mapping(self.model, self.elastic + de, J, self.eps_vp), total, J

    def _accept(self, de):
        r, total, J = self._try(de)
        self.elastic, self.total, self.eps_vp = r.strain, total, r.eps_vp
        p, q = invariants(r.stress)
        plastic = total - r.strain
        dev = plastic - plastic.mean(axis=1, keepdims=True)
        self.rows.append(
            {
                "p": p,
                "q": q,
                "stress": r.stress,
                "surface": r.surface,
                "eps_vp": r.eps_vp,
                # measured from the path: total minus elastic, compaction positive
                "plastic_volumetric": -plastic.sum(axis=1),
                "plastic_shear": np.sqrt(2.0 / 3.0) * np.linalg.norm(dev, axis=1),
                "elastic_volumetric_check": -r.strain.sum(axis=1) - p * J / self.model.bulk_modulus,
            }
        )

    def isotropic(self, p_target):
        """One increment to the pressure ``p_target`` [Pa] under equal principal stresses."""

        def residual(y):
            r, _, _ = self._try(np.repeat(y[:, None], 3, axis=1))
            return p_target - invariants(r.stress)[0]  # grows with the (extension) strain y

        n = p_target.shape
        y = _solve_increasing(residual, np.full(n, -0.05), np.full(n, 0.01), 1e-10 * p_target)
        self._accept(np.repeat(y[:, None], 3, axis=1))

    def triaxial(self, axial, sigma_c):
        """One axial log-strain increment ``axial`` [-] (< 0: compression) at lateral stress
        ``-sigma_c`` [Pa]."""

        def strain(x):
            return np.stack([np.full_like(x, axial), x, x], axis=1)

        def residual(x):
            r, _, _ = self._try(strain(x))
            return r.stress[:, 1] + sigma_c  # grows with the lateral (extension) strain x

        n = sigma_c.shape
        a = abs(axial)
        x = _solve_increasing(residual, np.full(n, -0.5 * a), np.full(n, 2.0 * a), 1e-10 * sigma_c)
        self._accept(strain(x))

    def undrained(self, axial):
        """One axial log-strain increment ``axial`` [-] at constant total volume (the lateral
        log strains take ``-axial / 2`` each, so ``J`` stays where it is)."""
        self._accept(np.tile([axial, -0.5 * axial, -0.5 * axial], (self.total.shape[0], 1)))

    def column(self, name):
        return np.array([row[name] for row in self.rows])


def _consolidate(points, sigma_c, steps):
    for k in range(1, steps + 1):
        points.isotropic(sigma_c * k / steps)
    points.rows.clear()


# ------------------------------------------------------------------ linear Drucker-Prager
DP_SOILS = {
    # the seed's Norfolk sandy loam as the linear cone (raw beta 59.41 deg, d = 0, psi = 0)
    "norfolk": (material_model("norfolk-sandy-loam", kind="drucker-prager"), [4e3, 8e3, 16e3]),
    # a cohesive, dilatant cone with Poisson's ratio (the lateral strain does work here)
    "cohesive-dilatant": (
        DruckerPrager(
            youngs_modulus=326e3,
            poisson_ratio=0.3,
            friction_angle=40.0,
            cohesion=2e3,
            dilation_angle=10.0,
        ),
        [2e3, 5e3, 10e3],
    ),
}


def _consolidated_cone(name):
    """The cone ``name`` of :data:`DP_SOILS`, its confining pressures [Pa] and its points,
    consolidated isotropically to them."""
    model, pressures = DP_SOILS[name]
    sigma_c = np.array(pressures)
    points = MaterialPoints(model, sigma_c.size)
    _consolidate(points, sigma_c, 5)
    return model, sigma_c, points


def _elastic_then_shear(surface):
    """Each point (column) is elastic for more than three increments, then on the cone to the
    end; returns the first shear increment of each."""
    first = np.argmax(surface == SHEAR, axis=0)
    assert np.all(surface[-1] == SHEAR) and np.all(first > 3)
    for j, f in enumerate(first):
        assert np.all(surface[:f, j] == ELASTIC)
        assert np.all(surface[f:, j] == SHEAR)
    return first


@pytest.mark.parametrize("name", DP_SOILS)
def test_drucker_prager_triaxial_peaks_on_the_cone_and_stays(name):
    model, sigma_c, points = _consolidated_cone(name)
    for _ in range(120):
        points.triaxial(-0.002, sigma_c)
    p, q, surface = points.column("p"), points.column("q"), points.column("surface")
    stress = points.column("stress")
    # stress control: both lateral stresses held at the confining pressure
    lateral = np.broadcast_to(-sigma_c, stress.shape[:2])
    np.testing.assert_allclose(stress[:, :, 1], lateral, rtol=1e-9)
    np.testing.assert_allclose(stress[:, :, 2], lateral, rtol=1e-9)
    np.testing.assert_allclose(p, sigma_c + q / 3.0, rtol=1e-9)  # the drained path
    tb = np.tan(np.radians(model.friction_angle))
    d = model.cohesion
    q_f = (sigma_c * tb + d) / (1.0 - tb / 3.0)  # the path meets the cone
    # elastic up to the cone, then on it (shear) for the rest of the leg at every confinement
    first = _elastic_then_shear(surface)
    for j in range(sigma_c.size):
        assert np.all(q[: first[j], j] < q_f[j])
        # the peak is the cone's prediction, and perfect plasticity keeps it
        np.testing.assert_allclose(q[first[j] :, j], np.full(q.shape[0] - first[j], q_f[j]),
                                   rtol=1e-9)  # fmt: skip
        np.testing.assert_allclose(q[first[j] :, j] / p[first[j] :, j],
                                   tb + d / p[first[j] :, j], rtol=1e-9)  # fmt: skip
    np.testing.assert_allclose(q.max(axis=0), q_f, rtol=1e-9)
    # the flow rule, from the path's plastic strains: d eps_v^p / d eps_q^p = tan(psi)
    # (eps_v^p compaction positive, so dilation is negative)
    ev, eq = points.column("plastic_volumetric"), points.column("plastic_shear")
    dev, deq = np.diff(ev, axis=0), np.diff(eq, axis=0)
    flowing = (surface[1:] == SHEAR) & (surface[:-1] == SHEAR)
    assert flowing.sum() > 100
    tp = np.tan(np.radians(model.dilation_angle))
    np.testing.assert_allclose(-dev[flowing], tp * deq[flowing], rtol=1e-7, atol=1e-12)
    np.testing.assert_allclose(points.column("eps_vp"), ev, atol=1e-12)


# ------------------------------------------------------------------ the cap
CAP_SOIL = material_model("norfolk-sandy-loam")  # kind="cap", the 3D (raw) beta


def test_cap_isotropic_leg_follows_the_hardening_law():
    m = CAP_SOIL
    pb0 = float(m.hardening(0.0))
    target = 8.0 * pb0
    points = MaterialPoints(m, 1)
    for k in range(1, 33):
        points.isotropic(np.array([target * k / 32]))
    p = points.column("p")[:, 0]
    q = points.column("q")[:, 0]
    surface = points.column("surface")[:, 0]
    evp = points.column("plastic_volumetric")[:, 0]
    np.testing.assert_allclose(p, target * np.arange(1, 33) / 32, rtol=1e-9)
    assert np.max(q) < 1e-9 * target
    # elastic below the initial yield pressure, on the cap above it
    below = p < pb0 * (1.0 - 1e-9)
    assert below.sum() >= 3 and np.all(surface[below] == ELASTIC)
    np.testing.assert_allclose(evp[below], 0.0, atol=1e-12)
    on = p > pb0 * (1.0 + 1e-9)
    assert on.sum() >= 25 and np.all(surface[on] == CAP)
    # on the cap at q = 0 the pressure is p_b of the measured plastic volumetric strain
    np.testing.assert_allclose(p[on], m.hardening(evp[on]), rtol=1e-9)
    np.testing.assert_allclose(points.column("eps_vp")[:, 0], evp, atol=1e-12)
    assert np.all(np.diff(evp[on]) > 0)
    # the leg crosses several segments of the model's table
    crossed = (m.hardening_strain > evp[on][0]) & (m.hardening_strain < evp[-1])
    assert crossed.sum() >= 2


def test_cap_triaxial_leg_hardens_and_ends_on_the_surface_with_its_cap_position():
    m = CAP_SOIL
    pb0 = float(m.hardening(0.0))
    sigma_c = pb0 * np.array([1.5, 2.0, 3.0])  # normally consolidated: on the cap at the start
    points = MaterialPoints(m, sigma_c.size)
    _consolidate(points, sigma_c, 6)
    evp0 = points.eps_vp.copy()
    for _ in range(30):
        points.triaxial(-0.012, sigma_c)
    p, q, surface = points.column("p"), points.column("q"), points.column("surface")
    stress = points.column("stress")
    lateral = np.broadcast_to(-sigma_c, stress.shape[:2])
    np.testing.assert_allclose(stress[:, :, 1], lateral, rtol=1e-9)
    np.testing.assert_allclose(stress[:, :, 2], lateral, rtol=1e-9)
    evp = points.column("plastic_volumetric")
    np.testing.assert_allclose(points.column("eps_vp"), evp, atol=1e-12)
    pa = m.cap_position(evp)  # the cap position of the measured plastic strain
    Fs, Ft, Fc = m.surfaces(p, q, pa)
    # every state is plastic and lies on the composite surface at that p_a
    assert np.all(np.isin(surface, [SHEAR, TRANSITION, CAP]))
    np.testing.assert_allclose(q, m.envelope(p, pa), rtol=1e-7, atol=1e-7 * pb0)
    own = np.select([surface == CAP, surface == TRANSITION], [Fc, Ft], Fs)
    assert np.max(np.abs(own) / pa) < 1e-8
    cap = surface == CAP
    assert np.all(p[cap] >= pa[cap] * (1.0 - 1e-9))
    # compression on the cap compacts and hardens it
    assert np.all(evp[0] > evp0) and np.all(np.diff(evp[cap.all(axis=1)], axis=0) > 0)
    assert np.all(pa[-1] > 1.5 * m.cap_position(evp0))
    # associated flow on the cap: d eps_v^p / d eps_q^p = c^2 (p - p_a) / (R^2 q)
    b = np.radians(m.friction_angle)
    c = 1.0 + m.transition - m.transition / np.cos(b)
    R = m.cap_eccentricity
    both = cap[1:] & cap[:-1]
    dev = np.diff(evp, axis=0)[both]
    deq = np.diff(points.column("plastic_shear"), axis=0)[both]
    normal = c**2 * (p[1:] - pa[1:])[both] / (R**2 * q[1:][both])
    assert both.sum() > 30
    np.testing.assert_allclose(dev, normal * deq, rtol=1e-6, atol=1e-12)
    # the leg ends on the surface at its cap position, below the shear line
    assert np.all(np.isin(surface[-1], [SHEAR, TRANSITION, CAP]))
    assert np.all(np.abs(own[-1]) < 1e-8 * pa[-1])
    assert np.all(Fs[-1] <= 1e-8 * pa[-1])
    tb = np.tan(b)
    assert np.all(q[-1] < (sigma_c * tb + m.cohesion) / (1.0 - tb / 3.0))


# ------------------------------------------------------------------ extension, undrained
@pytest.mark.parametrize("name", DP_SOILS)
def test_drucker_prager_triaxial_extension_meets_the_same_cone(name):
    # ABAQUS's K = 1 (the only flow-stress ratio implemented): the cone has one strength in
    # compression and extension, so the extension path p = sigma_c - q/3 meets q = p tan(beta)
    # + d at q_f = (sigma_c tan(beta) + d) / (1 + tan(beta) / 3), below the compression peak
    model, sigma_c, points = _consolidated_cone(name)
    for _ in range(120):
        points.triaxial(+0.002, sigma_c)  # the axial strain extends
    p, q, surface = points.column("p"), points.column("q"), points.column("surface")
    stress = points.column("stress")
    lateral = np.broadcast_to(-sigma_c, stress.shape[:2])
    np.testing.assert_allclose(stress[:, :, 1], lateral, rtol=1e-9)
    np.testing.assert_allclose(p, sigma_c - q / 3.0, rtol=1e-9)  # the extension path
    assert np.all(stress[:, :, 0] > stress[:, :, 1])  # the axial stress is the major one
    tb = np.tan(np.radians(model.friction_angle))
    d = model.cohesion
    q_ext = (sigma_c * tb + d) / (1.0 + tb / 3.0)
    first = _elastic_then_shear(surface)
    for j in range(sigma_c.size):
        np.testing.assert_allclose(q[first[j] :, j], q_ext[j], rtol=1e-9)
    assert np.all(q_ext < (sigma_c * tb + d) / (1.0 - tb / 3.0))  # below compression's peak
    # the same flow rule as in compression
    ev, eq = points.column("plastic_volumetric"), points.column("plastic_shear")
    flowing = (surface[1:] == SHEAR) & (surface[:-1] == SHEAR)
    assert flowing.sum() > 100
    tp = np.tan(np.radians(model.dilation_angle))
    np.testing.assert_allclose(-np.diff(ev, axis=0)[flowing], tp * np.diff(eq, axis=0)[flowing],
                               rtol=1e-7, atol=1e-12)  # fmt: skip


@pytest.mark.parametrize("name", DP_SOILS)
def test_drucker_prager_undrained_shear(name):
    # constant total volume from an isotropic state p0: while elastic, the volumetric elastic
    # strain and so p stay put; on the cone, plastic dilation tan(psi) d eps_q^p must be taken
    # back by elastic compression, so p grows by (K / J) tan(psi) d eps_q^p and q climbs the
    # cone with it (the undrained strength of a dilatant soil grows without bound); with
    # psi = 0 (the seed's soils) p stays at p0 and q stops at p0 tan(beta) + d
    model, sigma_c, points = _consolidated_cone(name)
    J0 = np.exp(points.total.sum(axis=1))
    for _ in range(150):
        points.undrained(-0.002)
    np.testing.assert_allclose(np.exp(points.total.sum(axis=1)), J0, rtol=1e-12)
    p, q, surface = points.column("p"), points.column("q"), points.column("surface")
    tb = np.tan(np.radians(model.friction_angle))
    tp = np.tan(np.radians(model.dilation_angle))
    d = model.cohesion
    first = _elastic_then_shear(surface)
    for j in range(sigma_c.size):
        np.testing.assert_allclose(p[: first[j], j], sigma_c[j], rtol=1e-9)  # elastic: p0
        np.testing.assert_allclose(q[first[j] :, j], p[first[j] :, j] * tb + d, rtol=1e-9)
    on = (surface[1:] == SHEAR) & (surface[:-1] == SHEAR)
    assert on.sum() > 100
    dp = np.diff(p, axis=0)[on]
    deq = np.diff(points.column("plastic_shear"), axis=0)[on]
    K = np.broadcast_to(model.bulk_modulus / J0, surface.shape)[1:][on]
    np.testing.assert_allclose(dp, K * tp * deq, rtol=1e-6, atol=1e-9 * sigma_c.max())
    if model.dilation_angle == 0.0:
        np.testing.assert_allclose(p, np.broadcast_to(sigma_c, p.shape), rtol=1e-9)
        np.testing.assert_allclose(q.max(axis=0), sigma_c * tb + d, rtol=1e-9)
    else:
        assert np.all(p[-1] > 1.4 * sigma_c) and np.all(np.diff(p[1:], axis=0)[on[1:]] > 0)


def test_cap_undrained_shear_of_a_normally_consolidated_soil_ends_at_the_cap_top():
    # a loose (normally consolidated) soil sheared at constant volume: plastic compaction on
    # the cap must be taken back by elastic expansion, so p falls while q and p_a grow, until
    # the state reaches the top of the cap, p = p_a, where associated flow on the cap is
    # isochoric (d eps_v^p / d eps_q^p = c^2 (p - p_a) / (R^2 q) = 0): the undrained
    # critical state, after which nothing changes
    m = CAP_SOIL
    pb0 = float(m.hardening(0.0))
    sigma_c = pb0 * np.array([1.5, 2.0, 3.0])
    points = MaterialPoints(m, sigma_c.size)
    _consolidate(points, sigma_c, 6)
    J0 = np.exp(points.total.sum(axis=1))
    evp0 = points.eps_vp.copy()
    for _ in range(150):
        points.undrained(-0.002)
    np.testing.assert_allclose(np.exp(points.total.sum(axis=1)), J0, rtol=1e-12)
    p, q, surface = points.column("p"), points.column("q"), points.column("surface")
    evp = points.column("plastic_volumetric")
    np.testing.assert_allclose(points.column("eps_vp"), evp, atol=1e-12)
    pa = m.cap_position(evp)
    # plastic from the first increment (on the cap at the start), always on the cap, on the
    # composite surface at the cap position of the measured plastic strain
    assert np.all(surface == CAP)
    np.testing.assert_allclose(q, m.envelope(p, pa), rtol=1e-7, atol=1e-7 * pb0)
    assert np.all(p >= pa * (1.0 - 1e-9))
    # contractive: p falls, the cap hardens, q grows
    assert np.all(np.diff(p, axis=0) < 0) and np.all(np.diff(evp, axis=0) > 0)
    assert np.all(np.diff(q, axis=0) > 0) and np.all(evp[0] > evp0)
    assert np.all(p[-1] < 0.9 * sigma_c)
    # the elastic volumetric strain took back every plastic compaction: K/J (eps_v^p - e0)
    np.testing.assert_allclose(p[-1] - p[0], -(m.bulk_modulus / J0) * (evp[-1] - evp[0]),
                               rtol=1e-6)  # fmt: skip
    # the end: the cap top, and the path has stopped
    np.testing.assert_allclose(p[-1], pa[-1], rtol=1e-5)
    assert np.all(np.abs(np.diff(p, axis=0)[-1]) < 1e-3 * np.abs(p[-1] - p[0]))
