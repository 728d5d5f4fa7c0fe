"""The reachlab wheel's tests (run by `cargo xtask test` and `cargo xtask python`).

    python crates/py/tests/test_python.py TRACE.json ONNX_CASES.json

TRACE.json is written by the Rust env itself (`cargo run -p reachlab-py --example trace`): the
Python env must reproduce it bit for bit. ONNX_CASES.json is written by `train onnx --out DIR
--cases ONNX_CASES.json`: every pretrained actor as ONNX, with seeded inputs and burn's actions,
which onnxruntime must reproduce to 1e-6. Plain asserts: numpy, gymnasium and onnxruntime are the
only dependencies.
"""

from __future__ import annotations

import json
import sys
import time
import warnings
from typing import Any, Callable

import gymnasium
import numpy as np
from gymnasium.utils import env_checker
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import reachlab


def bits(obs: dict[str, np.ndarray]) -> list[int]:
    """observation ‖ achieved ‖ desired as float32 bit patterns (the trace's layout)."""
    flat = np.concatenate([obs["observation"], obs["achieved_goal"], obs["desired_goal"]])
    return flat.astype(np.float32).view(np.uint32).tolist()


def f32_bits(x: float) -> int:
    return int(np.float32(x).view(np.uint32))


def raises(kind: type, needle: str, call: Callable[[], Any]) -> None:
    """`call()` raises `kind` whose message contains `needle`."""
    try:
        call()
    except kind as e:
        assert needle in str(e), f"{kind.__name__} without {needle!r}: {e}"
        return
    raise AssertionError(f"expected {kind.__name__} ({needle!r})")


def check(env: gymnasium.Env) -> bool:
    """gymnasium's `check_env`; False where it stopped at its heuristic that no first step
    truncates, which meets the paper's rule that a command outside the search box ends the
    episode (the IRB 14000 right arm's home lies near its box's edge): the first step is then
    confirmed to be that, and the checks after it run one by one."""
    try:
        check_env(env)
        return True
    except AssertionError as e:
        if "truncates after 1 step" not in str(e):
            raise
    env.action_space.seed(123)
    env.reset(seed=123)
    *_, terminated, truncated, info = env.step(env.action_space.sample())
    assert truncated and not terminated and info["cause"] == "out_of_search_box", info
    env_checker.check_returned_data_not_reused(env)
    assert env.spec is not None
    again = env.spec.make()
    again.close()
    again.close()
    return False


def test_check_env() -> None:
    """gymnasium's checker passes on every robot x env, without a warning."""
    stopped = []
    for robot, envs in reachlab.ROBOTS.items():
        for name in envs:
            env = gymnasium.make(reachlab.env_id(robot, name))
            assert isinstance(env.unwrapped, gymnasium.Env)
            assert isinstance(env.unwrapped, reachlab.ReachEnv)
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                if not check(env.unwrapped):
                    stopped.append(f"{robot} {name}")
                # And through gymnasium.make's own wrappers (its passive checker warns).
                env.reset(seed=0)
                env.step(env.action_space.sample())
            assert not caught, f"{robot} {name}: {[str(w.message) for w in caught]}"
            env.close()
    pairs = sum(len(e) for e in reachlab.ROBOTS.values())
    print(f"  check_env on {pairs} robot x env pairs; first step out of the box: {stopped}")
    direct = reachlab.make("ur3", "e1")
    assert isinstance(direct, gymnasium.Env)
    assert direct.descriptor()["robot"] == "ur3"


