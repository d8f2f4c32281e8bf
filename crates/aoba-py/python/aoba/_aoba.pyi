"""Types of the extension module ``aoba._aoba`` (written in Rust)."""

import os
from typing import Any, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

PathLike = Union[str, "os.PathLike[str]"]

class Scene:
    """A scene: buildings (boxes or triangles), base stations and where users are."""

    @staticmethod
    def o1() -> "Scene": ...
    @staticmethod
    def from_toml(path: PathLike) -> "Scene": ...
    @staticmethod
    def load(
        scenario: str,
        *,
        bs_position: Optional[Union[Sequence[float], Sequence[Sequence[float]]]] = None,
        bs_azimuth_deg: Optional[float] = None,
        setup: Optional[PathLike] = None,
    ) -> "Scene":
        """What ``--scenario`` takes: ``o1``, a box scene TOML, a Mitsuba/Sionna
        RT ``.xml`` file or ``sionna:NAME``; a mesh scene's base stations from
        ``bs_position`` (one ``(x, y, z)`` or a list, ids 1, 2, ...) or its setup."""
        ...
    @property
    def name(self) -> str: ...
    @property
    def origin(self) -> str: ...
    @property
    def is_mesh(self) -> bool: ...
    @property
    def base_stations(self) -> List[Tuple[int, Tuple[float, float, float], float]]:
        """``(id, (x, y, z), azimuth_deg)`` of every base station."""
        ...
    def trace(
        self,
        positions: npt.ArrayLike,
        bs: int = 1,
        max_order: int = 3,
        max_paths: int = 5,
        frequency_hz: float = 28e9,
        beams: int = 64,
        elements: int = 64,
        codebook: str = "centered",
    ) -> Dict[str, Any]:
        """Paths, best beam and beam gains at ``positions`` (``[n, 3]``, metres).

        Keys: ``positions`` ``[n, 3]``, ``best_beam`` ``[n]`` (-1 without a
        path), ``beam_gains`` ``[n, beams]`` (over the best beam's; zeros
        without a path), ``num_paths`` ``[n]``, ``paths`` (a dict of arrays
        with one entry per path: ``position_index``, ``path_index``,
        ``interactions``, ``delay_s``, ``aod_az_deg``, ``aod_zen_deg``,
        ``aoa_az_deg``, ``aoa_zen_deg``, ``gain_re``, ``gain_im``,
        ``power_db``) and ``generator`` (the settings).
        """
        ...

class Dataset(Mapping[str, np.ndarray]):
    """A data set as a read-only mapping of the arrays of its ``.npz`` file."""

    @staticmethod
    def load(path: PathLike) -> "Dataset": ...
    def save(self, path: PathLike, compress: bool = False) -> None: ...
    def keys(self) -> List[str]: ...  # type: ignore[override]
    def to_dict(self) -> Dict[str, np.ndarray]: ...
    def __getitem__(self, name: str) -> np.ndarray: ...
    def __contains__(self, name: object) -> bool: ...
    def __len__(self) -> int: ...
    def __iter__(self) -> Iterator[str]: ...
    @property
    def spec(self) -> Dict[str, Any]: ...
    @property
    def trajectories(self) -> int: ...

class View:
    """What a predictor gets each period (see ``aoba.Predictor``)."""

    @property
    def pilots(self) -> npt.NDArray[np.float32]:
        """``[2, P, S]``: the window of the last stages (real, imaginary part)."""
        ...
    @property
    def beams(self) -> npt.NDArray[np.int64]:
        """``[S]``: the codebook beam of each column of the last stage."""
        ...
    @property
    def window_beams(self) -> npt.NDArray[np.int64]:
        """``[P, S]``: the codebook beam of each column of every stage."""
        ...
    @property
    def taus(self) -> npt.NDArray[np.float64]:
        """``[K]``: the query instants of the period, fractions of T."""
        ...

class Model:
    """A trained model's native engine, and the protocol it was trained for."""

    def __call__(self, pilots: npt.ArrayLike, taus: npt.ArrayLike) -> npt.NDArray[np.float32]:
        """Beam probabilities ``[K, beams]`` from one window ``[channels, P, beams]``."""
        ...
    @property
    def kind(self) -> str: ...
    @property
    def beams(self) -> int: ...
    @property
    def channels(self) -> int: ...
    @property
    def dir(self) -> str: ...
    @property
    def protocol(self) -> Dict[str, Any]: ...
    def config(self) -> Dict[str, Any]:
        """The ``config`` object of its ``config.json`` (with ``kind``, enough to build the network)."""
        ...
    def state_dict(self) -> Dict[str, npt.NDArray[np.float32]]:
        """The weights under PyTorch's names and layouts (see the docstring)."""
        ...
    def save_safetensors(self, path: PathLike) -> None:
        """The tensors of ``state_dict()`` as a safetensors file, written atomically."""
        ...

