"""The learner: one macro-action loop over a state-space strategy, its values and its actions.

- `agent`: `ISSAgent`, the loop (eq. 1, 4.3) and its model files;
- `states`: what a state space offers the loop, and the fixed grid; `segmented`: the paper's
  segmentation (4.1-4.2); `return_grid`: the grid from the returns;
- `values`: the Q table, eq. 1, its reuse after re-segmentation (eq. 3-4) and the backward replay;
  `rewards`: what an action earns and how it is discounted;
- `action_generation`: actions of section 4.3 (target states by eq. 2, primitives where lost);
- `config`: the settings, a small config for each part; `facts`: the task's facts;
- `named`: the named learners, TOML files in `named/`.
"""

from issrl.learner.action_generation import ActionGenerator, Macro, eq2_primitive
from issrl.learner.agent import ISSAgent
from issrl.learner.config import ActionsConfig, ISSConfig, Persist, ValuesConfig
from issrl.learner.facts import LostObjects, TaskFacts
from issrl.learner.named import LEARNERS, named_learner
from issrl.learner.return_grid import ReturnGridConfig
from issrl.learner.rewards import PaperRewards, TimeRewards
from issrl.learner.segmented import SegmentationConfig, SegmentedStates
from issrl.learner.states import FixedGridConfig, FixedStates, StateSpace
from issrl.learner.values import MacroTransition, QValues, q_learning_update

__all__ = [
    "LEARNERS", "ActionGenerator", "ActionsConfig", "FixedGridConfig", "FixedStates", "ISSAgent", "ISSConfig",
    "LostObjects", "Macro", "MacroTransition", "PaperRewards", "Persist", "QValues", "ReturnGridConfig",
    "SegmentationConfig", "SegmentedStates", "StateSpace", "TaskFacts", "TimeRewards", "ValuesConfig",
    "eq2_primitive", "named_learner", "q_learning_update",
]
