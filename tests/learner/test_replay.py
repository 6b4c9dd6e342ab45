"""The macro-transition memory used for replay (docs/design.md)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from issrl.learner.replay import NO_PRIMITIVE, MacroMemory


def fill(memory: MacroMemory, count: int) -> None:
    for k in range(count):
        target = None if k % 2 else np.full(memory.dim, -k)
        primitive = k if k % 2 else None
        memory.append(np.full(memory.dim, k), primitive, target, 0.1 * k, np.full(memory.dim, k + 1), k % 3 == 0, k + 1)


@given(capacity=st.integers(1, 8), count=st.integers(0, 30))
def test_round_trip_keeps_the_newest_in_order(capacity, count):
    memory = MacroMemory(capacity, dim=2)
    fill(memory, count)
    kept = min(capacity, count)
    arrays = memory.arrays()
    assert arrays["replay_start"][:, 0].tolist() == list(range(count - kept, count))
    restored = MacroMemory.from_arrays(arrays, capacity, dim=2)
    assert len(restored) == kept
    for name, saved in arrays.items():
        assert np.array_equal(restored.arrays()[name], saved)
    # Draws by chronological position pick the same transitions in both layouts.
    if kept:
        positions = np.arange(kept)[::-1]
        assert np.array_equal(memory.start[memory.chronological_slots()[positions]],
                              restored.start[restored.chronological_slots()[positions]])


def test_a_target_action_has_no_primitive():
    memory = MacroMemory(3, dim=1)
    memory.append(np.zeros(1), None, np.ones(1), -0.1, np.ones(1), False, 3)
    assert memory.primitive[0] == NO_PRIMITIVE and memory.target[0, 0] == 1.0
    with pytest.raises(ValueError, match="either a primitive or a target"):
        memory.append(np.zeros(1), 2, np.ones(1), -0.1, np.ones(1), False, 3)


def test_bad_saved_memory_is_named():
    memory = MacroMemory(4, dim=2)
    fill(memory, 3)
    arrays = memory.arrays()
    arrays["replay_end"] = arrays["replay_end"][:, :1]
    with pytest.raises(ValueError, match="replay_end"):
        MacroMemory.from_arrays(arrays, 4, dim=2)
    with pytest.raises(ValueError, match="capacity 2"):
        MacroMemory.from_arrays(memory.arrays(), 2, dim=2)
