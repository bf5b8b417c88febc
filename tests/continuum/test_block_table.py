"""The seed's Table 2 study (Block's tests): its bookkeeping, and the full study (slow).

The fast tests build a BlockTable from made-up summaries (so every number is known) and
check the grid, the TractionCurve, the seed's split, the slip conventions and the outputs.
The slow tests run all eight conditions (on the old settings and on today's defaults) and check
the seed's qualitative findings.
"""

import json

import numpy as np
import pytest

from terramech.analysis.block_table import (
    SEED_POINT,
    TABLE2,
    BlockTable,
    block_table,
    table_slip,
)
from terramech.errors import ParameterError


def _summary(load, slip, nt):
    steady = {
        "net_traction": [nt, 0.01 * nt],
        "torque": [0.5 * (nt + 0.1 * load), 1.0],
        "sinkage": [1e-5 * load, 1e-4],
        "vertical_force": [load, 2.0],
        "contact_length": [0.2, 0.01],
        "normal_forward": [0.2 * nt, 3.0],
        "normal_backward": [-0.3 * nt, 4.0],
        "tangential_forward": [1.1 * nt, 0.0],
        "tangential_backward": [0.0, 0.0],
    }
    params = {"radius": 0.5, "width": 0.3, "speed": 0.15, "dx": 0.02, "load": load,
              "slip": slip, "beta_policy": "plane-strain", "friction_angle": 48.81,
              "kind": "cap", "solver": "reference"}  # fmt: skip
    return {"parameters": params, "steady": steady, "window": [1.0, 2.0], "reached": True,
            "rut_depth": 0.01}  # fmt: skip


def _table(nt_of, convention="s296", material="norfolk-sandy-loam"):
    summaries = tuple(_summary(w, s, nt_of(w, s)) for _, w, s in TABLE2)
    return BlockTable(material, convention, TABLE2, summaries)


def test_grid_curve_and_split_from_known_summaries():
    bt = _table(lambda w, s: 0.2 * w + 1000.0 * s)
    assert bt.loads.tolist() == [2900.0, 5800.0, 8700.0, 11600.0]
    assert bt.table_slips.tolist() == [0.111, 0.23] and bt.slips.tolist() == [0.111, 0.23]
    nt, sem = bt.values("net_traction")
    assert nt[1, 1] == pytest.approx(0.2 * 5800 + 230) and sem[1, 1] == pytest.approx(
        0.01 * nt[1, 1]
    )
    mr, mr_sem = bt.values("contact_motion_resistance")
    np.testing.assert_allclose(mr, 0.3 * nt)  # -(normal_backward + tangential_backward)
    assert mr_sem[0, 0] == pytest.approx(4.0)
    split = bt.values("friction_driving")[0] + bt.values("soil_strength_driving")[0] - mr
    np.testing.assert_allclose(split, nt)  # the seed's split closes on NT here by construction
    curve = bt.curve()
    assert curve.shape == (4, 2) and curve.model == "continuum-2d"
    np.testing.assert_allclose(curve.gross_traction, bt.values("torque")[0] / 0.5)
    np.testing.assert_allclose(curve.net_traction + curve.motion_resistance, curve.gross_traction)
    np.testing.assert_allclose(curve.load[:, 0], bt.loads)
    assert curve.extras["block_slip"][0].tolist() == [0.111, 0.23]
    assert curve.zero_condition.reference_radius == 0.5
    tr = bt.trends()
    assert tr["grows_with_load"] == [True, True] and all(tr["higher_slip_not_lower"])
    seed = bt.seed_comparison()
    assert seed["label"] == "B2" and seed["seed"] == 1700.0 and seed["seed_half_wheel"] == 850.0
    assert seed["simulated"] == pytest.approx(nt[1, 1])
    assert _table(lambda w, s: w, material="decatur-clay-loam").seed_comparison() is None


def test_trends_report_a_failure_honestly():
    bt = _table(lambda w, s: 0.2 * w - 1000.0 * s if w < 8000 else 100.0)
    tr = bt.trends()
    assert tr["grows_with_load"] == [False, False]
    assert tr["higher_slip_not_lower"] == [False, False, True, True]


