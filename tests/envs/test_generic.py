"""The reliability contract of ``shared/spec/envs.md``, run over *every* registered env.

Env ids are read from Gymnasium's registry after ``import snn_bench``, so an env is covered
the moment it is registered.
"""

from __future__ import annotations

import copy
import os
import pickle
import re
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from hypothesis import HealthCheck, find, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import snn_bench

ENV_IDS = sorted(i for i in gym.registry if i.startswith(f"{snn_bench.NAMESPACE}/"))
ROLLOUT_STEPS = 60

# Gymnasium's own v5 locomotion spaces are unbounded; our wrapper keeps them unchanged, so the
# checkers' "infinite bound" warnings are about Gymnasium's spaces, not ours. The wrapper
# warning is expected when the env under check is a wrapper (not ``env.unwrapped``).
_INHERITED_SPACE_WARNINGS = ("infinity", "is different from the unwrapped version")


def _own_env(env: gym.Env) -> gym.Env:
    """The outermost layer that is ours (skipping Gymnasium's registration wrappers)."""
    layer = env
    while not type(layer).__module__.startswith("snn_bench."):
        if not hasattr(layer, "env"):
            raise AssertionError(f"{env} has no snn_bench layer")
        layer = layer.env
    return layer


def _inherits_gymnasium_spaces(env: gym.Env) -> bool:
    return not type(env.unwrapped).__module__.startswith("snn_bench.")


