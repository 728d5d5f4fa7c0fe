"""Training steps/s of Stable-Baselines3's TD3 on reachlab's env, beside reachlab's own trainer.

    cargo xtask python --bench-sb3     (a release wheel and train binary, SB3 + PyTorch in a
                                        venv of their own; or run this with them installed:
                                        python crates/py/bench_sb3.py PATH/TO/train)

Both train TD3 on UR3 E1 with the paper's settings (`paper-code`: batch 256, 3 x 256 networks,
one gradient step per env step after 100 learning starts), the same number of steps, interleaved
in rounds so that load drifts hit them alike. SB3 runs twice: with PyTorch's default threads (as
the paper ran it) and on one thread (as reachlab's trainer runs). The paper's published stack (SB3
and PyTorch on its PyBullet env) trained at 21.4 steps/s on this machine kind (docs/benchmarks.md,
a separate run): that figure is quoted, not measured here.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import gymnasium
import numpy as np
import torch
from stable_baselines3 import TD3
from stable_baselines3.common.noise import NormalActionNoise

import reachlab  # noqa: F401  (registers reachlab/…)

PAPER_STACK_STEPS_PER_S = 21.4
STEPS = 2_000


def sb3(threads: int | None) -> float:
    default = torch.get_num_threads()
    if threads is not None:
        torch.set_num_threads(threads)
    try:
        env = gymnasium.make("reachlab/Ur3-E1-v0")
        model = TD3(
            "MultiInputPolicy", env, learning_rate=1e-3, buffer_size=1_000_000,
            learning_starts=100, batch_size=256, tau=0.005, gamma=0.95, train_freq=1,
            gradient_steps=1, action_noise=NormalActionNoise(np.zeros(3), 0.1 * np.ones(3)),
            policy_kwargs=dict(net_arch=[256, 256, 256]), seed=0, device="cpu",
        )
        start = time.perf_counter()
        model.learn(total_timesteps=STEPS)
        return STEPS / (time.perf_counter() - start)
    finally:
        torch.set_num_threads(default)


def reachlab_trainer(train: str) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        run = Path(tmp) / "run"
        subprocess.run(
            [train, "--robot", "ur3", "--env", "e1", "--algo", "td3", "--seed", "0",
             "--total-timesteps", str(STEPS), "--run-dir", str(run), "--quiet"],
            check=True, capture_output=True,
        )
        return json.loads((run / "summary.json").read_text())["steps_per_second"]


def main() -> None:
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    train = sys.argv[1]
    rounds = 3
    runs: dict[str, list[float]] = {}
    for _ in range(rounds):
        for label, measure in [
            ("reachlab trainer (burn, one thread)", lambda: reachlab_trainer(train)),
            (f"SB3 TD3 on reachlab's env, PyTorch default threads ({torch.get_num_threads()})",
             lambda: sb3(None)),
            ("SB3 TD3 on reachlab's env, PyTorch one thread", lambda: sb3(1)),
        ]:
            runs.setdefault(label, []).append(measure())
    ours = statistics.median(runs["reachlab trainer (burn, one thread)"])
    print(f"UR3 E1 TD3, paper-code settings, {STEPS} steps, {rounds} rounds "
          f"(torch {torch.__version__}):")
    print("| | steps/s, median (range) | ÷ reachlab trainer |")
    print("|---|---|---|")
    for label, values in runs.items():
        m = statistics.median(values)
        print(f"| {label} | {m:.1f} ({min(values):.1f}–{max(values):.1f}) | {m / ours:.2f} |")
    print(f"| the paper's stack (SB3 + its PyBullet env), quoted | {PAPER_STACK_STEPS_PER_S} | "
          f"{PAPER_STACK_STEPS_PER_S / ours:.2f} |")


if __name__ == "__main__":
    main()
