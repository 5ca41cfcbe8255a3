"""A bank of random-walk models for a filter whose process noise is not known in advance.

The wind a vehicle meets is steady for tens of seconds, then changes by metres per second
within a second (a gust, a shift, turbulence): no single random-walk rate fits both. A bank
of r models that differ only in the walk's rate q_j [per sample] is run as an interacting
multiple-model (IMM) estimator: each model keeps its own Gaussian (x_j, P_j), and per sample

    c_j = sum_i pi_ij mu_i,   mu_i|j = pi_ij mu_i / c_j                          (mixing)
    x0_j = sum_i mu_i|j x_i,  P0_j = sum_i mu_i|j (P_i + (x_i - x0_j)(x_i - x0_j)^T)
    P_j^- = P0_j + q_j^2 D,   x_j, P_j = the filter's update from (x0_j, P_j^-)  (model j)
    mu_j ∝ N(nu_j; 0, S_j) c_j                                                (probabilities)
    x = sum_j mu_j x_j,       P = sum_j mu_j (P_j + (x_j - x)(x_j - x)^T)        (output)

with pi_ij = P(model j at k | model i at k-1) the Markov switching prior, D the diagonal mask
of the states that walk, nu_j and S_j model j's innovation and its covariance. Source:
Bar-Shalom, Li & Kirubarajan, "Estimation with Applications to Tracking and Navigation",
Wiley 2001, §11.6 (the multiple-model approach; the IMM's cycle as above). Each model keeps
its own covariance, so a slow model stays confident while a fast one is kept alive beside it;
collapsing the bank to one Gaussian every sample (GPB1, the cheaper member) left the slow and
the middle model with the fast one's covariance and the same probability (tried on gust_45
seed 0: 0.38 / 0.38 / 0.24 in steady wind).

The functions below are the maths, one per piece; :class:`WalkBank` holds a validated
model set. The filters using it are in :mod:`hexsep.separation.aero_model`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


def switching_matrix(n: int, stay: float) -> NDArray[np.float64]:
    """(n, n) Markov switching prior: ``stay`` on the diagonal, the rest spread evenly over
    the other models (each row sums to 1). The mean sojourn in a model is 1 / (1 - stay)
    samples."""
    if n == 1:
        return np.ones((1, 1))
    off = (1.0 - stay) / (n - 1)
    return np.full((n, n), off) + (stay - off) * np.eye(n)


def gaussian_log_likelihood(innovation: NDArray[np.float64], S: NDArray[np.float64]) -> float:
    """log N(nu; 0, S) = -(m log 2 pi + log det S + nu^T S^-1 nu) / 2 for the innovation nu
    (m,) and its covariance S (m, m), symmetric positive definite (Cholesky)."""
    L = np.linalg.cholesky(S)
    y = np.linalg.solve(L, innovation)
    m = len(innovation)
    return float(-0.5 * (m * math.log(2.0 * math.pi) + 2.0 * np.sum(np.log(np.diag(L)))
                         + y @ y))


def model_probabilities(mu: NDArray[np.float64], transition: NDArray[np.float64],
                        log_likelihoods: NDArray[np.float64]) -> NDArray[np.float64]:
    """Posterior model probabilities (r,): the prior predicted through the switching matrix,
    transition.T @ mu, times each model's likelihood, normalised (in logs, shifted by the
    largest, so that no likelihood underflows)."""
    prior = transition.T @ np.asarray(mu, float)
    ll = np.asarray(log_likelihoods, float)
    weights = prior * np.exp(ll - np.max(ll))
    return weights / weights.sum()


def moment_match(weights: NDArray[np.float64], means: NDArray[np.float64],
                 covariances: NDArray[np.float64]
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(mean (n,), covariance (n, n)) of the Gaussian mixture sum_j w_j N(means_j, cov_j):
    the mean of the means and the mean covariance plus the spread of the means."""
    w = np.asarray(weights, float)
    mean = w @ means
    d = means - mean
    cov = np.einsum("j,jab->ab", w, covariances) + np.einsum("j,ja,jb->ab", w, d, d)
    return mean, 0.5 * (cov + cov.T)


@dataclass(frozen=True)
class WalkBank:
    """A model set: the random walk's rates (one per model, increasing) [state unit per
    sample] and the probability of staying in a model from one sample to the next."""

    levels: tuple[float, ...]
    stay: float

    def __post_init__(self) -> None:
        levels = tuple(self.levels) if np.ndim(self.levels) == 1 else ()
        if not (levels and all(isinstance(v, (int, float, np.floating))
                               and not isinstance(v, bool) and math.isfinite(v) and v > 0
                               for v in levels)
                and all(a < b for a, b in zip(levels, levels[1:], strict=False))):
            raise ValueError(f"WalkBank.levels must be one or more positive finite rates in "
                             f"increasing order, got {self.levels!r}")
        if not (isinstance(self.stay, (int, float)) and not isinstance(self.stay, bool)
                and 0.0 < self.stay <= 1.0 and (len(levels) == 1 or self.stay < 1.0)):
            raise ValueError(f"WalkBank.stay must be a probability in (0, 1) (1 only for a single "
                             f"model), got {self.stay!r}")
        object.__setattr__(self, "levels", tuple(float(v) for v in levels))

    @property
    def transition(self) -> NDArray[np.float64]:
        return switching_matrix(len(self.levels), self.stay)

    def initial_probabilities(self) -> NDArray[np.float64]:
        """Every model equally likely (nothing known of the wind yet)."""
        return np.full(len(self.levels), 1.0 / len(self.levels))

    def rms_level(self, mu: NDArray[np.float64]) -> float:
        """sqrt(sum_j mu_j q_j^2): the walk's rate the probabilities mu stand for."""
        return float(np.sqrt(np.asarray(mu, float) @ np.square(self.levels)))


