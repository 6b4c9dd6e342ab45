"""What users would pick instead of the paper's learner, each trained trial by trial like it.

- `Grid319` (the predecessor's hand-designed 319 states, Asada et al. 1995) and `UniformGrid`:
  fixed partitions; the tabular baselines are the learner's own macro-action Q-learning over them
  (`issrl.learner.FixedGridConfig`, `issrl.experiments.contenders.grid_learner`), so that only
  the states differ;
- `SarsaLambdaAgent` over a `TileCoder`: linear Sarsa(lambda) on tile-coded features (CMAC);
- `FittedQAgent`: fitted Q iteration with extremely randomised trees (Ernst et al. 2005), the
  batch-mode peer that reuses every stored transition at every refit;
- `DQNAgent` and `PPOAgent`: Stable-Baselines3's DQN and PPO (importable always; making one needs
  `pip install "issrl[dqn]"`);
- `ScriptedAgent`: the ground-truth scripted shooter, the ceiling;
- `ReactiveAgent`: the hand-written shooter on the five features, the reactive ceiling.

`issrl.experiments.compare` runs them side by side with `issrl.learner.ISSAgent` on the same seeds.
"""

from issrl.baselines.discretisers import SOCCER_UNIFORM_BOUNDS, Grid319, UniformGrid
from issrl.baselines.dqn import DQNAgent  # needs the DQN extra only when one is made
from issrl.baselines.fitted_q import FittedQAgent
from issrl.baselines.ppo import PPOAgent  # as DQNAgent
from issrl.baselines.sarsa_lambda import SarsaLambdaAgent
from issrl.baselines.scripted import ReactiveAgent, ScriptedAgent
from issrl.baselines.tile_coding import TileCoder

__all__ = [
    "DQNAgent", "FittedQAgent", "Grid319", "PPOAgent", "ReactiveAgent", "SOCCER_UNIFORM_BOUNDS", "SarsaLambdaAgent", "ScriptedAgent",
    "TileCoder", "UniformGrid",
]