class Baseline:
    """A classical baseline (``aoba.baselines``)."""

    @property
    def name(self) -> str: ...

def baseline(name: str) -> Baseline: ...
def load_model(dir: PathLike) -> Model: ...
def dataset(
    kind: str,
    speed: Union[float, Sequence[float]],
    trajectories: Optional[int] = None,
    seed: int = 1,
    *,
    periods: Optional[int] = None,
    scenario: Union[str, Scene] = "o1",
    bs: int = 1,
    max_paths: int = 5,
    max_order: int = 3,
    profile: str = "authors",
    snap: bool = False,
    snr_db: Optional[float] = None,
    noiseless: bool = False,
    tx_power_dbm: float = 30.0,
    codebook: str = "centered",
    deepmimo: Optional[PathLike] = None,
    mobility: str = "straight",
    blockers: int = 0,
) -> Dataset:
    """A train / val / test / long set, as ``aoba dataset`` makes it
    (``mobility="routes"`` and ``blockers=N`` as ``--mobility routes --blockers N``)."""
    ...

def evaluate(
    dataset: Union[Dataset, PathLike],
    predictor: Any,
    *,
    strategy: Optional[str] = None,
    tracking_beams: Optional[int] = None,
    centre: Optional[str] = None,
    keep_paths_db: Optional[float] = None,
    switching: Optional[str] = None,
    every: int = 4,
    drop_db: float = 6.0,
    edge: bool = True,
    max_track: int = 7,
    report: str = "complex",
    genie_candidates: bool = False,
    seed: int = 0,
    name: Optional[str] = None,
) -> Dict[str, Any]:
    """The metrics of ``aoba evaluate``'s ``kpis.json`` for ``predictor`` on ``dataset``.

    ``predictor``: an ``aoba.Model``, an ``aoba.baselines`` predictor or any
    object with ``predict(view)`` (``aoba.Predictor``). ``switching``:
    ``track-only``, ``scan-every-t``, ``periodic``, ``adaptive`` or
    ``triggered``; ``strategy``: ``even``, ``uneven`` or ``interleaved``;
    ``centre`` (of the tracking windows): ``lead`` (the default), ``measured``
    (the paper's) or ``predicted``; ``keep_paths_db``: beams within this many dB
    of the strongest stay in the window (0: the paper's window; default 3).
    """
    ...

def run(
    dataset: Union[Dataset, PathLike],
    predictor: Any,
    *,
    trajectories: Optional[Sequence[int]] = None,
    strategy: Optional[str] = None,
    tracking_beams: Optional[int] = None,
    centre: Optional[str] = None,
    keep_paths_db: Optional[float] = None,
    switching: Optional[str] = None,
    every: int = 4,
    drop_db: float = 6.0,
    edge: bool = True,
    max_track: int = 7,
    report: str = "complex",
    genie_candidates: bool = False,
    name: Optional[str] = None,
) -> Dict[str, np.ndarray]:
    """One row per period and query instant, the columns of ``aoba predict --out``."""
    ...

def train(
    train_set: Union[Dataset, PathLike],
    valid_set: Union[Dataset, PathLike],
    out_dir: PathLike,
    *,
    kind: str = "track",
    strategy: str = "uneven",
    preset: str = "refined",
    seed: int = 1,
    epochs: int = 60,
    lr: float = 3e-5,
    batch: int = 32,
    early_stop: int = 10,
    device: str = "cpu",
    engine: Optional[str] = None,
    resume: bool = False,
    progress: bool = False,
) -> Model:
    """Train a model on ``train_set`` (validated on ``valid_set``) into the model
    folder ``out_dir``, as ``aoba train`` does with the same settings (its
    defaults; ``kind``: ``track``, ``scan``, ``lstm`` or ``lstm-track``;
    ``preset``: ``refined`` or ``paper``; ``early_stop=0`` runs every epoch), and
    load it. The folder must not hold a model or checkpoint unless
    ``resume=True``. Ctrl-C stops it at the next batch (``KeyboardInterrupt``;
    the last epoch's checkpoint stays); ``progress=True`` prints a line per epoch
    on stderr."""
    ...

def samples(
    dataset: Union[Dataset, PathLike],
    *,
    kind: str = "track",
    strategy: Optional[str] = None,
    tracking_beams: Optional[int] = None,
    centre: Optional[str] = None,
    keep_paths_db: Optional[float] = None,
    every: int = ...,
    seed: int = 1,
    encoding: str = "re-im",
) -> Dict[str, Any]:
    """The arrays of ``aoba.Samples`` (``aoba.samples`` wraps them)."""
    ...

def _trainer_samples(
    dataset: Union[Dataset, PathLike],
    *,
    kind: str = "track",
    seed: int = 1,
    batch_size: int = 3,
) -> Dict[str, npt.NDArray[Any]]:
    """The trainer's batches (``pilots``, ``taus``, ``labels``) of ``aoba train``'s recipe, unshuffled (tests)."""
    ...
