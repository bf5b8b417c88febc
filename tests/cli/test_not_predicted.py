"""Quantities a model does not predict, in the files ``curve`` and ``compare`` write.

Brixius (1987, ASAE D497) and Wismer & Luth (1973) predict no sinkage and no contact length;
their curves hold a placeholder 0 there (``ModelInfo.not_predicted``), which the tables print
as "—". The CSV leaves those cells empty and the JSON writes ``null`` with a ``nulls`` group
of kind ``"not predicted"``; both read back (``TractionCurve.from_csv`` / ``from_dict``) as
NaN, and ``terramech plot`` says that a panel has no values. The numbers the files do hold
are checked against the library called directly with the inputs the flags stand for.
"""

import csv
import io
import json

import numpy as np
import pytest
from typer.testing import CliRunner

import terramech as tm
from terramech.cli import app
from terramech.curve import TractionCurve

runner = CliRunner()
GEAR = ["--tyre", "pirelli-tm95-18.4-32", "--inflation", "110kPa", "--cone-index", "1200kPa"]
CASE = [*GEAR, "--load", "20kN", "--slip", "0.1:0.3:0.1"]
SLIPS = np.array([0.1, 0.2, 0.3])
NOT_PREDICTED = ("sinkage", "contact_length")


def _invoke(*args):
    res = runner.invoke(app, list(args))
    assert res.exit_code == 0, res.output
    return res


def _library_curve(model):
    """The same case through the library: the CLI's flags as arguments."""
    tyre = tm.catalogue.tyre("pirelli-tm95-18.4-32").replace(inflation_pressure=110e3)
    soil = tm.catalogue.soil("shibly2005-dry-sand").replace(cone_index=1.2e6)
    return tm.traction_curve(model, tyre, soil, 20e3, slip=SLIPS)


def _rows(text):
    return list(csv.DictReader(io.StringIO(text)))


@pytest.mark.parametrize("model", ["brixius", "wismer_luth"])
def test_curve_csv_leaves_what_the_model_does_not_predict_empty(model):
    res = _invoke("curve", "--model", model, *CASE, "--format", "csv")
    rows = _rows(res.stdout)
    assert len(rows) == 3
    for row in rows:
        for name in NOT_PREDICTED:
            assert row[f"{name} [m]"] == "", (name, row)
        assert float(row["net_traction [N]"]) > 0.0  # a predicted quantity holds its number
    ref = _library_curve(model)
    got = np.array([float(r["net_traction [N]"]) for r in rows])
    np.testing.assert_allclose(got, ref.net_traction, rtol=1e-12)
    assert "placeholder 0" in res.stderr  # the model's note says what the empty cells are


def test_curve_csv_of_a_model_that_predicts_sinkage_has_no_empty_cell():
    args = ["--model", "bekker", "--radius", "0.5", "--width", "0.3", "--load", "3kN"]
    res = _invoke("curve", *args, "--soil", "shibly2005-sandy-loam", "--format", "csv")
    for row in _rows(res.stdout):
        assert all(v != "" for v in row.values()), row
        assert float(row["sinkage [m]"]) > 0.0


@pytest.mark.parametrize("model", ["brixius", "wismer_luth"])
def test_curve_json_writes_null_with_the_reason(model):
    res = _invoke("curve", "--model", model, *CASE, "--format", "json")
    data = json.loads(res.stdout)
    for name in NOT_PREDICTED:
        assert data["data"][name] == [None, None, None]
        (group,) = data["nulls"][name]
        assert group["points"] == [0, 1, 2] and group["kind"] == "not predicted"
        assert model in group["reason"] and name in group["reason"]
    back = TractionCurve.from_dict(data)
    ref = _library_curve(model)
    for name in NOT_PREDICTED:
        assert np.isnan(back.quantity(name)).all()
    for name in ("net_traction", "gross_traction", "torque", "tractive_efficiency"):
        np.testing.assert_allclose(back.quantity(name), ref.quantity(name), rtol=1e-12)


def test_curve_files_read_back_and_plot(tmp_path, artefact_dir):
    """CSV and JSON round trip: empty cell and null come back as NaN; the sinkage panel of
    ``terramech plot`` says it has no values, the net traction panel has the curve."""
    csv_path, json_path = tmp_path / "b.csv", tmp_path / "b.json"
    _invoke("curve", "--model", "brixius", *CASE, "--format", "csv", "-o", str(csv_path))
    _invoke("curve", "--model", "brixius", *CASE, "--format", "json", "-o", str(json_path))
    from_csv = TractionCurve.from_csv(csv_path)
    from_json = TractionCurve.from_dict(json.loads(json_path.read_text()))
    for back in (from_csv, from_json):
        assert np.isnan(back.sinkage).all() and np.isnan(back.contact_length).all()
        np.testing.assert_allclose(back.net_traction, from_json.net_traction, rtol=1e-15)
    png = tmp_path / "plot.png"
    both = [str(json_path), str(csv_path)]
    res = _invoke("plot", *both, "--y", "sinkage,net_traction", "-o", str(png))
    assert png.stat().st_size > 0
    assert "no values of sinkage" in res.stderr
    assert "net_traction" not in res.stderr  # that panel has its values
    artefact_dir.keep(png)


def test_compare_csv_and_json_say_not_predicted():
    args = ["compare", "-m", "brixius", "-m", "wismer_luth", *CASE, "-q", "sinkage"]
    res = _invoke(*args, "-q", "net_traction", "--format", "csv")
    rows = _rows(res.stdout)
    assert len(rows) == 3 and "nan" not in res.stdout
    for row in rows:
        assert row["brixius sinkage [m]"] == "" and row["wismer_luth sinkage [m]"] == ""
        assert float(row["brixius net_traction [N]"]) > 0.0
    got = np.array([float(r["wismer_luth net_traction [N]"]) for r in rows])
    np.testing.assert_allclose(got, _library_curve("wismer_luth").net_traction, rtol=1e-12)
    data = json.loads(_invoke(*args, "--format", "json").stdout)
    for model in ("brixius", "wismer_luth"):
        curve = data["models"][model]
        assert curve["data"]["sinkage"] == [None, None, None]
        assert curve["nulls"]["sinkage"][0]["kind"] == "not predicted"
        assert np.isnan(TractionCurve.from_dict(curve).sinkage).all()