def test_bit_equality(traces: list[dict[str, Any]]) -> None:
    """For the same seed and actions, the Python env gives the Rust env's observations, rewards,
    flags and causes bit for bit; compute_reward, scalar and batched, gives the steps' rewards."""
    assert traces, "no traces"
    total = 0
    for t in traces:
        d = t["env"]
        env = reachlab.make(d["robot"], d["env"], **d["options"])
        label = f'{d["robot"]} {d["env"]} {d["options"]}'
        obs, _ = env.reset(seed=t["seed"])
        assert bits(obs) == t["reset"], f"{label}: first reset"
        achieved, desired, infos, rewards = [], [], [], []
        for k, rec in enumerate(t["steps"]):
            action = np.array(rec["action"], dtype=np.uint32).view(np.float32)
            obs, reward, terminated, truncated, info = env.step(action)
            where = f"{label}: step {k}"
            assert bits(obs) == rec["obs"], where
            assert obs in env.observation_space, f"{where}: {obs} outside the declared space"
            assert f32_bits(reward) == rec["reward"], where
            assert (terminated, truncated) == (rec["terminated"], rec["truncated"]), where
            assert info["is_success"] == rec["is_success"] and info["cause"] == rec["cause"], where
            scalar = env.compute_reward(obs["achieved_goal"], obs["desired_goal"], info)
            assert isinstance(scalar, float) and f32_bits(scalar) == rec["reward"], where
            achieved.append(obs["achieved_goal"])
            desired.append(obs["desired_goal"])
            infos.append(info)
            rewards.append(rec["reward"])
            if rec["reset"] is not None:
                obs, _ = env.reset()
                assert bits(obs) == rec["reset"], f"{where}: the reset after it"
        a, g = np.stack(achieved), np.stack(desired)
        # The batch as a list of dicts and as SB3's object array; one goal per row.
        for batch_infos in (infos, np.array(infos, dtype=object)):
            batched = env.compute_reward(a, g, batch_infos)
            assert batched.shape == (len(infos),) and batched.dtype == np.float32
            assert batched.view(np.uint32).tolist() == rewards, f"{label}: batched rewards"
        # Leading batch axes are kept (SB3's buffers are (batch, n_envs, 3)).
        nested = env.compute_reward(a[:, None, :], g[:, None, :], infos)
        assert nested.shape == (len(infos), 1)
        total += len(t["steps"])
    print(f"  bit-equal with Rust: {len(traces)} traces, {total} steps")


def test_vector_env() -> None:
    """The Rust-batched vector env equals gymnasium's SyncVectorEnv over N single envs (next-step
    autoreset), on one thread and two."""
    for robot, name in [("ur3", "e1"), ("abb_irb_120", "e3")]:
        n = 16
        sync = SyncVectorEnv(
            [lambda: reachlab.make(robot, name) for _ in range(n)],
            autoreset_mode=AutoresetMode.NEXT_STEP,
        )
        vecs = [
            reachlab.make_vec(robot, name, n),
            reachlab.make_vec(robot, name, n, threads=2),
            gymnasium.make_vec(reachlab.env_id(robot, name), num_envs=n),
        ]
        for v in vecs:
            assert v.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
            assert v.observation_space == sync.observation_space, robot
            assert v.action_space == sync.action_space
        ref, _ = sync.reset(seed=7)
        for v in vecs:
            obs, info = v.reset(seed=7)
            for key in ref:
                assert np.array_equal(obs[key].view(np.uint32), ref[key].view(np.uint32))
        rng = np.random.default_rng(3)
        ends = 0
        for k in range(250):
            actions = rng.uniform(-1, 1, (n, 3)).astype(np.float32)
            # Steer half the envs to their targets, so episodes also succeed.
            steer = (ref["desired_goal"] - ref["achieved_goal"]) / 0.04
            actions[::2] = np.clip(steer[::2], -1, 1)
            ref, r_ref, te_ref, tr_ref, i_ref = sync.step(actions)
            ends += int((te_ref | tr_ref).sum())
            for v in vecs:
                obs, r, te, tr, info = v.step(actions)
                for key in ref:
                    assert np.array_equal(obs[key].view(np.uint32), ref[key].view(np.uint32)), (
                        f"{robot} {name} step {k} {key}"
                    )
                assert r.dtype == r_ref.dtype and np.array_equal(r, r_ref), f"step {k}"
                assert np.array_equal(te, te_ref) and np.array_equal(tr, tr_ref)
                assert np.array_equal(info["is_success"], i_ref["is_success"])
        assert ends > 0
        sync.close()
    same_step_ends = test_same_step()
    print(
        "  vector env equals SyncVectorEnv x16 (1 and 2 threads, gymnasium.make_vec; NEXT_STEP, "
        f"and SAME_STEP with {same_step_ends} episode ends)"
    )


