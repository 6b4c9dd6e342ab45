"""Section 4.2: weighted linear regression of the gradient and its unbiased residual variance."""

import numpy as np
import pytest

from issrl.segmentation.local_model import fit_local_model

S = np.array([[0.0], [1.0], [2.0], [3.0], [4.0]])
SDOT = np.array([[1.0], [3.0], [4.0], [8.0], [9.0]])


def test_regression_and_unbiased_variance_on_five_points_by_hand():
    # Least squares: slope = Sxy / Sxx = 21 / 10 = 2.1, intercept = 5 - 2.1 * 2 = 0.8.
    # Residuals 0.2, 0.1, -1.0, 0.9, -0.2: RSS = 1.9, unbiased variance = 1.9 / (5 - 2).
    model = fit_local_model(S, SDOT, weights=np.array([1.0]))
    assert model.coef[0, 0] == pytest.approx(2.1)
    assert model.intercept[0] == pytest.approx(0.8)
    assert model.residual_variance == pytest.approx(1.9 / 3)
    assert model.predict(np.array([10.0]))[0] == pytest.approx(21.8)


def test_variance_is_measured_in_the_weighted_norm():
    model = fit_local_model(S, SDOT, weights=np.array([2.0]))
    assert model.residual_variance == pytest.approx(4 * 1.9 / 3)


def test_observation_counts_weight_the_regression():
    # Counting the middle point 3 times pulls the line toward it.
    plain = fit_local_model(S, SDOT, np.array([1.0]))
    weighted = fit_local_model(S, SDOT, np.array([1.0]), counts=np.array([1, 1, 3, 1, 1]))
    assert abs(weighted.predict(np.array([2.0]))[0] - 4.0) < abs(plain.predict(np.array([2.0]))[0] - 4.0)


def test_an_exact_linear_field_has_zero_variance_in_several_dimensions():
    rng = np.random.default_rng(0)
    s = rng.normal(size=(20, 3))
    a = rng.normal(size=(3, 3))
    b = rng.normal(size=3)
    model = fit_local_model(s, s @ a.T + b, np.ones(3))
    assert model.coef == pytest.approx(a)
    assert model.intercept == pytest.approx(b)
    assert model.residual_variance == pytest.approx(0.0, abs=1e-20)


def test_too_few_points_for_an_unbiased_variance_give_no_model():
    assert fit_local_model(S[:2], SDOT[:2], np.array([1.0])) is None
    assert fit_local_model(S[:3], SDOT[:3], np.array([1.0])) is not None


def test_a_constant_feature_does_not_break_the_fit():
    # Lost-object states: a feature pinned at +L has zero spread; lstsq still fits the rest.
    s = np.column_stack([np.linspace(0, 1, 10), np.full(10, 2.0)])
    sdot = np.column_stack([2 * s[:, 0], np.zeros(10)])
    model = fit_local_model(s, sdot, np.ones(2))
    assert model.residual_variance == pytest.approx(0.0, abs=1e-20)
