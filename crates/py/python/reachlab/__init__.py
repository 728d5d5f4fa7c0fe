"""reachlab's reach environments (Parák et al. 2024: E1, E2, and reachlab's E3) for gymnasium.

The environments are stepped in Rust (the same code as reachlab's trainer and web page, bit for
bit); this package is a thin gymnasium layer over it::

    import gymnasium, reachlab
    env = gymnasium.make("reachlab/Ur3-E1-v0")   # or reachlab.make("ur3", "e1")

Every built-in robot x environment is registered as ``reachlab/<Robot>-<Env>-v0`` (see
:data:`ROBOTS` and :func:`env_id`), with a vector entry point:
``gymnasium.make_vec("reachlab/Ur3-E1-v0", num_envs=16)`` steps 16 envs in Rust per call.
"""

from __future__ import annotations

import gymnasium

from reachlab._core import __version__, builtin_envs
from reachlab.env import ReachEnv, make
from reachlab.vector import ReachVectorEnv, make_vec

#: The built-in robots and each one's environments, e.g. ``ROBOTS["ur3"] == ("e1", "e2", "e3")``.
ROBOTS: dict[str, tuple[str, ...]] = {robot: tuple(envs) for robot, envs in builtin_envs()}


def env_id(robot: str, env: str) -> str:
    """The gymnasium id of ``robot``'s environment ``env``: ``env_id("ur3", "e1") == "reachlab/Ur3-E1-v0"``."""
    camel = "".join(part.capitalize() for part in robot.split("_"))
    return f"reachlab/{camel}-{env.upper()}-v0"


def _register() -> None:
    for robot, envs in ROBOTS.items():
        for env in envs:
            name = env_id(robot, env)
            if name not in gymnasium.registry:
                gymnasium.register(
                    id=name,
                    entry_point="reachlab.env:ReachEnv",
                    vector_entry_point="reachlab.vector:ReachVectorEnv",
                    kwargs={"robot": robot, "env": env},
                )


_register()

__all__ = ["ROBOTS", "ReachEnv", "ReachVectorEnv", "__version__", "env_id", "make", "make_vec"]
