"""The first tie's rule on its own: how well the line along which `iss` first cuts CartPole's one
state holds the pole, fitted three ways (docs/research-log.md F55, F56).

Each seed's learner (`ISSConfig()`) trains until its first split; the record of that one state is
what the first tie was fitted on. Its two primitives' lines are fitted again: to the returns
themselves on every feature ("plain", the tie before F56), to their Manly transform at
`manly_lambda` on every feature ("manly"), and as the product fits them (`fit_tie` at the default
`value_split_p`: the transform and the features whose slopes differ, "product"). Each fit's rule,
"push left where primitive 0's fitted return is the larger", is played alone over reset seeds
1000-1019. A seed whose state never splits within `--episodes` reports none. The record is
today's learner's: since F61 the one exploration makes up for the tie's test, 60 visits per
coefficient of each primitive; F55 and F56 ran on the records of greedy choice at 30.

    python -m research.first_tie --seeds 0 1 2 3 4 5 6 7 8 9 --jobs 2
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence

import gymnasium as gym
import numpy as np
from joblib import Parallel, delayed

from issrl import ISSAgent
from issrl.learner.segmented import SegmentationConfig
from issrl.segmentation.tie import fit_tie, manly_lambda, manly_transform

TASK = "CartPole-v1"
PLAY_SEEDS = range(1000, 1020)

Side = tuple[np.ndarray, np.ndarray, np.ndarray]


def first_record(seed: int, episodes: int) -> tuple[tuple[Side, Side], np.ndarray, int] | None:
    """The record of primitives 0 and 1 (scaled points, mean step returns, visits) when the first
    split is made, the norm's weights and the episodes it took; None if no split within `episodes`."""
    env = gym.make(TASK)
    agent = ISSAgent(env.observation_space, env.action_space, seed=seed)
    log = agent.train(env, episodes, callback=lambda trial, row: agent.n_states < 2)
    if agent.n_states < 2:
        return None
    store = agent.states_.segmentation.store
    n = store.n
    has = store.step_return_count[:n] > 0
    sides = []
    for m in (0, 1):
        rows = np.flatnonzero(has & (store.primitive[:n] == m))
        visits = store.step_return_count[rows]
        sides.append((store.scaled(store.s[rows]), store.step_return_sum[rows] / visits, visits))
    return (sides[0], sides[1]), store.weights.copy(), len(log.success)


def tie_line(sides: tuple[Side, Side], transform: Callable[[np.ndarray], np.ndarray]) -> tuple[np.ndarray, float]:
    """Direction and offset (scaled units) of primitive 0's fitted line less primitive 1's, each a
    visit-weighted least-squares line of the transformed returns."""
    coefs = []
    for x, y, visits in sides:
        w = np.sqrt(visits.astype(np.float64))
        design = np.column_stack([x, np.ones(len(y))])
        coef, *_ = np.linalg.lstsq(design * w[:, None], transform(y) * w, rcond=None)
        coefs.append(coef)
    difference = coefs[0] - coefs[1]
    return difference[:-1], float(difference[-1])


def play(direction: np.ndarray, offset: float, weights: np.ndarray) -> float:
    """The mean return of the rule over `PLAY_SEEDS`."""
    env = gym.make(TASK)
    returns = []
    for reset_seed in PLAY_SEEDS:
        observation, _ = env.reset(seed=reset_seed)
        total, done = 0.0, False
        while not done:
            action = 0 if float((observation * weights) @ direction) + offset > 0 else 1
            observation, reward, terminated, truncated, _ = env.step(action)
            total += float(reward)
            done = terminated or truncated
        returns.append(total)
    return float(np.mean(returns))


def measure(seed: int, episodes: int) -> dict[str, object]:
    """One seed's row: episodes to the first split, the transform's scale 1 / |lam| in steps, and
    each fit's return."""
    found = first_record(seed, episodes)
    if found is None:
        return {"seed": seed, "episodes": None}
    sides, weights, taken = found
    lam = manly_lambda(*sides)
    centre = float(np.concatenate([sides[0][1], sides[1][1]]).mean())
    plain = play(*tie_line(sides, lambda y: y), weights)
    manly = play(*tie_line(sides, lambda y: manly_transform(y, lam, centre)), weights)
    tie = fit_tie(*sides, SegmentationConfig().value_split_p)
    product = play(tie.direction, tie.offset, weights) if tie is not None else None
    return {"seed": seed, "episodes": taken, "scale": (1.0 / abs(lam)) if lam else None,
            "plain": plain, "manly": manly, "product": product,
            "features": [int(i) for i in np.flatnonzero(tie.direction)] if tie is not None else []}


def rows_over_seeds(measure: Callable[[int, int], dict[str, object]], description: str,
                    argv: Sequence[str] | None) -> list[dict[str, object]]:
    """`measure(seed, episodes)` of each seed the command line names (--seeds, --episodes, --jobs)."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(10)))
    parser.add_argument("--episodes", type=int, default=500, help="episodes to wait for the first split")
    parser.add_argument("--jobs", type=int, default=1)
    args = parser.parse_args(argv)
    return Parallel(n_jobs=args.jobs)(delayed(measure)(seed, args.episodes) for seed in args.seeds)


def main(argv: Sequence[str] | None = None) -> None:
    rows = rows_over_seeds(measure, __doc__.splitlines()[0], argv)
    print("seed  episodes  scale  plain  manly  product  its features")
    for row in rows:
        if row["episodes"] is None:
            print(f"{row['seed']:4d}  none")
            continue
        scale = f"{row['scale']:5.1f}" if row["scale"] is not None else "    -"
        product = f"{row['product']:7.1f}" if row["product"] is not None else "   none"
        print(f"{row['seed']:4d}  {row['episodes']:8d}  {scale}  {row['plain']:5.1f}  {row['manly']:5.1f}  {product}  {row['features']}")
    split = [row for row in rows if row["episodes"] is not None]
    if split:
        products = [r["product"] for r in split if r["product"] is not None]
        print(f"mean over {len(split)} seeds that split: plain {np.mean([r['plain'] for r in split]):.1f}, "
              f"manly {np.mean([r['manly'] for r in split]):.1f}; product {np.mean(products):.1f} "
              f"over the {len(products)} of them it ties")


if __name__ == "__main__":
    main()
