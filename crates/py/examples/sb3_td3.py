"""Stable-Baselines3's TD3 on reachlab's UR3 E1 with the paper's settings, saved, loaded, judged.

    pip install reachlab stable-baselines3        # the wheel: see the README's "From Python"
    python crates/py/examples/sb3_td3.py [--steps 100000] [--her] [--out runs/sb3-td3]

The settings are what the paper's training script passed to SB3 (reachlab's `paper-code` preset:
learning rate 1e-3, batch 256, gamma 0.95, 3 x 256 networks, Gaussian action noise 0.1, SB3's
defaults otherwise). The env is the gymnasium registration `reachlab/Ur3-E1-v0`, stepped in Rust,
unchanged for SB3: a `gymnasium.Env` with goal-dict observations, so `MultiInputPolicy` and
`HerReplayBuffer` take it as they take the paper's PyBullet env. After training, the model is
saved, loaded again with `TD3.load`, and judged on 100 seeded targets (the paper's Table 5
recipe: success rate, mean position error of the successes).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import gymnasium
import numpy as np
from stable_baselines3 import TD3, HerReplayBuffer
from stable_baselines3.common.noise import NormalActionNoise

import reachlab  # noqa: F401  (registers reachlab/… with gymnasium)


def paper_td3(env: gymnasium.Env, her: bool, seed: int) -> TD3:
    """TD3 as the paper's script built it (reachlab's `paper-code` preset, SB3's names)."""
    extra = {}
    if her:
        extra = dict(
            replay_buffer_class=HerReplayBuffer,
            replay_buffer_kwargs=dict(n_sampled_goal=4, goal_selection_strategy="future"),
        )
    return TD3(
        "MultiInputPolicy",
        env,
        learning_rate=1e-3,
        buffer_size=1_000_000,
        learning_starts=100,
        batch_size=256,
        tau=0.005,
        gamma=0.95,
        train_freq=1,
        gradient_steps=1,
        action_noise=NormalActionNoise(np.zeros(3), 0.1 * np.ones(3)),
        policy_kwargs=dict(net_arch=[256, 256, 256]),
        seed=seed,
        device="cpu",
        verbose=0,
        **extra,
    )


def judge(model: TD3, episodes: int = 100, first_seed: int = 1000) -> tuple[float, float]:
    """Success rate and mean position error (m) of the successes, deterministic actions."""
    env = gymnasium.make("reachlab/Ur3-E1-v0")
    successes, errors = 0, []
    for i in range(episodes):
        obs, _ = env.reset(seed=first_seed + i)
        while True:
            action, _ = model.predict(obs, deterministic=True)
            obs, _, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                if info["is_success"]:
                    successes += 1
                    errors.append(info["position_error"])
                break
    return successes / episodes, float(np.mean(errors)) if errors else float("nan")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100_000)
    parser.add_argument("--her", action="store_true")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("runs/sb3-td3"))
    args = parser.parse_args()

    env = gymnasium.make("reachlab/Ur3-E1-v0")
    model = paper_td3(env, args.her, args.seed)
    start = time.perf_counter()
    model.learn(total_timesteps=args.steps)
    seconds = time.perf_counter() - start
    print(f"SB3 TD3{'+HER' if args.her else ''}: {args.steps} steps in {seconds:.0f} s "
          f"({args.steps / seconds:.1f} steps/s)")

    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "td3_ur3_e1.zip"
    model.save(path)
    loaded = TD3.load(path, env=env, device="cpu")
    success, error = judge(loaded)
    print(f"saved {path}; loaded again: success {success:.2f} on 100 seeded targets, "
          f"mean position error {error * 1000:.1f} mm")


if __name__ == "__main__":
    main()
