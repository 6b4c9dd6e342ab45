"""What users would pick instead of the paper's learner, each trained trial by trial like it.

- `MacroQAgent` over `Grid319` (the predecessor's hand-designed 319 states, Asada et al. 1995) or a
  `UniformGrid`: tabular Q-learning with primitive-until-the-state-changes actions;
- `SarsaLambdaAgent` over a `TileCoder`: linear Sarsa(lambda) on tile-coded features (CMAC);
- `DQNAgent`: Stable-Baselines3's DQN (`pip install "issrl[dqn]"`);
- `ScriptedAgent`: the ground-truth scripted shooter, the ceiling;
- `ReactiveAgent`: the hand-written shooter on the five features, the reactive ceiling.

`issrl.experiments.compare` runs them side by side with `issrl.agent.ISSAgent` on the same seeds.
"""

from issrl.baselines.discretisers import SOCCER_UNIFORM_BOUNDS, Grid319, UniformGrid
from issrl.baselines.macro_q import MacroQAgent, StateSpace
from issrl.baselines.sarsa_lambda import SarsaLambdaAgent
from issrl.baselines.scripted import ReactiveAgent, ScriptedAgent
from issrl.baselines.tile_coding import TileCoder
from issrl.baselines.trials import TrialLearner, TrialOutcome

__all__ = [
    "Grid319",
    "MacroQAgent",
    "SOCCER_UNIFORM_BOUNDS",
    "ReactiveAgent",
    "SarsaLambdaAgent",
    "ScriptedAgent",
    "StateSpace",
    "TileCoder",
    "TrialLearner",
    "TrialOutcome",
    "UniformGrid",
]
