"""Behaviour cloning of `pf` in `pathfollow/Follow-v0`, with numpy only.

Rolls `ExpertPolicy("pf")` out on generated worlds of one family, fits a small MLP
(one hidden tanh layer, trained by full-batch Adam on the mean squared action error)
from observations to the expert's actions, and evaluates it beside `pf` and `direct`
on unseen worlds of the same family (seeds after the training ones): reached rate and
mean time over the lower bound of the reached episodes.

    python examples/behaviour_cloning.py [--family clutter] [--difficulty 1]
        [--train 30] [--test 20] [--epochs 400] [--hidden 64] [--seed 0] [--seconds S]

docs/envs.md quotes one run. Everything is seeded: the same arguments print the same
table.
"""

from __future__ import annotations

import argparse
import math
import statistics
from collections.abc import Callable
from typing import Any

import numpy as np

from pathfollow.envs import ExpertPolicy, FollowEnv

Policy = Callable[[FollowEnv, np.ndarray], np.ndarray]


def expert_data(env: FollowEnv, seeds: range) -> tuple[np.ndarray, np.ndarray]:
    """Observations and pf's actions along pf's own episodes on these worlds."""
    xs, ys = [], []
    expert = ExpertPolicy("pf")
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        expert.reset(env)
        done = False
        while not done:
            action = expert(env)
            xs.append(obs)
            ys.append(action)
            obs, _, terminated, truncated, _ = env.step(action)
            done = terminated or truncated
    return np.array(xs, dtype=np.float64), np.array(ys, dtype=np.float64)


class Mlp:
    """x -> tanh(x W1 + b1) W2 + b2, clipped to the action box."""

    def __init__(self, n_in: int, hidden: int, rng: np.random.Generator) -> None:
        self.w1 = rng.normal(0.0, 1.0 / math.sqrt(n_in), (n_in, hidden))
        self.b1 = np.zeros(hidden)
        self.w2 = rng.normal(0.0, 1.0 / math.sqrt(hidden), (hidden, 2))
        self.b2 = np.zeros(2)

    def params(self) -> list[np.ndarray]:
        return [self.w1, self.b1, self.w2, self.b2]

    def __call__(self, x: np.ndarray) -> np.ndarray:
        out: np.ndarray = np.tanh(x @ self.w1 + self.b1) @ self.w2 + self.b2
        return out

    def fit(self, x: np.ndarray, y: np.ndarray, epochs: int, lr: float = 3e-3) -> float:
        """Full-batch Adam (Kingma and Ba 2015) on the mean squared error; its final value."""
        moments = [(np.zeros_like(p), np.zeros_like(p)) for p in self.params()]
        b1, b2, eps = 0.9, 0.999, 1e-8
        loss = math.inf
        for step in range(1, epochs + 1):
            h = np.tanh(x @ self.w1 + self.b1)
            err = h @ self.w2 + self.b2 - y
            loss = float(np.mean(err**2))
            g_out = 2.0 * err / len(x)
            g_w2, g_b2 = h.T @ g_out, g_out.sum(axis=0)
            g_h = (g_out @ self.w2.T) * (1.0 - h**2)
            g_w1, g_b1 = x.T @ g_h, g_h.sum(axis=0)
            for p, g, (m, v) in zip(self.params(), (g_w1, g_b1, g_w2, g_b2), moments, strict=True):
                m *= b1
                m += (1 - b1) * g
                v *= b2
                v += (1 - b2) * g * g
                p -= lr * (m / (1 - b1**step)) / (np.sqrt(v / (1 - b2**step)) + eps)
        return loss


def evaluate(env: FollowEnv, seeds: range, make: Callable[[], Any]) -> tuple[float, float]:
    """Reached rate and mean time over the lower bound (reached episodes with one)."""
    reached, ratios = 0, []
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        policy = make()
        if isinstance(policy, ExpertPolicy):
            policy.reset(env)
        done, info = False, {}
        while not done:
            action = policy(env) if isinstance(policy, ExpertPolicy) else policy(obs)
            obs, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        result, bound = info["result"], info["lower_bound"]
        if result["reached"]:
            reached += 1
            if bound:
                ratios.append(result["time_to_target"] / bound)
    return reached / len(seeds), statistics.fmean(ratios) if ratios else math.nan


def direct_policy(env: FollowEnv) -> Callable[[np.ndarray], np.ndarray]:
    """Head straight for the player (the observation's `player` slice)."""
    where = env.layout.slices()["player"]

    def act(obs: np.ndarray) -> np.ndarray:
        d = obs[where].astype(np.float64)
        n = float(np.hypot(*d))
        return d / n if n > 0 else np.zeros(2)

    return act


def main(argv: list[str] | None = None) -> list[tuple[str, float, float]]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--family", default="clutter")
    ap.add_argument("--difficulty", type=int, default=1)
    ap.add_argument("--train", type=int, default=30, help="training worlds")
    ap.add_argument("--test", type=int, default=20, help="unseen evaluation worlds")
    ap.add_argument("--epochs", type=int, default=400)
    ap.add_argument("--hidden", type=int, default=64)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--seconds", type=float, default=None, help="episode limit (s)")
    args = ap.parse_args(argv)
    env = FollowEnv(
        family=args.family, difficulty=args.difficulty, boids=0, max_episode_seconds=args.seconds
    )
    x, y = expert_data(env, range(args.train))
    net = Mlp(x.shape[1], args.hidden, np.random.default_rng(args.seed))
    loss = net.fit(x, y, args.epochs)
    print(f"{len(x)} expert steps from {args.train} worlds; final training MSE {loss:.4f}")
    unseen = range(10_000, 10_000 + args.test)  # worlds never trained on
    rows = [
        ("pf (the expert)", *evaluate(env, unseen, lambda: ExpertPolicy("pf"))),
        ("behaviour cloning", *evaluate(env, unseen, lambda: lambda o: np.clip(net(o), -1, 1))),
        ("direct", *evaluate(env, unseen, lambda: direct_policy(env))),
    ]
    print(f"\n{args.test} unseen {args.family}-d{args.difficulty} worlds:\n")
    print("| policy | reached | time / lower bound |")
    print("|---|---|---|")
    for name, rate, ratio in rows:
        print(f"| {name} | {100 * rate:.0f}% | {ratio:.2f} |")
    return rows


if __name__ == "__main__":
    main()
