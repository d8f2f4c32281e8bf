"""``aoba.samples``: the training samples the Rust trainer builds, as numpy
arrays, to train a model of your own for ``aoba.evaluate``."""

from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Union

import numpy as np

from . import _aoba


@dataclass(frozen=True)
class Samples:
    """Training samples of a data set, one per trajectory, exactly those
    ``aoba train`` trains on (the same Rust function builds both).

    Each trajectory ran through the alignment protocol (candidate windows
    from the measured pilots, never from labels) and every one of its ``P``
    stages is seen as a predictor sees it in ``aoba.evaluate``. With ``N``
    trajectories, ``C`` channels (2: real and imaginary part), ``S`` view
    beams (the candidate set, or all ``Q`` for ``kind="scan"``) and ``K``
    query instants per period:

    - ``pilots`` ``[N, C, P, S]`` float32: each stage's pilots on its view's
      beams over their largest magnitude (``view.pilots`` of every period);
    - ``window_beams`` ``[N, P, S]`` int64: the codebook beam of each column;
    - ``taus`` ``[N, P, K]`` float32: the query instants (fractions of T);
    - ``labels`` ``[N, P, K]`` int64: position in the stage's view of the
      best beam (of the view beam nearest to it when it lies outside), the
      trainer's cross-entropy targets; ``label_beams`` the same as codebook
      beams, ``best_beams`` the truly best codebook beam (maybe outside);
    - ``gains`` ``[N, P, K, S]`` float32: the true normalised gain (1 = the
      best of all beams) of each view beam, for gain-weighted losses;
    - ``trajectories`` ``[N]``: each trajectory's index in the data set, and
      ``switching`` the protocol's rule it ran under (the ``switching``
      keyword of ``aoba.run``, with ``every``): with ``kind="track"``, odd
      trajectories only track, the others scan every ``every`` periods.

    At evaluation, the window of period ``p`` is columns ``..p`` (the last
    ``window`` of them) of the trajectory's ``pilots`` and ``window_beams``:
    :meth:`view` gives it. A sequence model trains on all ``P`` periods at
    once, as the trainer does, its output at period ``p`` scored against
    ``labels[:, p]``.
    """

    pilots: np.ndarray
    window_beams: np.ndarray
    taus: np.ndarray
    labels: np.ndarray
    label_beams: np.ndarray
    best_beams: np.ndarray
    gains: np.ndarray
    trajectories: np.ndarray
    switching: List[str]
    every: int
    kind: str
    seed: int
    window: int

    def __len__(self) -> int:
        return int(self.pilots.shape[0])

    def protocol(self, n: int) -> Dict[str, Any]:
        """The ``switching`` (and, for a periodic rule, ``every``) keywords of
        ``aoba.run`` / ``aoba.evaluate`` that replay sample ``n`` under the rule
        it was made with: ``aoba.run(set, p, trajectories=[s.trajectories[n]],
        **s.protocol(n))``. ``every`` is left out under another rule, where it
        would be refused as a setting that does not apply."""
        if not 0 <= n < len(self):
            raise IndexError(f"Samples.protocol({n}): there are {len(self)} samples")
        rule = self.switching[n]
        return {"switching": rule, "every": self.every} if rule == "periodic" else {"switching": rule}

    def view(self, n: int, p: int) -> Dict[str, np.ndarray]:
        """What ``predict(view)`` gets at period ``p`` of sample ``n`` (the
        attributes of ``aoba.View``): ``pilots`` ``[C, W, S]``,
        ``window_beams`` ``[W, S]``, ``beams`` ``[S]`` and ``taus`` ``[K]``,
        with ``W = min(p + 1, window)``."""
        if not (0 <= n < len(self) and 0 <= p < self.pilots.shape[2]):
            raise IndexError(
                f"Samples.view({n}, {p}): there are {len(self)} samples of "
                f"{self.pilots.shape[2]} periods"
            )
        start = max(0, p + 1 - self.window)
        return {
            "pilots": self.pilots[n, :, start : p + 1],
            "window_beams": self.window_beams[n, start : p + 1],
            "beams": self.window_beams[n, p],
            "taus": self.taus[n, p].astype(np.float64),
        }


def samples(
    dataset: Union["_aoba.Dataset", str, Any],
    *,
    kind: str = "track",
    strategy: Optional[str] = None,
    tracking_beams: Optional[int] = None,
    centre: Optional[str] = None,
    keep_paths_db: Optional[float] = None,
    every: Optional[int] = None,
    seed: Optional[int] = None,
    encoding: str = "re-im",
) -> Samples:
    """The training samples of ``dataset`` (an ``aoba.Dataset`` or a
    ``.npz`` path) as the Rust trainer builds them (see :class:`Samples`).

    The defaults (``None``) are ``aoba train``'s: ``kind="track"`` (the
    tracking ODE-LSTM's view of ``tracking_beams`` = 11 candidates,
    ``strategy`` ``"uneven"``, a scan every ``every`` = 4 periods) or
    ``"scan"`` (all beams, a scan every period); ``centre`` and
    ``keep_paths_db`` as in ``aoba.evaluate``; ``encoding`` ``"re-im"`` (or
    ``"power"``, ``"physics"``). The pilots are the data set's (its noise
    drawn when it was made); ``seed`` is the protocol's, as the trainer
    passes it (``aoba train``'s ``--seed``, default 1, for the training set
    and ``--seed + 1`` for the validation set): it draws only the data-power
    measurements, which none of these switching rules reads.
    """
    given = {"strategy": strategy, "tracking_beams": tracking_beams, "centre": centre,
             "keep_paths_db": keep_paths_db, "every": every, "seed": seed}
    d = _aoba.samples(
        dataset,
        kind=kind,
        encoding=encoding,
        **{k: v for k, v in given.items() if v is not None},
    )
    for v in d.values():
        if isinstance(v, np.ndarray):
            v.setflags(write=False)
    return Samples(**d)


__all__ = ["Samples", "samples"]