def test_same_step() -> int:
    """SAME_STEP autoreset equals SyncVectorEnv's: the ending step's reward and flags, the reset's
    observation, and the episode's last observation and info under final_obs / final_info."""
    total = 0
    for robot, name in [("ur3", "e1"), ("abb_irb_120", "e3")]:
        n = 8
        mode = AutoresetMode.SAME_STEP
        sync = SyncVectorEnv([lambda: reachlab.make(robot, name) for _ in range(n)], autoreset_mode=mode)
        vecs = [
            reachlab.make_vec(robot, name, n, autoreset_mode=mode),
            reachlab.make_vec(robot, name, n, threads=2, autoreset_mode="SameStep"),
            gymnasium.make_vec(
                reachlab.env_id(robot, name), num_envs=n, autoreset_mode=mode
            ),
        ]
        for v in vecs:
            assert v.metadata["autoreset_mode"] == mode
        ref, _ = sync.reset(seed=11)
        for v in vecs:
            v.reset(seed=11)
        rng = np.random.default_rng(4)
        for k in range(200):
            actions = rng.uniform(-1, 1, (n, 3)).astype(np.float32)
            steer = (ref["desired_goal"] - ref["achieved_goal"]) / 0.04
            actions[::2] = np.clip(steer[::2], -1, 1)
            ref, r_ref, te_ref, tr_ref, i_ref = sync.step(actions)
            ended = te_ref | tr_ref
            total += int(ended.sum())
            for v in vecs:
                obs, r, te, tr, info = v.step(actions)
                where = f"{robot} {name} step {k}"
                for key in ref:
                    assert np.array_equal(obs[key].view(np.uint32), ref[key].view(np.uint32)), where
                assert np.array_equal(r, r_ref) and np.array_equal(te, te_ref), where
                assert np.array_equal(tr, tr_ref), where
                assert np.array_equal(info["is_success"], i_ref["is_success"]), where
                if not ended.any():
                    assert "final_obs" not in info and "final_obs" not in i_ref, where
                    continue
                assert np.array_equal(info["_final_obs"], i_ref["_final_obs"]), where
                for i in np.flatnonzero(ended):
                    for key in ref:
                        mine, theirs = info["final_obs"][i][key], i_ref["final_obs"][i][key]
                        assert np.array_equal(mine.view(np.uint32), theirs.view(np.uint32)), where
                    for key in ("is_success", "cause"):
                        assert info["final_info"][key][i] == i_ref["final_info"][key][i], where
                    assert np.float32(info["final_info"]["position_error"][i]) == np.float32(
                        i_ref["final_info"]["position_error"][i]
                    ), where
                assert np.array_equal(info["final_info"]["_is_success"], ended), where
        sync.close()
    assert total > 0
    raises(ValueError, "not supported", lambda: reachlab.make_vec("ur3", "e1", 2, autoreset_mode=AutoresetMode.DISABLED))
    return total


