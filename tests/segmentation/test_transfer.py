"""Section 4.4: Q transfer through the count matrix (eq. 3 and 4)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from issrl.segmentation.transfer import count_matrix, transfer_q, transfer_weights

# Nine representatives: 3 old states, 4 new states.
OLD = np.array([0, 0, 0, 1, 1, 2, 2, 2, 2])
NEW = np.array([0, 0, 1, 1, 2, 2, 3, 3, 3])


def test_count_matrix_by_hand():
    assert count_matrix(OLD, NEW, 3, 4).tolist() == [[2, 1, 0, 0], [0, 1, 1, 0], [0, 0, 1, 3]]


def test_eq4_weights_by_hand_on_3_old_4_new():
    w = transfer_weights(count_matrix(OLD, NEW, 3, 4))
    expected = [[1.0, 0.5, 0.0, 0.0], [0.0, 0.5, 0.5, 0.0], [0.0, 0.0, 0.5, 1.0]]
    assert w == pytest.approx(np.array(expected))


def test_eq4_weights_sum_to_one():
    w = transfer_weights(count_matrix(OLD, NEW, 3, 4))
    assert w.sum(axis=0) == pytest.approx(np.ones(4))


def test_eq3_mixes_old_q_by_hand():
    q_old = np.array([[1.0, 0.0], [3.0, 2.0], [5.0, -1.0]])
    q_new = transfer_q(q_old, count_matrix(OLD, NEW, 3, 4))
    assert q_new == pytest.approx(np.array([[1.0, 0.0], [2.0, 1.0], [4.0, 0.5], [5.0, -1.0]]))


def test_a_new_state_without_data_gets_the_default():
    t = count_matrix(np.array([0, 1]), np.array([0, 0]), 2, 2)
    q_new = transfer_q(np.array([[1.0], [3.0]]), t, default=-7.0)
    assert q_new.tolist() == [[2.0], [-7.0]]


def test_mismatched_labels_are_refused():
    with pytest.raises(ValueError, match="shape"):
        count_matrix(np.zeros(3), np.zeros(4), 1, 1)


@given(
    labels=st.lists(st.tuples(st.integers(0, 3), st.integers(0, 4)), min_size=1, max_size=60),
    q=st.lists(st.floats(-10, 10), min_size=4, max_size=4),
)
def test_transferred_q_lies_within_the_old_values_it_mixes(labels, q):
    old, new = np.array(labels).T
    t = count_matrix(old, new, 4, 5)
    q_old = np.array(q)[:, None]
    q_new = transfer_q(q_old, t)
    for i in range(5):
        sources = np.flatnonzero(t[:, i])
        if len(sources):
            assert q_old[sources].min() - 1e-9 <= q_new[i, 0] <= q_old[sources].max() + 1e-9
