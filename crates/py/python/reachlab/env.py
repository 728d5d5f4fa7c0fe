"""A gymnasium.Env over one Rust reach environment."""

from __future__ import annotations

import json
from typing import Any, Optional, Sequence, Union

import gymnasium
import numpy as np
from gymnasium import spaces

from reachlab import _core

Obs = dict[str, np.ndarray]
Info = dict[str, Any]


def options_json(options: dict[str, Any]) -> Optional[str]:
    """The env options (``action_step_factor``, ``profile``, ``slerp``, ``swept_collision_check``,
    ``keep_state_on_rejection``, ``max_episode_steps``) as the Rust side reads them."""
    return json.dumps(options) if options else None


def check_seed(seed: Optional[int]) -> Optional[int]:
    """A seed the Rust env takes (a whole number in [0, 2**64)), else ValueError."""
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"seed must be an int or None, got {type(seed).__name__}")
    if not 0 <= int(seed) < 2**64:
        raise ValueError(f"seed must lie in [0, 2**64), got {seed}")
    return int(seed)


def as_actions(action: Any, shape: tuple[int, ...]) -> np.ndarray:
    """``action`` as a C-contiguous float32 array of ``shape``, else TypeError/ValueError."""
    a = np.asarray(action)
    if a.dtype.kind not in "fiu":
        raise TypeError(f"actions must be real numbers, got an array of dtype {a.dtype}")
    if a.shape != shape:
        raise ValueError(f"action must have shape {shape}, got {a.shape}")
    return np.ascontiguousarray(a, dtype=np.float32)


def split_obs(values: np.ndarray, n_obs: int) -> Obs:
    """``observation ‖ achieved ‖ desired`` (last axis) as the goal dict."""
    return {
        "observation": values[..., :n_obs],
        "achieved_goal": values[..., n_obs : n_obs + 3],
        "desired_goal": values[..., n_obs + 3 : n_obs + 6],
    }


