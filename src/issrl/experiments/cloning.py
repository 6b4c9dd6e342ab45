"""Behaviour cloning of the scripted shooter onto the five features: one lower bound on what a
reactive policy (a function of the paper's observation alone) can do on a start preset.

The scripted shooter (`issrl.envs.scripted`) sees the ground truth. Its choices, recorded with the
features the robot saw at the time, are fitted by a scikit-learn `ExtraTreesClassifier`; the fitted
trees then drive the robot from the features alone. Where two situations look alike in the
features but want different primitives (a lost ball, one side of the ball or the other), the
classifier can only take the majority: how much that costs is what the clone measures. A clone is
a lower bound, not the ceiling: the hand-written `FeatureController` beats it on most presets.

The expert trials are played on seeds `EXPERT_SEED_BASE + i`, which no evaluation of `issrl
calibrate` uses (it evaluates on seeds 0, 1, ... by default).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from sklearn.ensemble import ExtraTreesClassifier

import issrl
from issrl.envs.scripted import ScriptedShooter
from issrl.envs.starts import ManoeuvreStart

__all__ = ["EXPERT_SEED_BASE", "ClonedPolicy", "clone_scripted", "expert_demonstrations"]

EXPERT_SEED_BASE = 1_000_000
"""First trial seed of the expert demonstrations: far from every evaluation seed."""


def expert_demonstrations(start: str | ManoeuvreStart, trials: int) -> tuple[np.ndarray, np.ndarray]:
    """(features, primitives) of every step of `trials` scripted-shooter trials from `start`."""
    if trials < 1:
        raise ValueError(f"trials={trials!r} must be at least 1")
    env = gym.make(issrl.SOCCER_ENV_ID, start=start)
    shooter = ScriptedShooter(env)
    features, actions = [], []
    for trial in range(trials):
        observation, _ = env.reset(seed=EXPERT_SEED_BASE + trial)
        while True:
            action = shooter(observation)
            features.append(observation)
            actions.append(action)
            observation, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                break
    env.close()
    return np.asarray(features, dtype=np.float64), np.asarray(actions, dtype=np.int64)


class ClonedPolicy:
    """A fitted extra-trees classifier used as a policy: `policy(observation) -> primitive`.

    scikit-learn's `predict` costs about 15 ms for one sample on 100 trees (input checks and a
    call per tree), which makes a 300-trial evaluation take most of an hour. The policy therefore
    reads the fitted trees' public arrays (`tree_.children_left`, `feature`, `threshold`, `value`)
    once, and walks all trees at once with numpy: the same leaves, the same mean class
    probabilities and so the same choice as `classifier.predict`, about a hundred times faster.
    """

    def __init__(self, classifier: ExtraTreesClassifier, samples: int) -> None:
        self.classifier = classifier
        self.samples = samples
        """Number of (features, primitive) pairs it was fitted on."""
        trees = [estimator.tree_ for estimator in classifier.estimators_]
        offsets = np.cumsum([0] + [tree.node_count for tree in trees[:-1]])
        self._roots = offsets.astype(np.int64)
        left = np.concatenate([np.where(t.children_left >= 0, t.children_left + o, -1) for t, o in zip(trees, offsets)])
        right = np.concatenate([np.where(t.children_right >= 0, t.children_right + o, -1) for t, o in zip(trees, offsets)])
        self._leaf = left < 0
        # A leaf points at itself, so every tree can take the same number of steps.
        index = np.arange(len(left))
        self._left, self._right = np.where(self._leaf, index, left), np.where(self._leaf, index, right)
        self._feature = np.concatenate([np.maximum(t.feature, 0) for t in trees])
        self._threshold = np.concatenate([t.threshold for t in trees])
        values = np.concatenate([t.value[:, 0, :] for t in trees])
        self._probability = values / values.sum(axis=1, keepdims=True)
        self._depth = max(estimator.get_depth() for estimator in classifier.estimators_)

    def __call__(self, observation: np.ndarray) -> int:
        # scikit-learn's trees compare float32 features against float64 thresholds.
        x = np.asarray(observation, dtype=np.float32).astype(np.float64)
        node = self._roots
        for _ in range(self._depth):
            go_left = x[self._feature[node]] <= self._threshold[node]
            node = np.where(go_left, self._left[node], self._right[node])
            if self._leaf[node].all():
                break
        return int(self.classifier.classes_[self._probability[node].sum(axis=0).argmax()])


def clone_scripted(
    start: str | ManoeuvreStart, trials: int, seed: int = 0, n_estimators: int = 100, min_samples_leaf: int = 2
) -> ClonedPolicy:
    """Fit extra-trees to `trials` scripted-shooter trials from `start`; returns the cloned policy.

    Args:
        start: the start preset (or range) of the demonstrations.
        trials: expert trials recorded (see `issrl calibrate --clone-trials` for the measured choice).
        seed: the classifier's random_state.
        n_estimators, min_samples_leaf: scikit-learn's; two samples a leaf keep single noisy
            labels from deciding a region alone.
    """
    features, actions = expert_demonstrations(start, trials)
    classifier = ExtraTreesClassifier(
        n_estimators=n_estimators, min_samples_leaf=min_samples_leaf, random_state=seed, n_jobs=1
    )
    classifier.fit(features, actions)
    return ClonedPolicy(classifier, len(actions))