def test_rows_units_json_and_conventions():
    bt = _table(lambda w, s: 0.2 * w, convention="sae")
    assert bt.slips == pytest.approx([0.111 / 1.111, 0.23 / 1.23])
    rows = bt.rows()
    assert [r["label"] for r in rows] == [c[0] for c in TABLE2]
    assert rows[0]["slip"] == pytest.approx(0.0999099) and rows[0]["block_slip"] == 0.111
    assert bt.unit_of("torque_sem") == "N m" and bt.unit_of("sinkage") == "m"
    data = json.loads(json.dumps(bt.to_dict(), allow_nan=False))
    assert data["slip_convention"] == "sae" and data["curve"]["shape"] == [4, 2]
    assert data["seed_point"]["seed"] == SEED_POINT["net_traction"]
    assert table_slip(0.23) == 0.23 and table_slip(0.23, "sae") == pytest.approx(0.23 / 1.23)
    with pytest.raises(ParameterError, match="slip convention"):
        table_slip(0.2, "iso")
    with pytest.raises(ParameterError, match="set by the conditions"):
        block_table(beta_policy="raw", load=1.0)
    with pytest.raises(ParameterError, match="empty"):
        block_table(beta_policy="raw", conditions=[])


def test_a_3d_study_says_so_in_its_curve_and_plot():
    bt = _table(lambda w, s: 0.2 * w)
    assert bt.curve().model == "continuum-2d"
    assert bt.setting() == "2D plane strain, cap, beta plane-strain, dx 20 mm, 0.15 m/s"
    for summ in bt.summaries:
        summ["parameters"].update(dimension=3, kind="drucker-prager", beta_policy="raw")
    assert bt.curve().model == "continuum-3d"
    assert bt.setting() == "3D half domain, linear Drucker-Prager, dx 20 mm, 0.15 m/s"
    assert bt.plot().get_title().endswith("\n3D half domain, linear Drucker-Prager, dx 20 mm, "
                                          "0.15 m/s")  # fmt: skip


def test_cli_sorts_the_summaries_warnings_by_their_class(capsys):
    # the block-table command reports each run's warnings by the class recorded in the summary
    # (warning_categories), not by the wording; a summary without the classes (built by hand,
    # as here) falls back to the steady-state analysis's wording
    from terramech.cli._simulate import _block_warnings

    bt = _table(lambda w, s: 0.2 * w)
    for k, summ in enumerate(bt.summaries):
        summ["warnings"] = ["vertical force 5690 N, load 5800 N", "far wall", f"own {k}"]
        summ["warning_categories"] = ["VerticalBalanceWarning", "FarWallWarning", "UserWarning"]
    bt.summaries[3]["warning_categories"][0] = "SteadyStateWarning"  # reported by the caller
    with pytest.warns(UserWarning) as said:
        _block_warnings(bt)
    err = capsys.readouterr().err
    assert "misses the load by more than 1 % at A1, A2, B1, C1, C2, D1, D2" in err
    messages = [str(w.message) for w in said]
    assert messages.count("far wall") == 8  # every condition's: said as is (merged by Python)
    assert [m for m in messages if "own" in m] == [f"{lab}: own {k}" for k, lab in
                                                  enumerate(["A1", "A2", "B1", "B2", "C1", "C2",
                                                             "D1", "D2"])]  # fmt: skip
    assert not any("5690" in m for m in messages)
    for summ in bt.summaries:  # no classes: the wording decides
        summ["warnings"] = ["net_traction reached no steady state", "is not in vertical "
                            "equilibrium: 5690 N against 5800 N", "far wall"]  # fmt: skip
        del summ["warning_categories"]
    with pytest.warns(UserWarning) as said:
        _block_warnings(bt)
    assert "at A1, A2, B1, B2, C1, C2, D1, D2" in capsys.readouterr().err
    assert [str(w.message) for w in said] == ["far wall"] * 8


