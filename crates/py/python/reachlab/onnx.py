"""reachlab actors exported to ONNX (``cargo run -p train --release -- onnx``), run with onnxruntime.

Each ``actor.onnx`` maps ``obs`` (float32, ``[batch, input_dim]``: achieved_goal ‖ desired_goal ‖
observation, the order SB3's ``CombinedExtractor`` uses) to ``action`` (``[-1, 1]``, what the env
takes) and ``displacement`` (the commanded tool displacement in metres). Its metadata names every
input column and carries the ``policy.json`` it came from, so the file alone rebuilds its env::

    from reachlab.onnx import OnnxPolicy
    policy = OnnxPolicy("pretrained/ur3/e1/td3/actor.onnx")
    env = policy.make_env()
    obs, _ = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(policy.predict(obs))

onnxruntime is an optional dependency (``pip install reachlab[onnx]``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Optional, Sequence, Union

import numpy as np

from reachlab.env import Obs, ReachEnv


class OnnxPolicy:
    """A reachlab actor in an ONNX file, run with onnxruntime (CPU unless ``providers`` say)."""

    def __init__(self, path: Union[str, Path], providers: Optional[Sequence[str]] = None) -> None:
        try:
            import onnxruntime
        except ImportError as e:  # pragma: no cover - depends on the install
            raise ImportError(
                "OnnxPolicy needs onnxruntime: pip install 'reachlab[onnx]' (or onnxruntime)"
            ) from e
        self.path = Path(path)
        self.session = onnxruntime.InferenceSession(
            str(self.path), providers=list(providers or ["CPUExecutionProvider"])
        )
        meta = self.session.get_modelmeta().custom_metadata_map
        missing = [
            k
            for k in ("reachlab.observation_layout", "reachlab.input_columns", "reachlab.policy")
            if k not in meta
        ]
        if missing:
            raise ValueError(
                f"{self.path} is not a reachlab actor (its metadata lacks {', '.join(missing)}); "
                "export one with `cargo run -p train --release -- onnx`"
            )
        #: ``goal_dim``, ``observation_dim`` and ``clip`` (applied inside the graph).
        self.layout: dict[str, Any] = json.loads(meta["reachlab.observation_layout"])
        #: Names of the input columns, e.g. ``achieved_goal.x`` … ``observation.velocity.z``.
        self.input_columns: list[str] = json.loads(meta["reachlab.input_columns"])
        #: The ``policy.json`` the actor was exported from (algorithm, env, recipe, evaluation).
        self.policy: dict[str, Any] = json.loads(meta["reachlab.policy"])
        #: Metres of tool displacement per unit action.
        self.action_step_factor = float(meta["reachlab.action_step_factor"])

    def make_env(self) -> ReachEnv:
        """The environment the actor was trained in, rebuilt from its ``policy.json``."""
        env = self.policy["env"]
        return ReachEnv(env["robot"], env["env"], **env.get("options", {}))

    def inputs(self, obs: Obs) -> np.ndarray:
        """The network input for a goal observation (one, or a batch along the first axis)."""
        parts = []
        for key, width in (
            ("achieved_goal", self.layout["goal_dim"]),
            ("desired_goal", self.layout["goal_dim"]),
            ("observation", self.layout["observation_dim"]),
        ):
            if key not in obs:
                raise KeyError(f"the observation has no {key!r}")
            part = np.asarray(obs[key], dtype=np.float32)
            if part.shape[-1:] != (width,):
                raise ValueError(f"{key} must end in {width} values, got shape {part.shape}")
            parts.append(part.reshape(-1, width))
        if len({p.shape[0] for p in parts}) != 1:
            raise ValueError("achieved_goal, desired_goal and observation differ in batch size")
        return np.ascontiguousarray(np.concatenate(parts, axis=1))

    def run(self, obs: Obs) -> tuple[np.ndarray, np.ndarray]:
        """``(action, displacement)``, each of shape ``(batch, 3)``."""
        action, displacement = self.session.run(["action", "displacement"], {"obs": self.inputs(obs)})
        return action, displacement

    def predict(self, obs: Obs) -> np.ndarray:
        """The deterministic action: shape ``(3,)`` for one observation, ``(batch, 3)`` for a batch."""
        action, _ = self.run(obs)
        single = np.asarray(obs["desired_goal"]).ndim == 1
        return action[0] if single else action