def test_bad_input() -> None:
    """Bad input raises Python exceptions with clear messages, never crashes the interpreter."""
    raises(ValueError, "r2d2", lambda: reachlab.make("r2d2", "e1"))
    raises(ValueError, "known: ur3", lambda: reachlab.make("r2d2", "e1"))
    raises(ValueError, "e9", lambda: reachlab.make("ur3", "e9"))
    raises(ValueError, "colour", lambda: reachlab.make("ur3", "e1", colour=1))
    raises(ValueError, "action_step_factor", lambda: reachlab.make("ur3", "e1", action_step_factor=0))
    raises(ValueError, "render_mode", lambda: reachlab.ReachEnv("ur3", "e1", render_mode="rgb_array"))
    raises(gymnasium.error.NameNotFound, "R2d2", lambda: gymnasium.make("reachlab/R2d2-E1-v0"))
    env = reachlab.make("ur3", "e2")
    raises(gymnasium.error.ResetNeeded, "reset", lambda: env.step(np.zeros(3, np.float32)))
    raises(ValueError, "2**64", lambda: env.reset(seed=-1))
    raises(TypeError, "seed", lambda: env.reset(seed="1"))
    obs, _ = env.reset(seed=1)
    raises(ValueError, "shape (3,)", lambda: env.step(np.zeros(2, np.float32)))
    raises(ValueError, "shape (3,)", lambda: env.step(np.zeros((1, 3), np.float32)))
    raises(ValueError, "shape (3,)", lambda: env.step(0.5))
    raises(TypeError, "dtype <U1", lambda: env.step(np.array(["a", "b", "c"])))
    raises(TypeError, "complex", lambda: env.step(np.array([1j, 0, 0])))
    raises(TypeError, "object", lambda: env.step(np.array([None, 0, 0], dtype=object)))
    raises(ValueError, "NaN is not finite", lambda: env.step([np.nan, 0.0, 0.0]))
    raises(ValueError, "inf is not finite", lambda: env.step(np.array([0, np.inf, 0])))
    # A refused action leaves the episode as it was: the next step is the first.
    fresh = reachlab.make("ur3", "e2")
    fresh.reset(seed=1)
    a = np.array([0.3, -0.2, 0.1], np.float32)
    assert bits(env.step(a)[0]) == bits(fresh.step(a)[0])
    # Integer and float64 actions are taken as float32.
    env.reset(seed=2)
    env.step(np.array([0, 0, 0]))
    env.step(np.array([0.01, 0.02, 0.03], dtype=np.float64))
    # After the episode ends, step refuses until reset.
    while True:
        *_, terminated, truncated, _ = env.step(np.ones(3, np.float32))
        if terminated or truncated:
            break
    raises(RuntimeError, "call reset", lambda: env.step(np.zeros(3, np.float32)))
    g = np.zeros((4, 3), np.float32)
    raises(ValueError, "equal shapes", lambda: env.compute_reward(g, g[:3], None))
    raises(ValueError, "equal shapes", lambda: env.compute_reward(g[:, :2], g[:, :2], None))
    raises(ValueError, "infos", lambda: env.compute_reward(g, g, [{"cause": None}] * 3))
    raises(ValueError, "meteor", lambda: env.compute_reward(g[0], g[0], {"cause": "meteor"}))
    e3 = reachlab.make("ur3", "e3")
    e3.reset(seed=0)
    raises(ValueError, "copy_info_dict", lambda: e3.compute_reward(g, g, [{}] * 4))
    assert e3.compute_reward(g, g, None).shape == (4,)
    vec = reachlab.make_vec("ur3", "e1", 4)
    raises(RuntimeError, "reset", lambda: vec.step(np.zeros((4, 3), np.float32)))
    vec.reset(seed=0)
    raises(ValueError, "shape (4, 3)", lambda: vec.step(np.zeros((3, 3), np.float32)))
    bad = np.zeros((4, 3), np.float32)
    bad[3, 1] = np.nan
    raises(ValueError, "environment 3", lambda: vec.step(bad))
    raises(ValueError, "4 seeds", lambda: vec.reset(seed=[1, 2]))
    raises(ValueError, "at least one", lambda: reachlab.make_vec("ur3", "e1", 0))
    vec.step(np.zeros((4, 3), np.float32))
    print("  bad input: Python exceptions with clear messages")