# --------------------------------------------------------------------------- the study (slow)
# Settings: Block's wheel and speed, the feasibility bed (1.8 m x 0.5 m, 0.8 m roll), dx 20 mm
# (simulate_wheel's default), linear Drucker-Prager with the catalogue beta (raw, 59.41 deg:
# the feasibility study's 2D configuration, whose B2 value lies nearest the seed), Coulomb rim
# friction 0.4, Warp where installed (the numpy reference otherwise: about 10x slower). The cap
# model is not used: its Warp port was not usable when this was written, and the numpy cap
# takes several minutes per condition at this grid.
#
# Measured (2026-12, CPU, 2 threads; whole wheel, mean +- SEM, N):
#            11.1 %         23 %
#   2.9 kN   876 +- 21      890 +- 16
#   5.8 kN  1546 +- 65     1531 +- 59     (seed: 1700, i.e. 2 x 0.85 kN; ratio 0.90)
#   8.7 kN  1865 +- 153    2060 +- 137
#  11.6 kN  1442 +- 149     886 +- 130
# NT grows with load up to 8.7 kN and falls at 11.6 kN (sinkage 140-188 mm in the 0.5 m bed),
# and 23 % is not above 11.1 % at 5.8 and 11.6 kN (pure Coulomb contact: the rim slides over
# the whole contact at both slips, so NT hardly depends on slip). Both of the seed's findings
# are therefore strict xfails, with these values; the steady-state detection found 7 of the 8
# histories still drifting at the end of the 0.8 m roll.
# The figures were measured on the then-default bed (1.8 m) and frictionless walls; both are
# pinned so the test keeps its meaning (the defaults are now a longer bed and fixed walls).
STUDY = {
    "kind": "drucker-prager",
    "dx": 0.02,
    "solver": "auto",
    "bed": (1.8, 0.5),
    "walls": "slip",
}


@pytest.fixture(scope="module")
def study():
    return block_table("norfolk-sandy-loam", beta_policy="raw", **STUDY)


@pytest.mark.slow
def test_table2_force_balance_and_the_seed_point(study):
    nt, sem = study.values("net_traction")
    assert np.all(np.isfinite(nt)) and np.all(sem < 0.2 * np.abs(nt))
    # the vertical force balance holds at every condition (measured within 0.9 %; claimed 3 %)
    fy, _ = study.values("vertical_force")
    np.testing.assert_allclose(fy, study.loads[:, None] * np.ones((1, 2)), rtol=0.03)
    # the seed's one printed value, B2: measured 1531 +- 59 N against 1700 N (ratio 0.90);
    # claimed: within 25 % (the 2D plane-strain model with the raw beta is not the seed's 3D
    # cap model; tests/continuum of the 2D/3D seed case state their own tolerances)
    seed = study.seed_comparison()
    assert seed["simulated"] == pytest.approx(seed["seed"], rel=0.25)


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="NT does not grow with load at 11.6 kN: measured NT 876/1546/1865/1442 N at 11.1 % "
    "and 890/1531/2060/886 N at 23 % for 2.9/5.8/8.7/11.6 kN (2D, raw beta, Coulomb, dx 20 mm; "
    "the wheel sinks 140-188 mm at 11.6 kN)",
)
def test_table2_net_traction_grows_with_load_at_both_slips(study):
    assert study.trends()["grows_with_load"] == [True, True]


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="pure Coulomb rim friction gives NT(23 %) < NT(11.1 %) at 5.8 and 11.6 kN: measured "
    "1531 vs 1546 N and 886 vs 1442 N (2D, raw beta, dx 20 mm); the rim slides over the whole "
    "contact at both slips",
)
def test_table2_higher_slip_gives_at_least_the_net_traction(study):
    assert all(study.trends()["higher_slip_not_lower"])


# ------------------------------------------------------- the study on today's defaults (slow)
# The same study with the defaults of terramech simulate since 2026-12-18: the calibrated 2D
# beta (for the sandy loam the catalogue's 59.41 deg), fixed (sticky) bin walls and the
# derived bed (2.2 m x 0.5 m for the 0.8 m roll), linear Drucker-Prager, Coulomb rim friction
# 0.4, dx 20 mm, 0.15 m/s, the automatic steady window. About 3.5 minutes on two threads.
#
# Measured (2026-12-18, CPU, 2 threads; whole wheel, mean +- SEM, N; sinkage mm):
#            11.1 %              23 %
#   2.9 kN   910 +- 6 (47)       929 +- 7 (47)
#   5.8 kN  1650 +- 36 (79)     1726 +- 34 (80)     (seed: 1700; ratio 1.02)
#   8.7 kN  2207 +- 84 (105)    2343 +- 82 (106)
#  11.6 kN  2522 +- 141 (128)   2739 +- 134 (129)
# Both of the seed's findings hold: NT grows with load at both slips, and 23 % gives more NT
# than 11.1 % at every load (+19, +76, +136, +217 N: 1.1-2.1 combined SEM each, so the slip
# effect is modest: pure Coulomb friction slides over most of the contact at both slips).
DEFAULTS_STUDY = {"kind": "drucker-prager", "dx": 0.02, "solver": "auto"}