def mixing_weights(mu: NDArray[np.float64], transition: NDArray[np.float64]
                   ) -> NDArray[np.float64]:
    """(r, r) mixing probabilities mu_i|j = pi_ij mu_i / c_j, c_j = sum_i pi_ij mu_i: the
    probability that model i was in effect at k-1 given that j is at k (columns sum to 1)."""
    joint = transition * np.asarray(mu, float)[:, None]
    return joint / joint.sum(axis=0, keepdims=True)


@dataclass(frozen=True, eq=False)
class BankState:
    """The IMM's state: each model's mean (r, n) and covariance (r, n, n), their
    probabilities (r,)."""

    means: NDArray[np.float64]
    covariances: NDArray[np.float64]
    mu: NDArray[np.float64]

    def combined(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(x, P): the bank's output, the moment-matched mixture of its models."""
        return moment_match(self.mu, self.means, self.covariances)

    def part(self, states: slice) -> BankState:
        """The bank restricted to some states (the wind of an augmented filter)."""
        return BankState(self.means[:, states].copy(),
                         self.covariances[:, states, states].copy(), self.mu.copy())


def initial_bank_state(bank: WalkBank, x0: NDArray[np.float64], P0: NDArray[np.float64]
                       ) -> BankState:
    """Every model at (x0, P0), equally likely."""
    r = len(bank.levels)
    return BankState(np.tile(np.asarray(x0, float), (r, 1)),
                     np.tile(np.asarray(P0, float), (r, 1, 1)), bank.initial_probabilities())


Update = Callable[[NDArray[np.float64], NDArray[np.float64]],
                  tuple[NDArray[np.float64], NDArray[np.float64], float, float]]


def imm_step(state: BankState, bank: WalkBank, walking: NDArray[np.bool_],
             update: Update, prepare: Callable | None = None) -> tuple[BankState, float]:
    """One IMM cycle (module docstring): mixing, each model's prediction by its walk rate on
    the states ``walking`` marks (n,), its update ``update(x0_j, P_j^-)`` returning
    (x_j, P_j, log N(nu_j; 0, S_j), s_j) (an EKF or an iterated EKF), the probabilities.
    ``prepare``, if given, is called once with the (r, n) mixed means before the updates (a
    caller evaluates its measurement model for every model at once there). Returns the new
    state and sum_j mu_j s_j, a per-model statistic of the caller's (the noise sample of
    :func:`matched_variance`) averaged with the new probabilities."""
    transition = bank.transition
    weights = mixing_weights(state.mu, transition)
    mask = np.diag(np.asarray(walking, float))
    priors = [moment_match(weights[:, j], state.means, state.covariances)
              for j in range(len(bank.levels))]
    if prepare is not None:
        prepare(np.array([x0 for x0, _ in priors]))
    means, covariances, log_likelihoods, statistics = [], [], [], []
    for (x0, P0), q in zip(priors, bank.levels, strict=True):
        x, P, ll, statistic = update(x0, P0 + q * q * mask)
        means.append(x)
        covariances.append(P)
        log_likelihoods.append(ll)
        statistics.append(statistic)
    mu = model_probabilities(state.mu, transition, np.array(log_likelihoods))
    return BankState(np.array(means), np.array(covariances), mu), float(mu @ statistics)


def noise_sample(innovation: NDArray[np.float64], HPH: NDArray[np.float64]) -> float:
    """One sample's estimate of a common measurement variance r (R = r I):
    (nu^T nu - tr(H P^- H^T)) / m, unbiased because E[nu nu^T] = H P^- H^T + R (m the
    innovation's length, HPH = H P^- H^T)."""
    return float((innovation @ innovation - np.trace(HPH)) / len(innovation))


def matched_variance(previous: float, sample: float, forgetting: float, low: float,
                     high: float) -> float:
    """Covariance matching of the measurement noise (Mehra, "Approaches to adaptive
    filtering", IEEE Trans. Automatic Control 17(5), 1972; with exponential forgetting as
    Sage & Husa 1969): r_k = (1 - f) r_(k-1) + f s_k for the noise sample s_k
    (:func:`noise_sample`), clipped to the stated bounds [low, high]."""
    return float(np.clip((1.0 - forgetting) * previous + forgetting * sample, low, high))
