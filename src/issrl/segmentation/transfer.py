"""Reuse of the knowledge obtained by experiences, section 4.4, eq. 3 and 4.

After a re-segmentation, the action values of the new states are the count-weighted mix of the old
ones. With T the n_old x n_new matrix whose entry t(j, i) counts the stored representatives s_k
that were in old state j and are now in new state i,

    w_ji = t(j, i) / sum_l t(l, i)                       (eq. 4)
    Q(new_i, a) = sum_j w_ji Q(old_j, a)                 (eq. 3)

A new state that holds no representative has no weights; it keeps the default value given.
"""

from __future__ import annotations

import numpy as np

__all__ = ["count_matrix", "transfer_weights", "transfer_q"]


def count_matrix(old_labels: np.ndarray, new_labels: np.ndarray, n_old: int, n_new: int) -> np.ndarray:
    """T(old, new): how many representatives moved from each old state to each new one."""
    old_labels = np.asarray(old_labels, dtype=np.int64)
    new_labels = np.asarray(new_labels, dtype=np.int64)
    if old_labels.shape != new_labels.shape:
        raise ValueError(f"label arrays differ in shape: {old_labels.shape} vs {new_labels.shape}")
    t = np.zeros((n_old, n_new), dtype=np.int64)
    np.add.at(t, (old_labels, new_labels), 1)
    return t


def transfer_weights(t: np.ndarray) -> np.ndarray:
    """Eq. 4: w[j, i] = t(j, i) / sum_l t(l, i); columns of empty new states are all zero."""
    t = np.asarray(t, dtype=np.float64)
    totals = t.sum(axis=0)
    return np.divide(t, totals, out=np.zeros_like(t), where=totals > 0)


def transfer_q(q_old: np.ndarray, t: np.ndarray, default: float = 0.0) -> np.ndarray:
    """Eq. 3: Q_new[i, a] = sum_j w[j, i] Q_old[j, a]; `default` for new states with no data.

    Args:
        q_old: old action values, shape (n_old, n_actions).
        t: count matrix T, shape (n_old, n_new).
        default: value of every action of a new state that holds no representative.
    """
    w = transfer_weights(t)
    q_new = w.T @ np.asarray(q_old, dtype=np.float64)
    q_new[w.sum(axis=0) == 0] = default
    return q_new
