"""Shared fixtures: a seeded rng, HyL, and a planned jump reused across tests."""

from __future__ import annotations

import os

import numpy as np
import pytest

# the HyQ presets compile their knot Functions in the background (compile: background):
# not during the test suite, whose processes would share the two cores with those
# compilers; tests of the compile cache set their own CIMP_COMPILE and cache folder
os.environ.setdefault("CIMP_COMPILE", "0")


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


@pytest.fixture(scope="session")
def hyl():
    from cimp.robots.hyl import HyL

    return HyL()


def run_preset(name, overrides=(), out=None):
    """Plan a preset with overrides, quietly; return the Outcome."""
    from cimp.core.config import load
    from cimp.run import plan

    return plan(load(name, list(overrides)), out, log=None, plot=out is not None)


@pytest.fixture(scope="session")
def jump(tmp_path_factory):
    """The hyl-jump preset planned once (goal 0.85), written to a directory."""
    out = tmp_path_factory.mktemp("jump")
    return run_preset("hyl-jump", out=out), out
