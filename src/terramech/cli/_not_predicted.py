"""Quantities a model does not predict, in the CSV and JSON that ``curve`` and ``compare`` write.

Some models give no value for a curve quantity: the empirical tyre models of Brixius (1987)
and Wismer & Luth (1973) predict no sinkage and no contact length. Their curves hold a
placeholder there (0, see :attr:`terramech.registry.ModelInfo.not_predicted`), which the
tables print as "—". The files say the same, never the placeholder:

- CSV: an empty cell (``TractionCurve.from_csv`` reads it as NaN; ``nan`` stays what a model
  computed and found undefined);
- JSON: ``null`` at every point, with one ``nulls`` group of kind ``"not predicted"`` and the
  reason (``TractionCurve.from_dict`` reads it as NaN).
"""

from __future__ import annotations

from math import prod
from typing import TYPE_CHECKING, Any

from terramech.errors import ParameterError
from terramech.registry import get_model

if TYPE_CHECKING:
    from terramech.curve import TractionCurve

#: The ``kind`` of a ``nulls`` group for a quantity the model does not predict.
NOT_PREDICTED_KIND = "not predicted"


def not_predicted(model: str) -> tuple[str, ...]:
    """The quantities the model ``model`` (a variant's curve is labelled ``'NAME vN'``) does
    not predict; none for a name the registry does not know."""
    try:
        return get_model(model.split(" ")[0]).not_predicted
    except ParameterError:
        return ()


def not_predicted_reason(model: str, name: str) -> str:
    """The ``nulls`` reason of a quantity ``name`` that ``model`` does not predict."""
    return (
        f"{model} does not predict {name} (the model's arrays hold a placeholder 0 there, "
        "which is not a prediction)"
    )


def curve_dict(curve: TractionCurve) -> dict[str, Any]:
    """:meth:`TractionCurve.to_dict`, with each quantity the model does not predict ``null``.

    Every point of such a column is ``null``; ``nulls`` holds one group for it, of kind
    ``"not predicted"``, with the reason.
    """
    data = curve.to_dict()
    names = [n for n in not_predicted(curve.model) if n in data["data"]]
    if not names:
        return data
    shape = tuple(data["shape"])
    size = prod(shape)
    for name in names:
        data["data"][name] = _nones(shape)
        data["nulls"][name] = [
            {
                "points": list(range(size)),
                "kind": NOT_PREDICTED_KIND,
                "reason": not_predicted_reason(curve.model, name),
            }
        ]
    return data


def _nones(shape: tuple[int, ...]) -> Any:
    """Nested lists of ``None`` of ``shape``."""
    if not shape:
        return None
    return [_nones(shape[1:]) for _ in range(shape[0])]