def _assert_equal(a, b, path="info"):
    """Exact (bitwise for floats) recursive equality of observations and info dicts."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), f"{path}: keys differ"
        for key in a:
            _assert_equal(a[key], b[key], f"{path}[{key!r}]")
    elif isinstance(a, list | tuple):
        assert len(a) == len(b), f"{path}: lengths differ"
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _assert_equal(x, y, f"{path}[{i}]")
    elif isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        np.testing.assert_array_equal(a, b, err_msg=path, strict=True)
    elif isinstance(a, float) and np.isnan(a):
        assert isinstance(b, float) and np.isnan(b), path
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


def _rollout(env: gym.Env, seed: int, steps: int):
    """Reset with ``seed`` and step with seeded random actions, resetting when an episode ends."""
    rng = np.random.default_rng(seed)
    obs, info = env.reset(seed=seed)
    record = [(obs, info)]
    for _ in range(steps):
        step = env.step(rng.uniform(-1.0, 1.0, env.action_space.shape).astype(np.float32))
        record.append(step)
        if step[2] or step[3]:
            record.append(env.reset())
    return record


@pytest.fixture(params=ENV_IDS)
def env_id(request) -> str:
    return request.param


def test_some_envs_are_registered():
    assert ENV_IDS, "no SnnBench/* env is registered"


def test_checkers_pass_without_space_warnings(env_id):
    env = gym.make(env_id)
    own = _own_env(env)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gym_check_env(own, skip_render_check=True)
        sb3_check_env(own, warn=True)
    messages = [str(w.message) for w in caught if issubclass(w.category, UserWarning)]
    if _inherits_gymnasium_spaces(env):
        messages = [m for m in messages if not any(s in m for s in _INHERITED_SPACE_WARNINGS)]
    assert not messages, messages
    env.close()


def test_spaces_follow_the_suite_conventions(env_id):
    env = gym.make(env_id)
    assert isinstance(env.observation_space, gym.spaces.Box)
    assert env.observation_space.dtype == np.float32
    assert isinstance(env.action_space, gym.spaces.Box)
    assert env.action_space.dtype == np.float32
    np.testing.assert_array_equal(env.action_space.low, -1.0)
    np.testing.assert_array_equal(env.action_space.high, 1.0)
    env.close()


def test_seeded_rollouts_are_identical(env_id):
    first = _rollout(gym.make(env_id), seed=7, steps=ROLLOUT_STEPS)
    second = _rollout(gym.make(env_id), seed=7, steps=ROLLOUT_STEPS)
    _assert_equal(first, second, "rollout")


def test_pickle_round_trip(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    env.step(env.action_space.sample())
    copy = pickle.loads(pickle.dumps(env))
    _assert_equal(_rollout(env, seed=11, steps=15), _rollout(copy, seed=11, steps=15), "rollout")


def test_async_vector_env(env_id):
    envs = gym.vector.AsyncVectorEnv([lambda: gym.make(env_id)] * 2)
    try:
        obs, _ = envs.reset(seed=[1, 2])
        assert obs.shape == (2, *envs.single_observation_space.shape)
        for _ in range(5):
            obs, reward, terminated, truncated, _ = envs.step(envs.action_space.sample())
            assert obs.shape == (2, *envs.single_observation_space.shape)
            assert reward.shape == (2,)
            assert np.all(np.isfinite(obs)) and np.all(np.isfinite(reward))
    finally:
        envs.close()


_NO_GL = re.compile(r"\b(gl|egl|opengl|glfw|osmesa|gladloadgl|display)\b", re.IGNORECASE)


def _render_cases():
    for env_id in ENV_IDS:
        for mode in _declared_modes(env_id):
            yield env_id, mode


def _declared_modes(env_id: str) -> list[str]:
    env = gym.make(env_id)
    modes = list(env.metadata.get("render_modes", []))
    env.close()
    return modes


@pytest.mark.parametrize(("env_id", "mode"), list(_render_cases()))
def test_render_modes(env_id, mode):
    if mode == "human" and not os.environ.get("DISPLAY"):
        pytest.skip("human rendering needs a display")
    env = gym.make(env_id, render_mode=mode)
    env.reset(seed=0)
    env.step(env.action_space.sample())
    try:
        frame = env.render()
    except Exception as exc:  # a missing GL backend shows up as many exception types
        if _NO_GL.search(str(exc)):
            pytest.skip(f"no GL backend for rendering: {exc}")
        raise
    finally:
        env.close()
    if mode == "human":
        return
    images = frame if mode == "rgbd_tuple" else (frame,)
    for image in images:
        assert isinstance(image, np.ndarray) and image.ndim in (2, 3) and image.size > 0
        assert np.all(np.isfinite(image))
        assert float(np.std(image)) > 0.0, "rendered a constant image"
    if mode == "rgb_array":
        assert frame.dtype == np.uint8 and frame.shape[-1] == 3


_PROBLEMS = {
    "nan": "non-finite",
    "inf": "non-finite",
    "too_long": "shape",
    "too_short": "shape",
    "extra_axis": "shape",
    "scalar": "shape",
    "bool": "dtype",
    "complex": "dtype",
    "text": "dtype",
    "numeric_text": "dtype",
    "none": "dtype",
    "ragged": "numeric",
}
"""Each kind of bad action and the word its ``ValueError`` message must contain."""


def _bad_action(kind: str, valid: np.ndarray, draw) -> object:
    """A bad action of ``kind`` built around the valid action ``valid`` (1-D, float32);
    ``draw`` draws from a Hypothesis strategy (where the bad kind has free choices)."""
    n = valid.size
    if kind in ("nan", "inf"):
        bad = valid.astype(draw(st.sampled_from([np.float32, np.float64])))
        where = draw(st.lists(st.integers(0, n - 1), min_size=1, max_size=n, unique=True))
        signs = np.array([1.0, -1.0])[draw(st.lists(st.integers(0, 1), min_size=len(where)))]
        bad[where] = np.nan if kind == "nan" else np.inf * signs[: len(where)]
        return bad
    if kind == "too_long":
        return np.concatenate([valid, np.zeros(draw(st.integers(1, 3)), dtype=valid.dtype)])
    if kind == "too_short":
        return valid[: draw(st.integers(0, n - 1))]
    if kind == "extra_axis":
        return valid[None] if draw(st.booleans()) else valid[:, None]
    if kind == "scalar":
        return valid[0] if draw(st.booleans()) else float(valid[0])
    if kind == "bool":
        return valid > 0
    if kind == "complex":
        return valid + 1j * draw(st.floats(-1.0, 1.0, width=32))
    if kind == "text":
        return np.array(draw(st.lists(st.text(max_size=5), min_size=n, max_size=n)))
    if kind == "numeric_text":
        return valid.astype(str)
    if kind == "none":
        return None
    return [*valid[:-1].tolist(), [float(valid[-1])] * 2]  # ragged


def _simplest(strategy: st.SearchStrategy):
    """The simplest value of ``strategy`` (what Hypothesis shrinks towards)."""
    return find(strategy, lambda _: True)


@pytest.mark.parametrize("kind", sorted(_PROBLEMS))
def test_bad_actions_raise_a_clear_value_error(env_id, kind):
    """Every kind of bad action, with its simplest choices, raises a ``ValueError`` whose
    message starts with the env id and names the problem."""
    env = gym.make(env_id)
    env.reset(seed=0)
    valid = np.full(env.action_space.shape, 0.5, dtype=np.float32)
    bad = _bad_action(kind, valid, _simplest)
    with pytest.raises(ValueError, match=rf"^{re.escape(env_id)}: .*{_PROBLEMS[kind]}"):
        env.step(bad)
    env.close()


def test_integer_and_list_actions_are_accepted(env_id):
    """Real numbers in any integer or float dtype, or a plain list, are valid actions."""
    env = gym.make(env_id)
    env.reset(seed=0)
    n = env.action_space.shape[0]
    for action in (np.zeros(n, dtype=np.int64), np.ones(n, dtype=np.uint8), [0.25] * n):
        assert np.all(np.isfinite(env.step(action)[0]))
    env.close()


def test_out_of_range_actions_are_clipped_and_counted(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    action = np.full(env.action_space.shape, 5.0, dtype=np.float32)
    _, _, _, _, info = env.step(action)
    assert info["clipped_actions"] == action.size
    env.close()


FUZZ_EXAMPLES = 200
FUZZ_STEPS = 50
_FUZZ_PAIRS: dict[str, tuple[gym.Env, gym.Env]] = {}


def _valid_actions(shape: tuple[int, ...]) -> st.SearchStrategy:
    """Valid actions: float32 arrays (mostly in range, some far out, which get clipped),
    float64 arrays and plain lists of floats, and small integer arrays."""
    in_range = st.floats(-1.0, 1.0, width=32)
    anywhere = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False, width=32)
    floats = arrays(np.float32, shape, elements=st.one_of(in_range, anywhere))
    return st.one_of(
        floats,
        floats.map(lambda a: a.astype(np.float64)),
        floats.map(lambda a: a.tolist()),
        arrays(np.int64, shape, elements=st.integers(-2, 2)),
    )


@settings(
    max_examples=FUZZ_EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(data=st.data())
def test_fuzzed_bad_actions_are_rejected_and_leave_no_trace(env_id, data):
    """Hypothesis interleaves valid actions with bad ones of every kind in ``_PROBLEMS`` (NaN
    and +-inf at any elements, wrong shapes, wrong dtypes, text, None, ragged lists). Each bad
    action raises a ``ValueError`` naming the env and the problem, and the fuzzed env's
    trajectory (observations, rewards, flags, infos, resets) equals, bit for bit, that of a
    clean twin env fed only the valid actions; every valid step's reward is finite and its
    observation in the space (or the step flagged ``sim_unstable``).

    Per env and CI run: ``FUZZ_EXAMPLES`` x ``FUZZ_STEPS`` = 10,000 valid actions, with a bad
    one before about every second of them (about 5,000 bad actions). Measured for all 13 envs
    together: 3 minutes of CPU time (7.4 minutes wall on the shared 2-core machine under the
    load of other jobs), which the 30-minute CI budget allows.
    """
    if env_id not in _FUZZ_PAIRS:
        _FUZZ_PAIRS[env_id] = (gym.make(env_id), gym.make(env_id))
    fuzzed, twin = _FUZZ_PAIRS[env_id]
    try:
        _fuzz_episode(env_id, fuzzed, twin, data)
    except BaseException:
        del _FUZZ_PAIRS[env_id]  # the pair may have diverged: the next example gets a new one
        raise


def _fuzz_episode(env_id: str, fuzzed: gym.Env, twin: gym.Env, data) -> None:
    seed = data.draw(st.integers(0, 2**31 - 1), label="seed")
    _assert_equal(fuzzed.reset(seed=seed), twin.reset(seed=seed), "reset")
    shape = fuzzed.action_space.shape
    valid_actions = _valid_actions(shape)
    for t in range(FUZZ_STEPS):
        action = data.draw(valid_actions, label=f"action {t}")
        if data.draw(st.booleans(), label=f"bad before {t}"):
            kind = data.draw(st.sampled_from(sorted(_PROBLEMS)), label=f"kind {t}")
            base = np.asarray(action, dtype=np.float32).reshape(shape)
            bad = _bad_action(kind, base, data.draw)
            with pytest.raises(ValueError, match=rf"^{re.escape(env_id)}: .*{_PROBLEMS[kind]}"):
                fuzzed.step(bad)
        step = fuzzed.step(action)
        _assert_equal(step, twin.step(copy.deepcopy(action)), f"step {t}")
        obs, reward, terminated, truncated, info = step
        assert fuzzed.observation_space.contains(obs) or info.get("sim_unstable")
        assert np.isfinite(reward)
        if terminated or truncated:
            _assert_equal(fuzzed.reset(), twin.reset(), f"reset after step {t}")
