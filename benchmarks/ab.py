"""A/B of two builds of the throughput binary on this (shared) host: runs them in turns,
each for one short cell, and compares agent steps per CPU-second, which host load
disturbs far less than steps per wall second.

    python3 benchmarks/ab.py OTHER_BINARY [THIS_BINARY] [--rounds R] [--envs N]
        [--threads T] [--seconds S] [--sampler]

THIS_BINARY defaults to ``target/release/throughput`` (``cargo build --release -p
colav-vec-env --bin throughput``); OTHER_BINARY is another build of it (e.g. main's,
copied aside before a change). Each round runs both with ``--envs N --threads T
--seconds S --multiagent-envs 1`` (the multi-agent table kept minimal) and reads the
single-agent rows of their tables: agent steps/s and CPUs busy, plain and with the
reference policy. Prints every round and the median ratio THIS/OTHER per CPU-second
(> 1: this build is faster). Any build whose table has these columns can be compared,
older ones included.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys


def cell(binary: str, args: argparse.Namespace) -> tuple[float, float]:
    """(plain, + reference) agent steps per CPU-second of one run of ``binary``."""
    cmd = [binary, "--envs", str(args.envs), "--threads", str(args.threads)]
    cmd += ["--seconds", str(args.seconds), "--multiagent-envs", "1"]
    if args.sampler:
        cmd.append("--sampler")
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    for line in out.splitlines():
        cols = [c.strip().replace(" ", "") for c in line.strip().strip("|").split("|")]
        # | num_envs | threads | agent steps/s | physics steps/s | CPUs busy | + reference:
        # agent steps/s | + reference: physics steps/s | CPUs busy | bytes/env |
        if len(cols) == 9 and cols[:2] == [str(args.envs), str(args.threads)]:
            plain, plain_cpus = float(cols[2]), float(cols[4])
            ref, ref_cpus = float(cols[5]), float(cols[7])
            return plain / plain_cpus, ref / ref_cpus
    raise SystemExit(
        f"ab: no row for {args.envs} envs, {args.threads} threads in:\n{out}"
    )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("other")
    p.add_argument("this", nargs="?", default="target/release/throughput")
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--envs", type=int, default=4096)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--seconds", type=float, default=1.5)
    p.add_argument("--sampler", action="store_true")
    args = p.parse_args()
    if (
        args.rounds < 1
        or args.envs < 1
        or args.threads < 1
        or not 0 < args.seconds < 60
    ):
        p.error("--rounds, --envs, --threads >= 1 and 0 < --seconds < 60")
    ratios: list[tuple[float, float]] = []
    print(
        f"A/B per CPU-second, {args.envs} envs, {args.threads} threads: this = {args.this}"
    )
    print(f"other = {args.other}")
    print("round | this plain | other plain | ratio | this + ref | other + ref | ratio")
    for k in range(args.rounds):
        # Alternate the order so that a trend in the host load favours neither.
        first, second = (
            (args.this, args.other) if k % 2 == 0 else (args.other, args.this)
        )
        a = cell(first, args)
        b = cell(second, args)
        this, other = (a, b) if k % 2 == 0 else (b, a)
        ratios.append((this[0] / other[0], this[1] / other[1]))
        print(
            f"{k + 1} | {this[0]:,.0f} | {other[0]:,.0f} | {ratios[-1][0]:.3f} | "
            f"{this[1]:,.0f} | {other[1]:,.0f} | {ratios[-1][1]:.3f}"
        )
    plain = statistics.median(r[0] for r in ratios)
    ref = statistics.median(r[1] for r in ratios)
    print(
        f"median this/other per CPU-second: zero actions {plain:.3f}, + reference {ref:.3f}"
    )
    sys.stdout.flush()


if __name__ == "__main__":
    main()
