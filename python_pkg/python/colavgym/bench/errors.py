"""The ways a bench run fails, each with its exit code."""

from __future__ import annotations


class BenchError(ValueError):
    """Bad input to the bench (exit code 2): the message names the culprit."""


class PolicyFailure(RuntimeError):
    """A policy failed while running (exit code 1)."""


class RunFailure(RuntimeError):
    """The run could not finish (exit code 1): a Ray block whose workers kept dying."""
