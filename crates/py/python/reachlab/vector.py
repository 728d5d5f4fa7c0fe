"""A gymnasium.vector.VectorEnv that steps N Rust reach environments per call, without the GIL."""

from __future__ import annotations

from typing import Any, Optional, Sequence, Union

import gymnasium
import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from reachlab import _core
from reachlab.env import Info, Obs, ReachEnv, as_actions, check_seed, options_json, split_obs


class ReachVectorEnv(gymnasium.vector.VectorEnv):
    """``num_envs`` copies of ``robot``'s environment ``env``, stepped together in Rust.

    Autoreset is gymnasium 1.x's default, ``AutoresetMode.NEXT_STEP``: the step after an
    episode ends resets that env (its action is ignored; reward 0, neither terminated nor
    truncated; the reset's observation and info). With ``autoreset_mode=AutoresetMode.SAME_STEP``
    the step that ends an episode resets it: it reports the step's reward and flags, the reset's
    observation and info, and the episode's last ones in ``info["final_obs"]`` (an object array
    of observation dicts, ``None`` for envs that did not end) and ``info["final_info"]``, as
    gymnasium's ``SyncVectorEnv`` does. ``threads`` > 1 steps slices of the envs on that many
    threads. Infos are dicts of arrays (``is_success``, ``position_error``, ``cause``, and
    ``obstacle`` in E3), each with its ``_key`` mask, as gymnasium's vector envs report them.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        robot: str = "ur3",
        env: str = "e1",
        num_envs: int = 1,
        threads: int = 1,
        render_mode: Optional[str] = None,
        autoreset_mode: Union[AutoresetMode, str] = AutoresetMode.NEXT_STEP,
        **options: Any,
    ) -> None:
        mode = AutoresetMode(autoreset_mode)
        if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
            raise ValueError(
                f"autoreset_mode {mode} is not supported: NEXT_STEP (default) or SAME_STEP"
            )
        self._same_step = mode == AutoresetMode.SAME_STEP
        self.metadata = {**self.metadata, "autoreset_mode": mode}
        self._single = ReachEnv(robot, env, render_mode=render_mode, **options)
        self._core = _core.VecEnv(
            robot, env, num_envs, options_json(options), threads,
            "same_step" if self._same_step else "next_step",
        )
        self.num_envs = num_envs
        self.render_mode = None
        self.single_observation_space = self._single.observation_space
        self.single_action_space = self._single.action_space
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._n_obs = self.single_observation_space["observation"].shape[0]
        self._row = self._n_obs + 6
        self._seeded = False

    def _obs(self, buf: bytearray, info: Info) -> Obs:
        rows = np.frombuffer(buf, dtype=np.float32).reshape(self.num_envs, self._row)
        obs = split_obs(rows, self._n_obs)
        if self._single.observes_obstacle:
            info["obstacle"] = obs["observation"][:, 6:10].copy()
            info["_obstacle"] = np.ones(self.num_envs, dtype=bool)
        return obs

    def _info(self, **columns: np.ndarray) -> Info:
        info: Info = {}
        for key, value in columns.items():
            info[key] = value
            info[f"_{key}"] = np.ones(self.num_envs, dtype=bool)
        return info

    def reset(
        self,
        *,
        seed: Union[int, Sequence[Optional[int]], None] = None,
        options: Optional[dict[str, Any]] = None,
    ) -> tuple[Obs, Info]:
        """Resets every env: an int seeds env ``i`` with ``seed + i`` (as SyncVectorEnv does), a
        list seeds each, None continues each env's stream (the first unseeded reset draws the
        seeds from ``np_random``)."""
        if seed is None:
            super().reset(seed=None)
            if self._seeded:
                seeds: list[Optional[int]] = [None] * self.num_envs
            else:
                seeds = [int(s) for s in self.np_random.integers(0, 2**63, self.num_envs)]
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            super().reset(seed=int(seed))
            seeds = [check_seed(int(seed) + i) for i in range(self.num_envs)]
        else:
            seeds = [check_seed(s) for s in seed]
            if len(seeds) != self.num_envs:
                raise ValueError(f"expected {self.num_envs} seeds, got {len(seeds)}")
        self._seeded = True
        buf, success, errors = self._core.reset(seeds)
        info = self._info(
            is_success=np.array(success, dtype=bool),
            position_error=np.frombuffer(errors, dtype=np.float32).copy(),
            cause=np.full(self.num_envs, None, dtype=object),
        )
        return self._obs(buf, info), info

    def step(
        self, actions: np.ndarray
    ) -> tuple[Obs, np.ndarray, np.ndarray, np.ndarray, Info]:
        """Steps every env with ``actions`` of shape (num_envs, 3)."""
        a = as_actions(actions, (self.num_envs, 3))
        buf, rewards, terminated, truncated, success, causes, errors = self._core.step(a.tobytes())
        info = self._info(
            is_success=np.array(success, dtype=bool),
            position_error=np.frombuffer(errors, dtype=np.float32).copy(),
            cause=np.array(causes, dtype=object),
        )
        if self._same_step:
            self._add_finals(info)
        return (
            self._obs(buf, info),
            np.frombuffer(rewards, dtype=np.float32).astype(np.float64),
            np.array(terminated, dtype=bool),
            np.array(truncated, dtype=bool),
            info,
        )

    def _add_finals(self, info: Info) -> None:
        """SAME_STEP: the ended episodes' last observations and infos, keyed and masked as
        gymnasium's ``SyncVectorEnv`` keys them (``final_obs``, ``final_info``)."""
        index, buf, success, causes, errors = self._core.finals()
        if not index:
            return
        rows = np.frombuffer(buf, dtype=np.float32).reshape(len(index), self._row)
        ended = np.zeros(self.num_envs, dtype=bool)
        ended[index] = True
        final_obs = np.full(self.num_envs, None, dtype=object)
        for k, i in enumerate(index):
            final_obs[i] = split_obs(rows[k].copy(), self._n_obs)
        final: Info = {}
        columns: dict[str, np.ndarray] = {
            "is_success": np.zeros(self.num_envs, dtype=bool),
            "position_error": np.zeros(self.num_envs, dtype=np.float32),
            "cause": np.full(self.num_envs, None, dtype=object),
        }
        columns["is_success"][index] = success
        columns["position_error"][index] = np.frombuffer(errors, dtype=np.float32)
        for k, i in enumerate(index):
            columns["cause"][i] = causes[k]
        if self._single.observes_obstacle:
            columns["obstacle"] = np.zeros((self.num_envs, 4), dtype=np.float32)
            columns["obstacle"][index] = rows[:, 6:10]
        for key, value in columns.items():
            final[key] = value
            final[f"_{key}"] = ended.copy()
        info["final_obs"] = final_obs
        info["_final_obs"] = ended.copy()
        info["final_info"] = final
        info["_final_info"] = ended.copy()

    def compute_reward(
        self, achieved_goal: np.ndarray, desired_goal: np.ndarray, info: Any
    ) -> Union[float, np.ndarray]:
        """As :meth:`reachlab.ReachEnv.compute_reward` (the task's constants are the same in every env)."""
        return self._single.compute_reward(achieved_goal, desired_goal, info)


def make_vec(robot: str = "ur3", env: str = "e1", num_envs: int = 16, **kwargs: Any) -> ReachVectorEnv:
    """``num_envs`` of ``robot``'s environment ``env``, stepped together in Rust."""
    return ReachVectorEnv(robot, env, num_envs, **kwargs)
