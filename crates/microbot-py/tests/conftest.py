"""Shared by the package's tests: where the `microbot` program is, and one agent trained by it."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


def microbot_bin():
    env = os.environ.get("MICROBOT_BIN")
    if env:
        return env
    for p in [ROOT / "target/release/microbot", ROOT / "target/debug/microbot"]:
        if p.exists():
            return str(p)
    pytest.skip("no microbot program built")


@pytest.fixture(scope="session")
def tiny_run(tmp_path_factory):
    """A detecting agent trained with the tiny profile (crates/experiments/tests/data/tiny.toml)."""
    out = tmp_path_factory.mktemp("run")
    config = ROOT / "crates/experiments/tests/data/tiny.toml"
    subprocess.run(
        [microbot_bin(), "train", "--config", str(config), "--kind", "cd", "--seed", "0", "--out", str(out)],
        check=True, capture_output=True,
    )
    return out
