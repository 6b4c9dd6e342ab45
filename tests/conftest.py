"""Shared fixtures: a fresh soccer environment per test."""

import os

# A window-less SDL, so render_mode="human" (pygame) runs on CI machines without a screen.
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import gymnasium as gym  # noqa: E402
import pytest  # noqa: E402

import issrl  # noqa: F401  (registers issrl/SoccerShoot-v0)
from issrl.envs.soccer import SoccerShootEnv  # noqa: E402


@pytest.fixture
def env() -> SoccerShootEnv:
    """An unwrapped, reset soccer environment (seed 0, `paper` start)."""
    soccer = SoccerShootEnv()
    soccer.reset(seed=0)
    return soccer


@pytest.fixture
def made_env() -> gym.Env:
    """The registered environment with its standard wrappers (time limit, checker)."""
    wrapped = gym.make(issrl.SOCCER_ENV_ID)
    yield wrapped
    wrapped.close()
