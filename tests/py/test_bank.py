"""The causal estimate's studies (docs/results.md §1.3): gistools.realistic.likelihood_bank,
the causal multiple-model combination of several runs of the same line, on synthetic
innovations whose right answer is known; realistic.pooled_ratio, a line's ratio to its
causal bound over several noise realisations, against the RMS of the pooled series."""
import numpy as np
import pytest

from gistools import realistic, study


def _run(t, g3, sigma, scale, rng):
    """One model's output: its g3 and innovations drawn with `scale` times the σ it states."""
    nu = rng.normal(0.0, scale * sigma, t.size)
    return {"t": t, "g3": np.full(t.size, g3), "innovation": nu,
            "innovation_sigma": np.full(t.size, sigma)}


def test_the_bank_follows_the_model_whose_innovations_its_sigma_explains():
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 600.0, 0.5)
    right = _run(t, 1.0, 0.01, 1.0, rng)      # innovations as its σ says
    wrong = _run(t, 0.0, 0.01, 3.0, rng)      # three times what its σ says
    g = realistic.likelihood_bank([right, wrong], 60.0)
    # after a window the weight is the right model's: exp(-½ Σ (ν²/S) (1 - 1/9)·…) is
    # overwhelming for 120 epochs (expected log-ratio ≈ 120 · (9 - 1)/2 = 480)
    assert np.all(g[t >= 60.0] > 1.0 - 1e-6)
    # a model whose σ is too large loses too: the ln S term
    loose = _run(t, 0.0, 0.05, 0.2, rng)      # the same innovations' size, σ 5× too large
    g = realistic.likelihood_bank([right, loose], 60.0)
    assert np.all(g[t >= 60.0] > 1.0 - 1e-6)


def test_the_bank_is_causal_and_a_gated_innovation_does_not_decide_it():
    rng = np.random.default_rng(4)
    t = np.arange(0.0, 600.0, 0.5)
    right = _run(t, 1.0, 0.01, 1.0, rng)
    other = _run(t, 0.0, 0.01, 1.3, rng)
    g = realistic.likelihood_bank([right, other], 120.0)
    # the future does not change the past
    later = {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in right.items()}
    later["innovation"][t > 300.0] *= 50.0
    g2 = realistic.likelihood_bank([later, other], 120.0)
    assert np.array_equal(g[t <= 300.0], g2[t <= 300.0])
    # one 1 000 σ outlier in the right model (a height jump the filter gates) counts as
    # one at the gate: the weight stays with it
    jump = {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in right.items()}
    jump["innovation"][t == 400.0] = 10.0
    g3 = realistic.likelihood_bank([jump, other], 120.0)
    assert np.all(g3[(t >= 400.0) & (t < 520.0)] > 0.99)
    # without the cap (an infinite gate) that one outlier would have given it away
    g4 = realistic.likelihood_bank([jump, other], 120.0, gate_sigma=np.inf)
    assert np.all(g4[(t >= 400.0) & (t < 520.0)] < 1e-6)


def test_the_bank_refuses_runs_of_different_epochs():
    t = np.arange(0.0, 10.0, 1.0)
    a = {"t": t, "g3": t, "innovation": t, "innovation_sigma": t + 1}
    b = dict(a, t=t + 0.5)
    with pytest.raises(ValueError, match="same epochs"):
        realistic.likelihood_bank([a, b], 5.0)


def test_the_pooled_ratio_is_that_of_the_errors_of_all_realisations_together():
    """Realisations of one length: the pooled ratio is the RMS of all their errors together
    over that of all their bound's errors, computed here from the series themselves; it is
    not the mean of the realisations' ratios when they differ."""
    rng = np.random.default_rng(7)
    scales = [(1.0, 0.8), (3.0, 2.0), (0.5, 0.45)]
    e_series = [rng.normal(0.0, se, 4000) for se, _sb in scales]
    b_series = [rng.normal(0.0, sb, 4000) for _se, sb in scales]
    rms = [np.sqrt(np.mean(x * x)) for x in e_series], [np.sqrt(np.mean(x * x)) for x in b_series]
    together = np.sqrt(np.mean(np.concatenate(e_series) ** 2)) / np.sqrt(np.mean(np.concatenate(b_series) ** 2))
    assert realistic.pooled_ratio(*rms) == pytest.approx(together, rel=1e-12)
    assert abs(realistic.pooled_ratio(*rms) - np.mean(np.divide(*rms))) > 0.01
    assert realistic.pooled_ratio([2.0, 2.0], [1.0, 1.0]) == pytest.approx(2.0, rel=1e-15)
    for errors, bounds in (([1.0], [1.0, 2.0]), ([], []), ([1.0], [0.0])):
        with pytest.raises(ValueError, match="one positive bound"):
            realistic.pooled_ratio(errors, bounds)


def test_the_study_refuses_no_realisation(capsys):
    """gistools study --seeds 0 would score nothing (and the pooled ratio divide by no
    bound), --jobs 0 would run nothing: refused at the command line, exit 2, the cause
    named."""
    for flag, said in (("--seeds", "--seeds 0: at least one noise realisation"), ("--jobs", "--jobs 0: at least one")):
        with pytest.raises(SystemExit) as stop:
            study.main(["--set", "causal", flag, "0"])
        assert stop.value.code == 2
        assert said in capsys.readouterr().err


def test_the_pooled_ratio_interval_is_scipys_percentile_bootstrap():
    """realistic.pooled_ratio_interval against scipy.stats.bootstrap (percentile method,
    the realisations resampled in pairs: each error with its own bound), on 16 realisations
    whose ratios spread by 0.2 (the study's 65N spread: 1.15–1.45); another generator, so the
    two agree to the resampling noise of 4 000 draws (0.002 of a ratio at these ends: 0.006
    allowed, where an 80 % interval's ends lie 0.02 inside). With every realisation at the
    same ratio the interval is that ratio."""
    from scipy import stats  # the reference: heavy, this test only
    rng = np.random.default_rng(11)
    bounds = rng.uniform(2.5, 4.0, 16)
    errors = bounds * rng.normal(1.25, 0.2, 16)
    low, high = realistic.pooled_ratio_interval(errors, bounds)
    ref = stats.bootstrap((errors, bounds), lambda e, b: np.sqrt(np.sum(e * e) / np.sum(b * b)),
                          paired=True, vectorized=False, confidence_level=0.9, n_resamples=20000,
                          method="percentile", random_state=np.random.default_rng(5)).confidence_interval
    assert low == pytest.approx(ref.low, abs=0.006) and high == pytest.approx(ref.high, abs=0.006)
    assert low < realistic.pooled_ratio(errors, bounds) < high
    assert high - low > 0.03  # the spread shows: not a collapsed interval
    same = realistic.pooled_ratio_interval(1.3 * bounds, bounds)
    assert same == pytest.approx((1.3, 1.3), abs=1e-12)
    for level in (0.0, 1.0, 90.0):
        with pytest.raises(ValueError, match="not in"):
            realistic.pooled_ratio_interval(errors, bounds, level)
