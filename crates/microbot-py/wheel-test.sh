#!/usr/bin/env bash
# The wheel, not the source tree, at the declared minimum versions: maturin builds the abi3 wheel
# (the dev profile, so it reuses the tests' build of the dependencies), a fresh venv installs it
# with numpy, gymnasium and pytest at the floors pyproject.toml declares, and pytest runs the
# package's tests that need neither Stable-Baselines3 nor the `microbot` program, against the
# installed wheel (the tests import `microbot` from site-packages: the source tree is not on
# their path). Gymnasium's own checker runs among them (test_microbot.py).
#
#   bash crates/microbot-py/wheel-test.sh [VENV]
#
# VENV defaults to ${XDG_CACHE_HOME:-~/.cache}/microbot/wheel-venv (recreated each run).
set -euo pipefail
cd "$(dirname "$0")/../.."
VENV=$(realpath -m "${1:-${XDG_CACHE_HOME:-$HOME/.cache}/microbot/wheel-venv}")
BUILD_VENV=$(realpath -m "${XDG_CACHE_HOME:-$HOME/.cache}/microbot/py-venv")
WHEELS=$(mktemp -d)
trap 'rm -rf "$WHEELS"' EXIT
# maturin comes from the tests' venv (test.sh installs it there).
"$BUILD_VENV/bin/maturin" build -q --profile dev -m crates/microbot-py/Cargo.toml -o "$WHEELS"
rm -rf "$VENV"
python3 -m venv "$VENV"
# The floors of pyproject.toml, read from it, so that this run tests what the package declares.
floors=$("$VENV/bin/python" - <<'EOF'
import re, pathlib
text = pathlib.Path("crates/microbot-py/pyproject.toml").read_text()
deps = re.search(r"^dependencies = \[(.*?)\]", text, re.M | re.S).group(1)
print(" ".join(d.strip().strip('"').replace(">=", "==") for d in deps.split(",") if d.strip()))
EOF
)
echo "wheel-test: the declared floors: $floors"
"$VENV/bin/pip" install -q $floors "pytest>=7"
"$VENV/bin/pip" install -q --no-deps "$WHEELS"/microbot-*.whl
cd crates/microbot-py/tests
"$VENV/bin/python" -c "import microbot, numpy, gymnasium; print('wheel-test:', microbot.__file__, 'numpy', numpy.__version__, 'gymnasium', gymnasium.__version__)"
"$VENV/bin/python" -m pytest -q -p no:cacheprovider test_microbot.py test_contextual.py test_hostile.py