@pytest.fixture(scope="module")
def defaults_study():
    return block_table("norfolk-sandy-loam", beta_policy="calibrated", **DEFAULTS_STUDY)


@pytest.mark.slow
def test_table2_on_the_defaults_force_balance(defaults_study):
    nt, sem = defaults_study.values("net_traction")
    assert np.all(np.isfinite(nt)) and np.all(sem < 0.1 * np.abs(nt))
    # measured within 1.3 % (11.6 kN at 23 %); claimed 3 %
    fy, _ = defaults_study.values("vertical_force")
    np.testing.assert_allclose(fy, defaults_study.loads[:, None] * np.ones((1, 2)), rtol=0.03)


@pytest.mark.slow
def test_table2_on_the_defaults_net_traction_grows_with_load(defaults_study):
    # the seed's Fig. 8 finding; measured 910/1650/2207/2522 N (11.1 %), 929/1726/2343/2739 N
    # (23 %): each step at least 315 N
    assert defaults_study.trends()["grows_with_load"] == [True, True]


@pytest.mark.slow
def test_table2_on_the_defaults_higher_slip_gives_more_net_traction(defaults_study):
    # the seed's finding that 23 % gives more NT than 11.1 %; measured +19, +76, +136, +217 N
    # at 2.9, 5.8, 8.7, 11.6 kN
    assert all(defaults_study.trends()["higher_slip_not_lower"])


@pytest.mark.slow
def test_table2_on_the_defaults_seed_point(defaults_study):
    # B2: measured 1726 +- 34 N against the seed's 1700 N (+1.5 %); claimed: the 30 % claimed
    # for 2D in test_seed_case.py (TOLERANCE)
    seed = defaults_study.seed_comparison()
    assert seed["simulated"] == pytest.approx(seed["seed"], rel=0.30)


# ------------------------------------------- the same study with the regularised rim friction
# The defaults above with friction_law="regularised" (mu (1 - exp(-|j| / K_j)), the default
# K_j 25 mm, not calibrated: docs/continuum.md, "Regularised rim friction"). About a minute on
# two threads. Measured (2026-12-20; whole wheel, mean +- SEM, N; sinkage mm):
#            11.1 %              23 %
#   2.9 kN   541 +- 5 (47)       735 +- 5 (48)
#   5.8 kN  1224 +- 33 (78)     1536 +- 29 (80)     (seed: 1700; ratio 0.90)
#   8.7 kN  1804 +- 79 (103)    2223 +- 74 (105)
#  11.6 kN  2256 +- 139 (123)   2725 +- 125 (127)
# The slip effect is +36, +25, +23, +21 % (2.5-29 combined SEM), against 2-9 % with Coulomb.
@pytest.fixture(scope="module")
def regularised_study():
    return block_table("norfolk-sandy-loam", beta_policy="calibrated", **DEFAULTS_STUDY,
                       friction_law="regularised")  # fmt: skip


@pytest.mark.slow
def test_table2_with_regularised_friction_gives_the_seed_trends(regularised_study):
    assert regularised_study.trends()["grows_with_load"] == [True, True]
    nt, sem = regularised_study.values("net_traction")
    gain = nt[:, 1] - nt[:, 0]  # 23 % minus 11.1 %, per load
    assert np.all(gain > 2.0 * np.hypot(sem[:, 0], sem[:, 1]))
    assert np.all(gain / nt[:, 0] > 0.10)  # a slip effect Coulomb friction does not give
    fy, _ = regularised_study.values("vertical_force")
    np.testing.assert_allclose(fy, regularised_study.loads[:, None] * np.ones((1, 2)), rtol=0.03)
    seed = regularised_study.seed_comparison()
    assert seed["simulated"] == pytest.approx(seed["seed"], rel=0.30)
