"""Gradients that survive noise: a windowed slope on a noisy ramp, exact lines and broken runs."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from issrl.learner.gradients import GradientWindow, slope_noise_factor

DT = 0.03  # the real robot's sampling


def _gradients(window, outputs, primitive=0):
    w = GradientWindow(window, DT)
    found = [w.push(primitive, a, b) for a, b in zip(outputs[:-1], outputs[1:], strict=True)]
    return [f for f in found if f is not None]


def test_a_windowed_gradient_recovers_a_noisy_ramps_slope_where_the_one_step_difference_does_not():
    # A feature rising at 0.5 a second, read with noise of 0.01 every 30 ms (the real-robot
    # condition's noise on sizes): the one-step difference's noise is sqrt(2) 0.01 / 0.03 = 0.47
    # a second, about the slope itself; over 10 steps it is 0.01 / 0.03 x sqrt(12 / 1320) = 0.032.
    rng = np.random.default_rng(0)
    t = np.arange(400) * DT
    outputs = (0.2 + 0.5 * t + rng.normal(0.0, 0.01, len(t)))[:, None]
    one_step = np.array([g[0] for _, g in _gradients(1, outputs)])
    windowed = np.array([g[0] for _, g in _gradients(10, outputs)])
    # Stated tolerance: every windowed estimate within 0.15 a second (30 % of the slope; 4.7 of
    # its standard deviations), half of them within 0.03.
    assert np.max(np.abs(windowed - 0.5)) < 0.15 and np.median(np.abs(windowed - 0.5)) < 0.03
    assert np.median(np.abs(one_step - 0.5)) > 0.2 and np.mean(np.abs(one_step - 0.5) > 0.15) > 0.6
    assert abs(np.std(windowed) - 0.01 / DT * np.sqrt(slope_noise_factor(10))) < 0.01


@settings(max_examples=50, deadline=None)
@given(window=st.integers(1, 12), slope=st.floats(-5, 5), start=st.floats(-1, 1), steps=st.integers(13, 40))
def test_on_a_noise_free_line_every_window_gives_the_slope(window, slope, start, steps):
    outputs = (start + slope * DT * np.arange(steps))[:, None]
    found = _gradients(window, outputs)
    assert len(found) == steps - window  # one datum a step once the window is full
    for position, gradient in found:
        np.testing.assert_allclose(gradient, [slope], atol=1e-9)
    if window > 1:  # stored at the window's mean
        np.testing.assert_allclose(found[0][0], outputs[: window + 1].mean(axis=0))


def test_another_primitive_or_a_jump_starts_a_new_run():
    w = GradientWindow(3, DT)
    line = [np.array([0.1 * i]) for i in range(10)]
    assert [w.push(0, line[i], line[i + 1]) is not None for i in range(4)] == [False, False, True, True]
    assert w.push(1, line[4], line[5]) is None  # another primitive: three more steps needed
    assert w.push(1, line[7], line[8]) is None  # not from the last s_next: a new run
    w.reset()
    assert w.push(1, line[8], line[9]) is None
