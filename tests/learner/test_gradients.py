"""Gradients that survive noise: a windowed slope on a noisy ramp, exact lines, broken runs, and
the sensor noise read back from data."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from issrl.learner.gradients import GradientWindow, slope_noise_factor
from issrl.learner.noise import sensor_noise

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


def test_the_sensor_noise_is_read_back_per_feature_from_a_moving_trial():
    rng = np.random.default_rng(1)
    t = np.arange(600) * DT
    clean = np.column_stack([np.sin(t), 0.3 + 0.1 * t, np.zeros_like(t)])
    sigma = np.array([0.02, 0.01, 0.0])
    noisy = clean + rng.normal(0.0, 1.0, clean.shape) * sigma
    found = sensor_noise(noisy, np.ones(len(t) - 2, dtype=bool))
    np.testing.assert_allclose(found[:2], sigma[:2], rtol=0.1)
    assert found[2] == 0.0
    assert np.all(sensor_noise(clean, np.ones(len(t) - 2, dtype=bool)) < 1e-3)  # the curvature alone
    assert sensor_noise(noisy[:11], np.zeros(9, dtype=bool)) is None  # no unbroken triple


def test_the_learner_reads_the_real_robot_conditions_noise_from_its_first_trial():
    from issrl import ISSAgent
    from issrl.experiments.config import ShootConfig
    from issrl.presets import REAL_ROBOT_ENV_KWARGS

    for condition, seed in (("real-robot", 0), ("real-robot", 2), ("simulation", 0)):
        config = ShootConfig(condition=condition, start="easy", learner="iss-persist-time", agent={"noise_aware": True})
        env = config.make_env()
        agent = ISSAgent(env.observation_space, env.action_space, config=config.agent_config(), seed=seed)
        agent.train(env, 1)
        if condition == "simulation":
            assert np.all(agent.noise_ < 0.002)  # the motion's curvature only
        else:  # image features carry a little more than the noise put on them (pixels, stray pixels)
            ratio = agent.noise_ / np.array(REAL_ROBOT_ENV_KWARGS["sensor_noise_std"])
            assert np.all((ratio > 0.6) & (ratio < 1.4)), ratio


def test_a_saved_learner_keeps_its_noise_and_widened_thresholds(tmp_path):
    from issrl import ISSAgent
    from issrl.experiments.config import ShootConfig

    config = ShootConfig(condition="real-robot", start="easy", agent={"noise_aware": True, "gradient_window": 5})
    env = config.make_env()
    agent = ISSAgent(env.observation_space, env.action_space, config=config.agent_config(), seed=0)
    agent.train(env, 2)
    loaded = ISSAgent.load(agent.save(tmp_path / "model"))
    np.testing.assert_array_equal(loaded.noise_, agent.noise_)
    assert loaded.store_.eps == agent.store_.eps > config.agent_config().eps
    assert loaded.segmentation_.variance_threshold == agent.segmentation_.variance_threshold
    # and it goes on as the original does
    assert loaded.train(env, 1).rows()[0]["n_data"] == agent.train(env, 1).rows()[0]["n_data"]
