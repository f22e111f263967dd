#!/usr/bin/env bash
# The Python package's tests: a venv with maturin, numpy, gymnasium, pytest, rendering's pygame
# and moviepy, and Stable-Baselines3 (torch); the package built in place (`maturin develop`, the
# dev profile the Rust tests share); pytest, with MICROBOT_BIN the debug `microbot` for the tests
# that compare with it.
#
#   bash crates/microbot-py/test.sh [VENV]
#
# VENV defaults to a venv kept outside the clone, ${XDG_CACHE_HOME:-~/.cache}/microbot/py-venv:
# torch alone is ≈ 5 GB and 4 minutes to install, and a second run finds it there (pip only
# checks the pinned versions). MICROBOT_PY_NO_SB3=1 leaves Stable-Baselines3 out (its tests skip).
set -euo pipefail
cd "$(dirname "$0")/../.."
VENV=$(realpath -m "${1:-${XDG_CACHE_HOME:-$HOME/.cache}/microbot/py-venv}")
if [ ! -x "$VENV/bin/python" ]; then
  python3 -m venv "$VENV"
fi
"$VENV/bin/pip" install -q -r crates/microbot-py/requirements-test.txt -r crates/microbot-py/requirements-render.txt
[ -n "${MICROBOT_PY_NO_SB3:-}" ] || "$VENV/bin/pip" install -q -r crates/microbot-py/requirements-sb3.txt
# The program the Rust tests built (cargo test --workspace); built here only when missing, since a
# build of the CLI alone unifies features differently and would recompile burn.
[ -x target/debug/microbot ] || cargo build -q -p microbot-cli --bin microbot
(cd crates/microbot-py && VIRTUAL_ENV="$VENV" "$VENV/bin/maturin" develop -q)
MICROBOT_BIN=target/debug/microbot "$VENV/bin/python" -m pytest -q crates/microbot-py/tests
