"""The oracle Wiener bounds: the zero-phase one a lower bound for simple linear smoothers on
known data, the causal one (Wiener-Hopf) the steady-state Kalman filter of a Gauss-Markov
signal."""
import numpy as np
import pytest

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


GM_CASES = [(0.99, 1.0, 0.5), (0.9, 2.0, 0.1), (0.999, 1.0, 5.0)]


@pytest.mark.parametrize("a, var, r", GM_CASES)
def test_the_causal_wiener_filter_is_the_steady_state_kalman_filter(a, var, r):
    """A first-order Gauss-Markov signal s(k+1) = a s(k) + w (variance var) in white noise
    of variance r: the causal Wiener filter that uses y up to k has the error variance of
    the steady-state Kalman filter's a posteriori estimate, P+ = P- r/(P- + r) with P- the
    positive root of P- = a^2 P- r/(P- + r) + (1 - a^2) var. The spectral factorisation is
    exact up to the circular grid's aliasing (a^(m/2), 1e-18 here): 1e-9 relative. With a
    memory of one tap (the present sample alone) it must be worse, and the zero-phase
    filter, which sees the future too, better."""
    m = 16384
    q = var * (1.0 - a * a)
    w = 2.0 * np.pi * np.arange(m // 2 + 1) / m
    ps = q / np.abs(1.0 - a * np.exp(-1j * w)) ** 2
    pn = np.full(ps.size, r)
    b = r - a * a * r - q
    p_prior = (-b + np.sqrt(b * b + 4.0 * q * r)) / 2.0
    p_post = p_prior * r / (p_prior + r)
    causal = score.wiener_error_variance(ps, pn, score.causal_wiener_response(ps, pn, m // 2))
    assert causal == pytest.approx(p_post, rel=1e-9)
    short = score.wiener_error_variance(ps, pn, score.causal_wiener_response(ps, pn, 1))
    assert short > p_post * (1.0 + 1e-3)
    assert score.wiener_error_variance(ps, pn, ps / (ps + pn)) < p_post
    # the estimate at k uses nothing after k: the impulse response is zero at negative lags
    h = np.fft.irfft(score.causal_wiener_response(ps, pn, 100), m)
    assert np.max(np.abs(h[100:])) < 1e-12 * np.max(np.abs(h))


def test_the_causal_filter_refuses_a_memory_beyond_its_grid():
    with pytest.raises(ValueError, match="memory"):
        score.causal_wiener_response(np.ones(9), np.ones(9), 9)
