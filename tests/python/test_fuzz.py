"""Property-based fuzzing of the Python API with hypothesis: constructor keywords, actions
of every dtype and shape, reset options and call orders. Invariants: no crash of the
interpreter, only documented exceptions (``colavgym.ColavError`` and its subclasses, which
are also ``ValueError``; ``TypeError`` for an unknown keyword or a wrong type), and every
observation and reward that reaches the caller finite.

``make test`` runs the default profile (a few dozen examples per test); ``make fuzz``
runs the ``fuzz`` profile (``HYPOTHESIS_PROFILE=fuzz``), thousands. Every input that ever
failed is pinned with ``@example`` so it is replayed first, always.
"""

from __future__ import annotations

import os
import warnings

import colavgym
import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

# The default profile (``make test``) is derandomized: the same examples every run, so it
# cannot fail by chance; ``fuzz`` draws new ones.
settings.register_profile(
    "default",
    max_examples=25,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "fuzz",
    max_examples=int(os.environ.get("FUZZ_CASES", "2000")),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))

#: What a bad input may raise: the project's errors (ValueError subclasses) or TypeError.
DOCUMENTED = (colavgym.ColavError, ValueError, TypeError)

#: The env classes themselves: ``gym.make`` has its own handling of some keywords
#: (``render_mode``) that is not colavgym's to test.
CLASSES = [colavgym.FormationEnv, colavgym.SingleUSVEnv]

scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12),
)

#: Constructor keywords: real names with random values, and random names.
keywords = st.dictionaries(
    st.one_of(
        st.sampled_from(
            [
                "action_level",
                "suite",
                "observed_obstacles",
                "dt",
                "decision_interval",
                "max_course_offset",
                "reward",
                "num_vessels",
                "render_mode",
            ]
        ),
        st.text(min_size=1, max_size=10),
    ),
    st.one_of(scalars, st.dictionaries(st.text(max_size=8), scalars, max_size=3)),
    max_size=3,
)


def _finite(obs, reward) -> None:
    assert np.all(np.isfinite(obs)), obs
    assert np.all(np.isfinite(reward)), reward


@pytest.mark.parametrize("cls", CLASSES)
@given(kwargs=keywords)
@example(kwargs={"dt": 1e300})
@example(kwargs={"decision_interval": float("nan")})
@example(kwargs={"render_mode": False})
def test_any_constructor_keywords_give_an_env_or_a_documented_error(cls, kwargs):
    try:
        env = cls(**kwargs)
    except DOCUMENTED:
        return
    try:
        obs, _ = env.reset(seed=0)
        _finite(obs, 0.0)
        for _ in range(3):
            obs, reward, *_ = env.step(env.action_space.sample())
            _finite(obs, reward)
    except DOCUMENTED:
        pass
    finally:
        env.close()


dtypes = st.sampled_from(
    [np.float16, np.float32, np.float64, np.int8, np.int64, np.uint8, np.bool_, object]
)


@given(
    dtype=dtypes,
    shape=st.lists(st.integers(min_value=0, max_value=5), max_size=3),
    fill=st.floats(allow_nan=True, allow_infinity=True, width=32),
)
@example(dtype=np.float32, shape=[2], fill=float("nan"))
@example(dtype=np.float16, shape=[], fill=65520.0)
def test_any_action_steps_or_is_refused(dtype, shape, fill):
    env = gym.make("colavgym/Formation-v0")
    env.reset(seed=1)
    # Building the input is not what is tested: casts that overflow give ±inf, as they may
    # in a user's hands.
    with np.errstate(all="ignore"):
        try:
            action = np.full(shape, fill).astype(dtype)
        except (ValueError, TypeError, OverflowError):
            action = np.zeros(shape, dtype=dtype)
    try:
        obs, reward, *_ = env.step(action)
        _finite(obs, reward)
    except DOCUMENTED:
        pass
    # A refused action loses nothing: the env still steps.
    obs, reward, *_ = env.step(np.zeros(env.action_space.shape, np.float32))
    _finite(obs, reward)
    env.close()


@given(
    options=st.one_of(
        st.none(), st.dictionaries(st.text(max_size=8), scalars, max_size=3)
    )
)
def test_reset_options_never_crash(options):
    """The single env uses no reset option: any dict of them is ignored (with a warning
    per key), so the reset is that of no options."""
    env = gym.make("colavgym/Formation-v0")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        obs, _ = env.reset(seed=2, options=options)
    assert len(caught) == (1 if options else 0)
    _finite(obs, 0.0)
    np.testing.assert_array_equal(obs, env.reset(seed=2)[0])
    env.close()


@given(
    calls=st.lists(
        st.sampled_from(["reset", "step", "reference", "step_nan"]),
        min_size=1,
        max_size=12,
    ),
    num_envs=st.integers(min_value=1, max_value=4),
)
def test_vector_env_call_orders(calls, num_envs):
    envs = gym.make_vec("colavgym/Formation-v0", num_envs=num_envs, num_threads=1)
    envs.reset(seed=3)
    for c in calls:
        try:
            if c == "reset":
                obs, _ = envs.reset()
                _finite(obs, 0.0)
            elif c == "step":
                obs, rew, *_ = envs.step(envs.action_space.sample())
                _finite(obs, rew)
            elif c == "reference":
                obs, rew, *_ = envs.step(envs.unwrapped.reference_action())
                _finite(obs, rew)
            else:
                a = envs.action_space.sample()
                a[0, 0] = np.nan
                envs.step(a)
        except DOCUMENTED:
            pass
    envs.close()
