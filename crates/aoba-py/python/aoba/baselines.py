"""The classical baselines, to pass to ``aoba.evaluate`` or ``aoba.run``.

Each runs under the default protocol (11 uneven candidates, a full scan every
4 periods) unless the keywords of ``evaluate`` say otherwise; the two oracles
read ground truth and are labelled genie in the results.
"""

from ._aoba import Baseline, baseline


def hold() -> Baseline:
    """Hold the strongest probed beam of the last stage."""
    return baseline("hold")


def ekf() -> Baseline:
    """The extended Kalman filter angle tracker on the probed beams."""
    return baseline("ekf")


def arima() -> Baseline:
    """ARIMA on the series of strongest probed beams."""
    return baseline("arima")


def drift() -> Baseline:
    """The fractional power peak carried along at its measured drift."""
    return baseline("drift")


def oracle() -> Baseline:
    """The truly best beam at every instant, scanning every period (genie)."""
    return baseline("oracle")


def window_oracle() -> Baseline:
    """The truly best probed beam, windows centred on the true best (genie).

    The ceiling of the tracking design: what a perfect predictor inside the
    candidate window would reach.
    """
    return baseline("window_oracle")


__all__ = ["arima", "drift", "ekf", "hold", "oracle", "window_oracle"]
