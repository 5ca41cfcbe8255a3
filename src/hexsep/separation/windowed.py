"""``windowed``: the thesis's ICA with a Hann-windowed, mean-free similarity (§6.4, rec. 5).

The thesis observes that choosing the "other" IC by the RMS difference of the FFT magnitudes
of the hover and calibration windows "is not distinct enough", and recommends a window
function against spectral leakage. Here, for each IC i and each window (the last N samples,
N = min(n1, n2)):

    s = S[-N:, i] - mean(S[-N:, i]),   P_i(f) = |rfft(h * s)| / sum(h),   h = Hann(N)

(``numpy.hanning``, so the coefficients compare amplitudes, as the thesis's |rfft| / N does),
and the coefficient is the RMS over the bins of P_prio,i - P_cali,i; the smallest marks the
IC removed. The mean removal is that of ``centred`` (the hover window's mean is the push
seen through W, a DC bin that would dominate); the offset is also ``centred``'s, mu -
mean(F_prio). So ``windowed`` differs from ``centred`` by the window alone.

Assumes, like the thesis: three sources in three force channels, one of them the "other"
disturbance, present with the same spectrum in hover and in calibration.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from hexsep.separation.centred import CentredEstimator, CentredSeparator
from hexsep.separation.stream import register_estimator


def hann_spectra(S_prio: NDArray[np.float64], S_cali: NDArray[np.float64]
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64], int]:
    """Amplitude spectra of the mean-free, Hann-windowed last N = min(n1, n2) samples.

    Returns (spectrum_prio (N // 2 + 1, k), spectrum_cali, N); bin j is at j / (N T_s) Hz.
    """
    n = min(len(S_prio), len(S_cali))
    window = np.hanning(n)[:, None]
    spectra = []
    for S in (S_prio[-n:], S_cali[-n:]):
        centred = S - S.mean(axis=0)
        spectra.append(np.abs(np.fft.rfft(window * centred, axis=0)) / window.sum())
    return spectra[0], spectra[1], n


class WindowedSeparator(CentredSeparator):
    """``centred`` with a Hann window on each mean-free IC window before the FFT."""

    def similarity(self, S_prio, S_cali):
        spectrum_prio, spectrum_cali, n = hann_spectra(S_prio, S_cali)
        return np.sqrt(np.mean((spectrum_prio - spectrum_cali) ** 2, axis=0)), n


@register_estimator("windowed")
class WindowedEstimator(CentredEstimator):
    """The ``windowed`` method, fitted once on the hover and calibration windows of F_obse."""

    separator_class = WindowedSeparator
