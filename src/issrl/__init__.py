"""issrl: reinforcement learning with incremental state space segmentation.

After Takahashi, Asada and Hosoda, "Reasonable Performance in Less Learning Time by Real Robot
Based on Incremental State Space Segmentation", IROS 1996. Importing the package registers the
soccer shooting task as the Gymnasium environment ``issrl/SoccerShoot-v0`` (the simulation of
section 6) and ``issrl/SoccerShootReal-v0`` (the real-robot condition of section 7, see
`issrl.presets`).
"""

from gymnasium.envs.registration import register, registry

from issrl.presets import REAL_ROBOT_ENV_KWARGS, REAL_ROBOT_MAX_EPISODE_STEPS

__version__ = "0.2.0"

SOCCER_ENV_ID = "issrl/SoccerShoot-v0"
SOCCER_MAX_EPISODE_STEPS = 450
"""Time limit of one trial: 450 control steps of 1/30 s, i.e. 15 s of simulated time."""

SOCCER_REAL_ENV_ID = "issrl/SoccerShootReal-v0"

# gymnasium's passive checker is left out: the full `check_env` runs in the test suite, and the
# passive one breaks an env whose first reset was refused (its data-reuse check then fails at the
# next step with "cannot unpack non-iterable NoneType", gymnasium 1.x).
if SOCCER_ENV_ID not in registry:
    register(
        id=SOCCER_ENV_ID,
        entry_point="issrl.envs.soccer:SoccerShootEnv",
        max_episode_steps=SOCCER_MAX_EPISODE_STEPS,
        disable_env_checker=True,
    )
if SOCCER_REAL_ENV_ID not in registry:
    register(
        id=SOCCER_REAL_ENV_ID,
        entry_point="issrl.envs.soccer:SoccerShootEnv",
        max_episode_steps=REAL_ROBOT_MAX_EPISODE_STEPS,
        kwargs=REAL_ROBOT_ENV_KWARGS,
        disable_env_checker=True,
    )

from issrl.learner import ISSAgent, ISSConfig, TaskFacts, named_learner  # noqa: E402  (after the registration)

__all__ = [
    "ISSAgent", "ISSConfig", "SOCCER_ENV_ID", "SOCCER_MAX_EPISODE_STEPS", "SOCCER_REAL_ENV_ID", "TaskFacts", "__version__",
    "named_learner",
]
