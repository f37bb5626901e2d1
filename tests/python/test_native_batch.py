"""The native batches under hostile arguments (issue 26): out of memory is a MemoryError
naming the bytes, never an abort; ``close()`` releases the native envs and buffers;
integers of 2**70 are errors naming the argument, not OverflowError; and the
multi-agent batch refuses what the single-agent batch refuses."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import colavgym
import gymnasium as gym
import numpy as np
import pytest
from colavgym import _native
from colavgym.multiagent import NativeMultiAgentVecEnv, parallel_env


def _lines_of_a_survivor(code: str) -> list[str]:
    """The stdout lines of ``code`` run in a fresh interpreter, which must exit 0 with
    ``alive`` as its last line (no abort on the way)."""
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=300
    )
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines and lines[-1] == "alive", out.stdout
    return lines


def test_a_batch_too_large_for_memory_is_a_memory_error_not_an_abort():
    # Under a 3 GB address-space limit the 2**20 episode slots (about 8 GB) cannot be
    # reserved: the constructor says so and the interpreter lives on.
    code = textwrap.dedent(
        """
        import resource
        resource.setrlimit(resource.RLIMIT_AS, (3_000_000_000, 3_000_000_000))
        import gymnasium as gym, colavgym, colavgym.multiagent
        for make in (
            lambda: gym.make_vec("colavgym/Formation-v0", num_envs=2**20),
            lambda: colavgym.multiagent.NativeMultiAgentVecEnv(2**20),
        ):
            try:
                make()
            except MemoryError as e:
                print("MemoryError:", e)
            else:
                print("no error")
        print("alive")
        """
    )
    lines = _lines_of_a_survivor(code)
    errors = [line for line in lines if line.startswith("MemoryError:")]
    assert len(errors) == 2, lines
    for line in errors:
        assert "cannot allocate" in line and "bytes" in line and "1048576 envs" in line


def test_per_env_heap_too_large_for_memory_is_a_memory_error_not_an_abort():
    # Each env's own small allocations (route, scenario buffer, policy trajectory) are
    # probed for at once after the slots and buffers: raising the address-space limit
    # by what each refusal names walks through the slots, the buffers and then the
    # probe, which refuses by name — nowhere an abort.
    code = textwrap.dedent(
        """
        import re, resource
        from colavgym import _native
        _native.NativeVecEnv(2, num_threads=1).close()

        def vm_size():
            with open("/proc/self/status") as f:
                line = next(l for l in f if l.startswith("VmSize:"))
            return int(line.split()[1]) * 1024

        hard = resource.getrlimit(resource.RLIMIT_AS)[1]
        need = {"slack": 8 << 20}
        for _ in range(60):
            resource.setrlimit(resource.RLIMIT_AS, (vm_size() + sum(need.values()), hard))
            try:
                _native.NativeVecEnv(2**17, num_threads=1).close()
                print("built")
                break
            except MemoryError as e:
                m = re.search(r"cannot allocate (\\d+) bytes for the (.+?) of", str(e))
                print("MemoryError:", m.group(2))
                if m.group(2).startswith("routes"):
                    break
                need["slack"] += (1 << 20) if m.group(2) in need else 0
                need[m.group(2)] = int(m.group(1))
            except Exception as e:  # the pool's thread stack did not fit
                print(type(e).__name__)
                need["slack"] += 1 << 20
            finally:
                resource.setrlimit(resource.RLIMIT_AS, (hard, hard))
        print("alive")
        """
    )
    lines = _lines_of_a_survivor(code)
    assert "MemoryError: episode slots" in lines, lines
    routes = "MemoryError: routes, scenario buffers and policy trajectories"
    assert routes in lines, lines


@pytest.mark.parametrize("kind", ["single", "vector", "multi", "parallel"])
def test_close_releases_the_native_batch(kind):
    env = {
        "single": lambda: gym.make("colavgym/Formation-v0").unwrapped,
        "vector": lambda: gym.make_vec("colavgym/Formation-v0", num_envs=3),
        "multi": lambda: NativeMultiAgentVecEnv(3),
        "parallel": lambda: parallel_env(),
    }[kind]()
    native = env._native if kind != "vector" else env.unwrapped._native
    assert not native.closed
    env.close()
    assert native.closed
    # The native batch itself refuses every call, saying it is closed.
    for call in (
        lambda: native.num_envs,
        lambda: native.reset(seed=1),
        native.get_state,
        native.reference_actions,
    ):
        with pytest.raises(colavgym.ColavError, match="the env is closed"):
            call()
    assert "closed" in repr(native)
    env.close()  # twice is fine


@pytest.mark.parametrize("value", [2**70, -(2**70)])
def test_huge_integers_are_errors_naming_the_argument(value):
    for make, name in [
        (lambda: gym.make_vec("colavgym/Formation-v0", num_envs=value), "num_envs"),
        (
            lambda: gym.make_vec(
                "colavgym/Formation-v0", num_envs=2, num_threads=value
            ),
            "num_threads",
        ),
        (lambda: NativeMultiAgentVecEnv(value), "num_envs"),
        (lambda: NativeMultiAgentVecEnv(2, num_threads=value), "num_threads"),
        (lambda: _native.NativeVecEnv(value), "num_envs"),
    ]:
        with pytest.raises((ValueError, TypeError), match=name):
            make()
    envs = gym.make_vec("colavgym/Formation-v0", num_envs=2)
    native = envs.unwrapped._native
    for call, name in [
        (lambda: envs.reset(seed=value), "seed"),
        (lambda: native.reset(seed=value), "seed"),
        (lambda: native.reset(seeds=[0, value]), r"seeds\[1\]"),
        (lambda: native.episode_state(value), "index"),
        (lambda: envs.unwrapped.episode_state(value), "index"),
    ]:
        with pytest.raises((ValueError, TypeError), match=name):
            call()


def test_the_multi_agent_batch_refuses_a_bool_count_and_an_empty_mask_as_the_vector_env():
    for make in (
        lambda n: gym.make_vec("colavgym/Formation-v0", num_envs=n),
        NativeMultiAgentVecEnv,
    ):
        with pytest.raises(colavgym.InvalidInputError, match="num_envs = True"):
            make(True)
    envs = gym.make_vec("colavgym/Formation-v0", num_envs=3)
    with pytest.raises(colavgym.InvalidInputError, match="selects no env"):
        envs.reset(options={"reset_mask": np.zeros(3, bool)})
    multi = NativeMultiAgentVecEnv(3)
    multi.reset(seed=1)
    before = multi.get_state()
    with pytest.raises(colavgym.InvalidInputError, match="mask selects no env"):
        multi.reset(mask=np.zeros(3, bool))
    with pytest.raises(colavgym.InvalidInputError, match="mask has shape"):
        multi.reset(mask=np.ones(2, bool))
    assert multi.get_state() == before
