#!/usr/bin/env bash
# The Python package's tests: a venv (default target/py-venv) with maturin, numpy, gymnasium and
# pytest; the package built in place (`maturin develop`, the dev profile the Rust tests share);
# pytest, with MICROBOT_BIN the debug `microbot` for the tests that compare with it.
#
#   bash crates/microbot-py/test.sh [VENV]
set -euo pipefail
cd "$(dirname "$0")/../.."
VENV=$(realpath -m "${1:-target/py-venv}")
if [ ! -x "$VENV/bin/python" ]; then
  python3 -m venv "$VENV"
fi
"$VENV/bin/pip" install -q -r crates/microbot-py/requirements-test.txt
# The program the Rust tests built (cargo test --workspace); built here only when missing, since a
# build of the CLI alone unifies features differently and would recompile burn.
[ -x target/debug/microbot ] || cargo build -q -p microbot-cli --bin microbot
(cd crates/microbot-py && VIRTUAL_ENV="$VENV" "$VENV/bin/maturin" develop -q)
MICROBOT_BIN=target/debug/microbot "$VENV/bin/python" -m pytest -q crates/microbot-py/tests
