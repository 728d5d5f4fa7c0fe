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


def rust(robot: str, env_name: str, steps: int) -> float:
    out = subprocess.run(
        ["cargo", "run", "-q", "--release", "-p", "reachlab-py", "--example", "rate", "--",
         robot, env_name, str(steps)],
        check=True, capture_output=True, text=True,
    ).stdout
    return float(out.split(":")[-1].split()[0])


def main() -> None:
    """Rounds of the four measurements interleaved, so load drifts hit them alike; medians and
    ranges over the rounds."""
    for (robot, env_name), steps, rounds in [(("ur3", "e1"), 100_000, 5), (("ur3", "e3"), 20_000, 3)]:
        runs: dict[str, list[float]] = {}
        for _ in range(rounds):
            for label, measure in [
                ("rust env", lambda: rust(robot, env_name, steps)),
                ("python single", lambda: single(robot, env_name, steps)),
                ("python vector x16, 1 thread", lambda: vector(robot, env_name, 16, 1, steps)),
                ("python vector x16, 2 threads", lambda: vector(robot, env_name, 16, 2, steps)),
            ]:
                runs.setdefault(label, []).append(measure())
        for label, rates in runs.items():
            rates.sort()
            print(
                f"{robot} {env_name} {label}: median {rates[len(rates) // 2]:,.0f} steps/s "
                f"(range {rates[0]:,.0f}-{rates[-1]:,.0f}, {rounds} rounds of {steps:,})"
            )


if __name__ == "__main__":
    main()
