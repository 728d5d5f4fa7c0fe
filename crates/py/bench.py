"""Steps per second of the Python env, single and vectorised, beside the Rust env alone.

    cargo xtask python --bench     (builds a release wheel first; or run this with it installed)

Actions are uniform in [-1, 1] (drawn beforehand, so numpy's generator is not timed); an
episode that ends is reset (the vector env resets on the next step, as gymnasium's NEXT_STEP).
"""

from __future__ import annotations

import subprocess
import time

import numpy as np

import reachlab


def single(robot: str, env_name: str, steps: int) -> float:
    env = reachlab.make(robot, env_name)
    env.reset(seed=0)
    actions = np.random.default_rng(1).uniform(-1, 1, (steps, 3)).astype(np.float32)
    start = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def vector(robot: str, env_name: str, n: int, threads: int, steps: int) -> float:
    env = reachlab.make_vec(robot, env_name, n, threads=threads)
    env.reset(seed=0)
    calls = steps // n
    actions = np.random.default_rng(1).uniform(-1, 1, (calls, n, 3)).astype(np.float32)
    start = time.perf_counter()
    for a in actions:
        env.step(a)
    return calls * n / (time.perf_counter() - start)


def main() -> None:
    for robot, env_name in [("ur3", "e1"), ("ur3", "e3")]:
        steps = 100_000
        print(f"python {robot} {env_name} single: {single(robot, env_name, steps):,.0f} steps/s")
        for threads in (1, 2):
            rate = vector(robot, env_name, 16, threads, steps)
            print(f"python {robot} {env_name} vector x16, {threads} thread(s): {rate:,.0f} env steps/s")
        subprocess.run(
            ["cargo", "run", "-q", "--release", "-p", "reachlab-py", "--example", "rate", "--",
             robot, env_name, str(steps)],
            check=True,
        )


if __name__ == "__main__":
    main()
