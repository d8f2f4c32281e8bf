"""Bad input raises ValueError, OSError or TypeError with a message that names
the argument, value or file; a predictor's own exception comes back unchanged."""

import numpy as np
import pytest

import aoba


def test_positions_are_checked():
    scene = aoba.Scene.o1()
    with pytest.raises(ValueError, match=r"positions\[0, 1\] = NaN is not finite"):
        scene.trace([[250.0, np.nan, 2.0]])
    with pytest.raises(ValueError, match=r"positions: shape \[2\], expected \[n, 3\]"):
        scene.trace([1.0, 2.0])
    with pytest.raises(ValueError, match=r"positions\[0\]"):
        scene.trace([[250.0, 400.0, -5.0]])  # below the ground
    with pytest.raises(ValueError, match="codebook"):
        scene.trace([[250.0, 400.0, 2.0]], codebook="hexagonal")


def test_files_that_are_missing_or_wrong(tmp_path):
    with pytest.raises(FileNotFoundError, match="no-such.toml"):
        aoba.Scene.from_toml(tmp_path / "no-such.toml")
    with pytest.raises(FileNotFoundError, match="missing.npz"):
        aoba.Dataset.load(tmp_path / "missing.npz")
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="bad.npz"):
        aoba.Dataset.load(bad)
    with pytest.raises(FileNotFoundError, match="no-model: no such model folder"):
        aoba.load_model(tmp_path / "no-model")
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match="protocol.json: missing"):
        aoba.load_model(tmp_path / "empty")


def test_settings_are_checked():
    with pytest.raises(ValueError, match="kind"):
        aoba.dataset("exam", speed=10, trajectories=2)
    with pytest.raises(ValueError, match="speed"):
        aoba.dataset("test", speed=-3.0, trajectories=2)
    with pytest.raises(ValueError, match="profile `wobbly`"):
        aoba.dataset("test", speed=10, trajectories=2, profile="wobbly")
    with pytest.raises(ValueError, match="baseline `kalman`"):
        aoba.baselines.baseline("kalman")


def test_protocol_keywords_are_checked(test_npz):
    hold = aoba.baselines.hold()
    with pytest.raises(ValueError, match="switching `sometimes`"):
        aoba.evaluate(test_npz, hold, switching="sometimes")
    with pytest.raises(ValueError, match="--every 0"):
        aoba.evaluate(test_npz, hold, every=0)
    with pytest.raises(ValueError, match="--tracking-beams 65"):
        aoba.evaluate(test_npz, hold, tracking_beams=65)
    with pytest.raises(ValueError, match="strategy `odd`"):
        aoba.evaluate(test_npz, hold, strategy="odd")
    with pytest.raises(ValueError, match="centre `middle`"):
        aoba.evaluate(test_npz, hold, centre="middle")
    with pytest.raises(ValueError, match="--keep-paths-db -1"):
        aoba.evaluate(test_npz, hold, keep_paths_db=-1.0)
    with pytest.raises(ValueError, match="trajectories: 99"):
        aoba.run(test_npz, hold, trajectories=[99])
    with pytest.raises(TypeError, match="predict"):
        aoba.evaluate(test_npz, object())
    # evaluate and run share one set of protocol keywords; a misspelt one is
    # refused with the list, a value of the wrong type names its keyword.
    with pytest.raises(TypeError, match="'trackng_beams'.*tracking_beams, centre"):
        aoba.evaluate(test_npz, hold, trackng_beams=5)
    with pytest.raises(TypeError, match="run\\(\\) got an unexpected keyword argument 'evry'"):
        aoba.run(test_npz, hold, evry=2)
    with pytest.raises(TypeError, match="tracking_beams"):
        aoba.evaluate(test_npz, hold, tracking_beams="many")
    with pytest.raises(ValueError, match="window_oracle"):
        aoba.baselines.baseline("window-oracle")


def test_a_predictor_that_raises_or_answers_badly(test_npz):
    class Raises:
        def predict(self, view):
            raise KeyError("my bug")

    with pytest.raises(KeyError, match="my bug"):
        aoba.evaluate(test_npz, Raises())

    class Outside:
        def predict(self, view):
            return np.full(len(view.taus), 999)

    with pytest.raises(ValueError, match="beam 999 at tau index 0 is not among view.beams"):
        aoba.evaluate(test_npz, Outside())

    class WrongShape:
        def predict(self, view):
            return np.zeros((2, 2, 2))

    with pytest.raises(ValueError, match=r"shape \[2, 2, 2\]"):
        aoba.evaluate(test_npz, WrongShape())

    class NanScores:
        def predict(self, view):
            return np.full((len(view.taus), len(view.beams)), np.nan)

    with pytest.raises(ValueError, match="not finite"):
        aoba.evaluate(test_npz, NanScores())


def test_model_inputs_are_checked(tiny_model):
    model = aoba.load_model(tiny_model)
    with pytest.raises(ValueError, match=r"pilots: shape \[2, 3\]"):
        model(np.zeros((2, 3)), [0.5])
    with pytest.raises(ValueError, match="taus"):
        model(np.zeros((model.channels, 1, model.beams)), [np.inf])