class ReachEnv(gymnasium.Env[Obs, np.ndarray]):
    """The reach task of one built-in robot (``robot``, ``env`` in ``e1``/``e2``/``e3``).

    Observations are goal dicts (``observation``, ``achieved_goal``, ``desired_goal``) with the
    Rust env's spaces; actions are 3 tool displacements in [-1, 1] (clipped). Episodes truncate
    themselves after 100 steps (no TimeLimit wrapper is needed). ``options`` are the Rust env's
    options (``reachlab.env.options_json``). Rendering is not implemented (the web playground,
    ``cargo xtask serve``, draws the robots): ``render_mode`` must be None.
    """

    metadata = {"render_modes": [], "render_fps": 10}

    def __init__(
        self, robot: str = "ur3", env: str = "e1", render_mode: Optional[str] = None, **options: Any
    ) -> None:
        if render_mode is not None:
            raise ValueError(
                f"render_mode {render_mode!r} is not supported: reachlab renders in its web "
                "playground (cargo xtask serve), not from Python"
            )
        self.render_mode = None
        self.robot, self.env_name = robot, env
        self._core = _core.Env(robot, env, options_json(options))
        s = self._core.spaces()
        self.action_space = box(*s["action"])
        goal = box(*s["goal"])
        self.observation_space = spaces.Dict(
            {"observation": box(*s["observation"]), "achieved_goal": goal, "desired_goal": goal}
        )
        self._n_obs = len(s["observation"][0])
        self._observes_obstacle: bool = self._core.observes_obstacle()
        self._started = False
        self._seeded = False

    @property
    def observes_obstacle(self) -> bool:
        """Whether the observation carries the obstacle (E3: centre and radius at ``[6:10]``)."""
        return self._observes_obstacle

    @property
    def max_episode_steps(self) -> int:
        """The episode's step limit (the Rust env truncates there)."""
        return self._core.max_episode_steps()

    def descriptor(self) -> dict[str, Any]:
        """The description that rebuilds this env (``policy.json``'s ``env`` section)."""
        return json.loads(self._core.descriptor())

    def _obs(self, buf: bytearray, info: Info) -> Obs:
        obs = split_obs(np.frombuffer(buf, dtype=np.float32), self._n_obs)
        if self._observes_obstacle:
            # E3: the episode's obstacle, so compute_reward relabels with the transition's own.
            info["obstacle"] = obs["observation"][6:10].copy()
        return obs

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[dict[str, Any]] = None
    ) -> tuple[Obs, Info]:
        """Starts an episode; ``seed`` reseeds the Rust env (and ``np_random``). Without a seed
        the env continues its stream, which the first unseeded reset seeds from ``np_random``."""
        rust_seed = check_seed(seed)
        super().reset(seed=rust_seed)
        if rust_seed is None and not self._seeded:
            rust_seed = int(self.np_random.integers(0, 2**63))
        self._seeded = True
        buf, info = self._core.reset(rust_seed)
        self._started = True
        return self._obs(buf, info), info

    def step(self, action: np.ndarray) -> tuple[Obs, float, bool, bool, Info]:
        """One step: ``action`` of shape (3,), real numbers, finite."""
        if not self._started:
            raise gymnasium.error.ResetNeeded("call reset before step")
        a = as_actions(action, (3,))
        buf, reward, terminated, truncated, info = self._core.step(a.tobytes())
        return self._obs(buf, info), float(reward), terminated, truncated, info

    def compute_reward(
        self,
        achieved_goal: np.ndarray,
        desired_goal: np.ndarray,
        info: Union[Info, Sequence[Info], np.ndarray, None],
    ) -> Union[float, np.ndarray]:
        """The step's reward for other goals, vectorised as SB3's HER calls it: goals of shape
        (..., 3) and one info per goal (a dict, a list or an object array of dicts; None for
        none); a float for one goal, a float32 array of shape ``goals.shape[:-1]`` otherwise. With
        the infos the steps returned, the rewards are the steps' rewards bit for bit (E3: each
        info's cause and obstacle; infos without them are refused there, info=None uses the current
        episode's obstacle and charges no penalty)."""
        a = np.ascontiguousarray(achieved_goal, dtype=np.float32)
        d = np.ascontiguousarray(desired_goal, dtype=np.float32)
        if a.shape != d.shape or a.shape[-1:] != (3,):
            raise ValueError(
                f"goals must have equal shapes (..., 3), got {a.shape} and {d.shape}"
            )
        batch = a.shape[:-1]
        n = int(np.prod(batch, dtype=np.int64))
        causes: Optional[list[Optional[str]]] = None
        obstacles: Optional[bytes] = None
        if info is not None:
            infos = [info] * n if isinstance(info, dict) else list(np.asarray(info, dtype=object).ravel())
            causes = [i.get("cause") for i in infos]
            if self._observes_obstacle and infos:
                if not all("obstacle" in i for i in infos):
                    raise ValueError(
                        "E3's reward depends on each transition's obstacle and failure: pass the "
                        "infos its steps returned (SB3: HerReplayBuffer(copy_info_dict=True)), "
                        "or info=None for the current episode's obstacle and no penalty"
                    )
                obstacles = np.ascontiguousarray(
                    np.stack([i["obstacle"] for i in infos]), dtype=np.float32
                ).tobytes()
        out = np.frombuffer(
            self._core.compute_rewards(a.tobytes(), d.tobytes(), causes, obstacles),
            dtype=np.float32,
        ).reshape(batch)
        return float(out) if batch == () else out


def box(low: list[float], high: list[float]) -> spaces.Box:
    """A float32 Box from the Rust env's bounds."""
    return spaces.Box(np.array(low, np.float32), np.array(high, np.float32), dtype=np.float32)


def make(robot: str = "ur3", env: str = "e1", **options: Any) -> ReachEnv:
    """``robot``'s environment ``env`` (``reachlab.ROBOTS`` lists them), unwrapped."""
    return ReachEnv(robot, env, **options)
