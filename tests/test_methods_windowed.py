"""``windowed``: Hann-windowed, mean-free similarity spectra (thesis §6.4, rec. 5)."""

import numpy as np
from mixtures import mixture_records, run_records

from hexsep.separation import make_estimator
from hexsep.separation.windowed import WindowedSeparator, hann_spectra


def test_hann_spectrum_of_a_cosine_at_a_bin_is_half_its_amplitude():
    n = 200
    k = np.arange(n)
    S = np.column_stack([2.0 * np.cos(2 * np.pi * 10 * k / n) + 5.0, np.zeros(n)])
    spectrum, _, length = hann_spectra(S, S)
    assert length == n
    # a / 2 with the window-sum normalisation (np.hanning is the symmetric window: 1e-5 off)
    np.testing.assert_allclose(spectrum[10, 0], 1.0, rtol=1e-4)
    assert spectrum[0, 0] < 1e-3  # the offset 5 is removed; what is left is the tone's leakage
    np.testing.assert_allclose(spectrum[:, 1], 0.0, atol=1e-15)


def test_hann_window_cuts_the_leakage_of_an_off_bin_tone():
    n = 200
    k = np.arange(n)
    S = np.cos(2 * np.pi * 10.5 * k / n)[:, None]
    hann, _, _ = hann_spectra(S, S)
    rectangular = np.abs(np.fft.rfft(S - S.mean(axis=0), axis=0)) / n
    far = slice(30, None)  # 20 bins and more from the tone
    assert hann[far].max() < 0.05 * rectangular[far].max()


def test_windowed_recovers_the_contact_of_a_known_mixture():
    records, F_inte = mixture_records()
    state, inte, _ = run_records("windowed", records)
    wind = np.array([r.F for r in records])[500:] - F_inte[500:]
    err = inte[500:] - F_inte[500:]
    assert np.sqrt(np.mean(err**2)) < 0.15 * np.sqrt(np.mean(wind**2))
    assert isinstance(make_estimator("windowed").separator_class(), WindowedSeparator)