def test_a_model_runs_only_under_the_protocol_it_was_trained_for(test_npz, tiny_model):
    model = aoba.load_model(tiny_model)
    # It used to hold the strongest probed beam every period under its name.
    with pytest.raises(ValueError, match=r"trained for 11 tracking beams.*tracking_beams=11"):
        aoba.evaluate(test_npz, model, tracking_beams=12)
    with pytest.raises(ValueError, match=r"trained for 11 tracking beams"):
        aoba.run(test_npz, model, tracking_beams=10)
    assert aoba.evaluate(test_npz, model, tracking_beams=11)["normalized_gain"] > 0


def test_a_rule_setting_under_another_rule_is_refused(test_npz):
    hold = aoba.baselines.hold()
    with pytest.raises(ValueError, match=r"--every 1 applies to the periodic switching rule only"):
        aoba.evaluate(test_npz, hold, every=1, switching="triggered")
    for kw in [dict(drop_db=3.0), dict(edge=False), dict(max_track=2)]:
        with pytest.raises(ValueError, match=r'switching="triggered"'):
            aoba.evaluate(test_npz, hold, **kw)
        with pytest.raises(ValueError, match=r"applies to the triggered switching rule only"):
            aoba.run(test_npz, hold, trajectories=[0], **kw)
        aoba.evaluate(test_npz, hold, switching="triggered", **kw)
    # Over the baseline's own periodic rule, every applies: a scan every period.
    assert aoba.evaluate(test_npz, hold, every=1)["overhead"] == pytest.approx(1.0)
    with pytest.raises(ValueError, match=r"--drop-db 1e308: must be in"):
        aoba.evaluate(test_npz, hold, switching="triggered", drop_db=1e308)


def test_a_beam_that_is_not_a_whole_number_is_refused(test_npz):
    class Fractional:
        def predict(self, view):
            return np.full(len(view.taus), view.beams[0] + 0.7)

    with pytest.raises(ValueError, match=r"failed at period 0: .*beam \d+\.7 at tau index 0 is not a whole number"):
        aoba.evaluate(test_npz, Fractional())

    class NanBeam:
        def predict(self, view):
            return np.full(len(view.taus), np.nan)

    with pytest.raises(ValueError, match=r"beam NaN at tau index 0 is not a whole number"):
        aoba.evaluate(test_npz, NanBeam())

    class WholeFloats:
        def predict(self, view):
            return np.full(len(view.taus), float(view.beams[0]))

    assert aoba.evaluate(test_npz, WholeFloats())["trajectories"] == 6


@pytest.fixture
def sigint_raises():
    """Ctrl-C raising KeyboardInterrupt, as in an interactive Python: a job
    started in the background (`cmd &`, nohup, some CI runners) inherits SIGINT
    ignored, and `_thread.interrupt_main` then does nothing."""
    import signal

    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, before)


def test_ctrl_c_stops_a_run_at_once(test_npz, sigint_raises):
    import _thread
    import time

    class Interrupts:
        def __init__(self, at):
            self.at, self.calls = at, 0

        def predict(self, view):
            self.calls += 1
            if self.calls == self.at:
                _thread.interrupt_main()  # as Ctrl-C does
            if self.calls >= self.at:
                time.sleep(0.01)  # a slow predictor from here on
            return np.full(len(view.taus), view.beams[0])

    whole = Interrupts(at=-1)
    aoba.evaluate(test_npz, whole)
    stopped = Interrupts(at=3)
    with pytest.raises(KeyboardInterrupt):
        aoba.evaluate(test_npz, stopped)
    # It used to run to the end (all `whole.calls` periods) before raising.
    assert stopped.calls < whole.calls // 2, (stopped.calls, whole.calls)


def test_ctrl_c_stops_a_data_set_generation_at_once(sigint_raises):
    import _thread
    import threading
    import time

    # The time of a set a twentieth the size of the interrupted one (start-up
    # included, so an overestimate of a twentieth of its generation).
    start = time.monotonic()
    aoba.dataset("test", 10, trajectories=75, seed=1)
    twentieth = time.monotonic() - start
    timer = threading.Timer(twentieth / 2, _thread.interrupt_main)  # as Ctrl-C does
    start = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            aoba.dataset("test", 10, trajectories=1500, seed=1)
    finally:
        timer.cancel()
    # It used to run to the end (about 20 twentieths) before raising.
    assert time.monotonic() - start < 5 * twentieth, twentieth


def test_ctrl_c_in_a_fresh_process_is_a_keyboard_interrupt_not_a_panic():
    import subprocess
    import sys

    code = (
        "import _thread, signal, threading, aoba\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "threading.Timer(0.1, _thread.interrupt_main).start()\n"
        "aoba.dataset('test', 10, trajectories=1500)\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert "KeyboardInterrupt" in run.stderr, run.stderr
    assert "PanicException" not in run.stderr and "panicked" not in run.stderr, run.stderr
