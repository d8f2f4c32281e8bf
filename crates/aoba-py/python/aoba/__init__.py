"""aoba: beam alignment of mobile millimetre-wave users, as a harness for any
beam predictor.

The alignment protocol of AOBA (arXiv 2311.01752), its baselines, the O1
street's ray tracer and the data sets, and the native engine of trained
ODE-LSTM models, all in Rust, called from Python with numpy arrays::

    import aoba
    test = aoba.dataset("test", speed=10, trajectories=32, seed=1)
    print(aoba.evaluate(test, aoba.baselines.ekf())["normalized_gain"])
    print(aoba.evaluate(test, MyPredictor())["normalized_gain"])

A predictor of your own is any object with ``predict(view)`` (see
:class:`Predictor`), called once per period of every trajectory;
``aoba.samples(aoba.dataset("train", ...))`` gives the windows, labels and
gains the Rust trainer trains its models on, to train it with.
"""

from typing import Any, Protocol, runtime_checkable

from . import baselines, sweep
from ._aoba import (
    Baseline,
    Dataset,
    Model,
    Scene,
    View,
    __version__,
    dataset,
    evaluate,
    load_model,
    run,
    train,
)
from ._samples import Samples, samples


@runtime_checkable
class Predictor(Protocol):
    """What ``aoba.evaluate`` and ``aoba.run`` call once per period.

    ``view.pilots`` is the window of the last (up to 10) alignment stages,
    ``[2, P, S]`` float32 (real and imaginary part of each pilot over the
    stage's largest magnitude; the last row along ``P`` is the current
    period's); ``view.beams`` is the codebook beam of each of the ``S``
    columns of the last stage and ``view.window_beams`` (``[P, S]``) that of
    every stage (the window moves with the candidate set); ``view.taus`` are
    the ``K`` query instants of
    the period (fractions of T). When tracking, ``S`` is the candidate set
    (11 beams, uneven, by default) and scan stages are shown through the same
    window around their strongest beam; with ``switching="scan-every-t"``,
    ``S`` is the whole codebook.

    Return either ``K`` beams (int, each one of ``view.beams``) or ``[K, S]``
    scores over ``view.beams`` (logits or probabilities; the best is used and
    the order ranks the beams for the Top-K KPIs).

    An optional ``reset()`` is called when a new trajectory starts, and an
    optional ``name`` attribute names the predictor in the results.
    """

    def predict(self, view: View) -> Any: ...


__all__ = [
    "Baseline",
    "Dataset",
    "Model",
    "Predictor",
    "Samples",
    "Scene",
    "View",
    "__version__",
    "baselines",
    "dataset",
    "evaluate",
    "load_model",
    "run",
    "samples",
    "sweep",
    "train",
]
