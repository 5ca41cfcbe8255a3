"""The observer's response to the true forces, computed by hand for the oracle's tests.

From the thesis's equations and Drake's quaternion only: nothing here calls the oracle or the
observer, whose logged outputs the tests compare against it.
"""

from __future__ import annotations

import numpy as np


def observer_recursion(u: np.ndarray, a: np.ndarray) -> np.ndarray:
    """y_0 = 0, y_{k+1} = y_k + a (u_k - y_k), row k the value before the update at step k.

    Written from eq. 2.4-2.5 (not from the oracle): delta_{k+1} = delta_k + T (f_k + W_hat_k),
    W_hat_k = K_0 (P_k - delta_k); with an exact model the momentum moves by
    P_{k+1} - P_k = T (f_k + W_k), W_k the true wrench, so
    W_hat_{k+1} = K_0 (P_{k+1} - delta_{k+1}) = W_hat_k + T K_0 (W_k - W_hat_k): a = T K_0.
    """
    y = np.zeros((len(u) + 1, u.shape[1]))
    for k in range(len(u)):
        y[k + 1] = y[k] + a * (u[k] - y[k])
    return y


def in_body(q_WB: np.ndarray, F_W: np.ndarray) -> np.ndarray:
    """F_B = R_WB^T F_W, R_WB from Drake's own quaternion (not the oracle's arithmetic)."""
    from pydrake.common.eigen_geometry import Quaternion
    from pydrake.math import RotationMatrix

    R = [RotationMatrix(Quaternion(q / np.linalg.norm(q))).matrix() for q in q_WB]
    return np.einsum("nji,nj->ni", np.array(R), F_W)


SETTLE = 1.5
"""[s] from the start of the hand recursion (at y = 0, where the oracle is not) to the first
compared sample: the start's difference decays as (1 - T K_0)^k, 0.9625^600 = 1.1e-10."""


def filtered_truth(truth: dict, gain=None) -> dict:
    """The true interaction and total disturbance forces in B through the observer's recursion
    run by hand, at every control step from the fixture's start and at the logged rows after
    SETTLE: {"F_inte_filt", "F_dist_filt"} (steps), {"log_rows", "log_inte", "log_dist"},
    and "bound", the start's decay over SETTLE times 100 N (more than any force of the run)."""
    a = truth["T"] * (truth["gain"] if gain is None else np.asarray(gain, float))
    F_inte = truth["F_inte_B"]
    F_dist = F_inte + in_body(truth["q_WB"], truth["F_aero_W"] + truth["F_tether_W"])
    inte, dist = observer_recursion(F_inte, a), observer_recursion(F_dist, a)
    t = truth["t"]
    steps = np.r_[t, t[-1] + truth["T"]]  # row k of the recursion: before the update at steps[k]
    series = truth["series"]
    rows = np.flatnonzero((series["t"] >= t[0] + SETTLE) & (series["t"] <= steps[-1]))
    # A logged row at time t holds the updates scheduled strictly before t: the log's times
    # (n 0.05) and the updates' (k T) can differ in the last bit, and Drake runs an update
    # due at the step's end time at the start of the next step, after the log.
    index = np.searchsorted(steps, series["t"][rows], side="left")
    settled = t >= t[0] + SETTLE
    return {"F_inte_filt": inte[:-1][settled], "F_dist_filt": dist[:-1][settled],
            "F_inte": F_inte[settled], "F_dist": F_dist[settled], "log_rows": rows,
            "log_inte": inte[index], "log_dist": dist[index],
            "bound": float(np.max((1 - a) ** round(SETTLE / truth["T"])) * 100.0)}

