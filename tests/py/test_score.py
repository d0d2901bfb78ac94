"""The oracle Wiener bound is a lower bound for simple linear smoothers on known data."""
import numpy as np

from gistools import score


def test_oracle_wiener_beats_every_moving_average():
    rng = np.random.default_rng(3)
    n = 20000
    t = np.arange(n) * 0.1
    s = 2e-4 * np.sin(2 * np.pi * t / 600.0) + 1e-4 * np.sin(2 * np.pi * t / 173.0)
    y = s + 5e-4 * rng.standard_normal(n)
    mask = score.span_mask(t)
    bound = score.rms(score.wiener_oracle(y, s) - s, mask)
    for width in (11, 51, 101, 201, 401, 801, 1601):
        ma = np.convolve(y, np.ones(width) / width, "same")
        assert bound < score.rms(ma - s, mask)
    # and it does remove most of the noise (raw RMS 5e-4)
    assert bound < 2e-5
