"""The parts of the paper's learner, joined by `issrl.agent.ISSAgent`'s macro-action loop.

- `state_space`: what a state is (the learned segmentation of 4.1-4.2, or a fixed or frozen one);
- `values`: the Q table, eq. 1, and its reuse after re-segmentation (eq. 3-4);
- `action_generation`: actions of section 4.3 (target states by eq. 2, primitives where lost);
- `replay`: remembered macro transitions (beyond the paper, docs/design.md);
- `config`: the settings, `ISSConfig`.
"""

from issrl.learner.action_generation import ActionGenerator, Macro, eq2_primitive
from issrl.learner.config import ISSConfig
from issrl.learner.replay import MacroMemory, MacroTransition
from issrl.learner.state_space import FixedStates, FrozenStates, LostObjects, SegmentedStates, StateSpace
from issrl.learner.values import QValues, q_learning_update

__all__ = [
    "ActionGenerator", "FixedStates", "FrozenStates", "ISSConfig", "LostObjects", "Macro", "MacroMemory",
    "MacroTransition", "QValues", "SegmentedStates", "StateSpace", "eq2_primitive", "q_learning_update",
]
