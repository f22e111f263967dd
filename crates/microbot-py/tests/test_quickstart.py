"""The README's quick start, run as it stands by `.ci/quickstart` (with the `microbot` program the
Rust tests built and this venv's package): every command works, and the Python loop prints the
detections `microbot evaluate` gives, step for step."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


def test_the_readme_quick_start_runs_as_written():
    if not (ROOT / "target/debug/microbot").exists() and not os.environ.get("MICROBOT_BIN"):
        pytest.skip("no microbot program built (cargo test --workspace builds it)")
    out = subprocess.run(
        ["bash", str(ROOT / ".ci/quickstart"), sys.prefix], cwd=ROOT, capture_output=True, text=True
    )
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    assert "Python's" in out.stdout and "equal microbot evaluate's" in out.stdout, out.stdout
