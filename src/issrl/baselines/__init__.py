"""What users would pick instead of the paper's learner, each trained trial by trial like it.

- `Grid319` (the predecessor's hand-designed 319 states, Asada et al. 1995) and `UniformGrid`:
  fixed partitions (and, for swap experiments, `ControllerPartition`, a controller's choices as
  states, and `PositionGrid`, 20 hand-chosen cells of three features); the tabular baselines are
  the learner's own macro-action Q-learning over them
  (`ISSAgent(..., states=issrl.learner.FixedStates(Grid319()))`), so that only the states differ;
- `SarsaLambdaAgent` over a `TileCoder`: linear Sarsa(lambda) on tile-coded features (CMAC);
- `FittedQAgent`: fitted Q iteration with extremely randomised trees (Ernst et al. 2005), the
  batch-mode peer that reuses every stored transition at every refit;
- `DQNAgent`: Stable-Baselines3's DQN (importable always; making one needs `pip install "issrl[dqn]"`);
- `ScriptedAgent`: the ground-truth scripted shooter, the ceiling;
- `ReactiveAgent`: the hand-written shooter on the five features, the reactive ceiling;
- `RacingSearch`: a racing coordinate search over a fixed partition's policies, the instrument that
  asks what comparing whole policies reaches where Q-learning over aliased states settles lower.

`issrl.experiments.compare` runs them side by side with `issrl.learner.ISSAgent` on the same seeds.
"""

from issrl.baselines.discretisers import SOCCER_UNIFORM_BOUNDS, ControllerPartition, Grid319, PositionGrid, UniformGrid
from issrl.baselines.dqn import DQNAgent  # needs the DQN extra only when one is made
from issrl.baselines.fitted_q import FittedQAgent
from issrl.baselines.policy_search import RacingSearch
from issrl.baselines.sarsa_lambda import SarsaLambdaAgent
from issrl.baselines.scripted import ReactiveAgent, ScriptedAgent
from issrl.baselines.tile_coding import TileCoder

__all__ = ["ControllerPartition", "DQNAgent", "FittedQAgent", "Grid319", "PositionGrid", "RacingSearch", "ReactiveAgent", "SOCCER_UNIFORM_BOUNDS", "SarsaLambdaAgent", "ScriptedAgent", "TileCoder", "UniformGrid"]