def test_onnx(cases: list[dict[str, Any]]) -> None:
    """Every pretrained actor's ONNX export, run by onnxruntime, gives burn's actions to 1e-6
    (and the displacement in metres); OnnxPolicy rebuilds each E1 TD3 actor's env from the file
    alone and reaches >= 95 % of 20 seeded targets with it; files that are not reachlab actors
    and malformed observations are refused with clear errors."""
    import onnxruntime

    from reachlab.onnx import OnnxPolicy

    assert cases, "no ONNX cases"
    worst = 0.0
    for c in cases:
        session = onnxruntime.InferenceSession(c["onnx"], providers=["CPUExecutionProvider"])
        x = np.asarray(c["inputs"], dtype=np.float32).reshape(-1, c["input_dim"])
        action, displacement = session.run(["action", "displacement"], {"obs": x})
        burn = np.asarray(c["action"], dtype=np.float32).reshape(action.shape)
        err = float(np.abs(action - burn).max())
        assert err <= 1e-6, f"{c['onnx']}: onnxruntime differs from burn by {err:e}"
        scale = np.float32(c["action_step_factor"])
        d_err = float(np.abs(displacement - burn * scale).max())
        assert d_err <= 1e-6 * scale, f"{c['onnx']}: displacement off by {d_err:e} m"
        worst = max(worst, err)
    reached = {}
    for c in cases:
        path = c["onnx"].replace("\\", "/")
        if "/e1/td3/" not in path:
            continue
        policy = OnnxPolicy(c["onnx"])
        assert len(policy.input_columns) == c["input_dim"]
        env = policy.make_env()
        successes = 0
        for episode in range(20):
            obs, _ = env.reset(seed=7 + episode)
            while True:
                obs, _, terminated, truncated, info = env.step(policy.predict(obs))
                if terminated or truncated:
                    successes += bool(info.get("is_success"))
                    break
        reached[policy.policy["env"]["robot"]] = successes / 20
    assert len(reached) == 6, reached
    assert all(r >= 0.95 for r in reached.values()), reached
    # Batches and single observations; bad observations and foreign files are refused.
    policy = OnnxPolicy(next(c["onnx"] for c in cases if "/ur3/e1/td3/" in c["onnx"]))
    obs, _ = policy.make_env().reset(seed=1)
    batch = {k: np.stack([v, v]) for k, v in obs.items()}
    assert policy.predict(obs).shape == (3,)
    assert np.array_equal(policy.predict(batch)[1], policy.predict(obs))
    raises(ValueError, "desired_goal must end in 3", lambda: policy.predict({**obs, "desired_goal": np.zeros(2)}))
    raises(KeyError, "observation", lambda: policy.predict({"achieved_goal": obs["achieved_goal"]}))
    raises(ValueError, "batch size", lambda: policy.predict({**obs, "achieved_goal": np.zeros((2, 3))}))
    with open(policy.path, "rb") as f:
        model = f.read()
    import os
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        foreign = os.path.join(tmp, "foreign.onnx")
        with open(foreign, "wb") as f:
            f.write(without_field(model, 14))  # ModelProto.metadata_props
        raises(ValueError, "not a reachlab actor", lambda: OnnxPolicy(foreign))
    print(f"onnx: {len(cases)} actors within {worst:.1e} of burn; E1 TD3 from the file alone: {reached}")


def varint(data: bytes, i: int) -> tuple[int, int]:
    """The protobuf varint at ``data[i:]`` and the index after it."""
    value, shift = 0, 0
    while True:
        b = data[i]
        value |= (b & 0x7F) << shift
        i, shift = i + 1, shift + 7
        if b < 0x80:
            return value, i


def without_field(message: bytes, number: int) -> bytes:
    """A protobuf message with every top-level field ``number`` removed (wire format only)."""
    out, i = bytearray(), 0
    while i < len(message):
        start = i
        key, i = varint(message, i)
        wire = key & 7
        if wire == 0:
            _, i = varint(message, i)
        elif wire == 1:
            i += 8
        elif wire == 2:
            length, i = varint(message, i)
            i += length
        elif wire == 5:
            i += 4
        else:
            raise ValueError(f"wire type {wire}")
        if key >> 3 != number:
            out += message[start:i]
    return bytes(out)


def main() -> None:
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        traces = json.load(f)
    with open(sys.argv[2]) as f:
        onnx_cases = json.load(f)
    start = time.perf_counter()
    test_bad_input()
    test_check_env()
    test_bit_equality(traces)
    test_vector_env()
    test_onnx(onnx_cases)
    print(f"python tests passed ({time.perf_counter() - start:.1f} s)")


if __name__ == "__main__":
    main()
