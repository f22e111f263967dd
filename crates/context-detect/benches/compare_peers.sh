#!/usr/bin/env bash
# context-detect against the change-point detectors a user would pick instead, on the annotated
# series the `river` package ships (docs/context-detection.md, "Against the peers").
#
#   bash crates/context-detect/benches/compare_peers.sh [VENV]
#
# Builds `microbot` (release), makes a venv with the pinned peers (default /tmp/cpd-peers), runs
# peers.py and writes docs/results/detect-peers/{results.json,table.md}. To redo the choice of
# the defaults on the other TCPD series (select_defaults.py), clone TCPD's public repository and
# pass its folder: `$VENV/bin/python crates/context-detect/benches/select_defaults.py --tcpd DIR`.
set -euo pipefail
cd "$(dirname "$0")/../../.."
VENV=${1:-/tmp/cpd-peers}
if [ ! -x "$VENV/bin/python" ]; then
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install -q -r crates/context-detect/benches/requirements-peers.txt
fi
cargo build --release -q -p microbot-cli
"$VENV/bin/python" crates/context-detect/benches/peers.py --microbot target/release/microbot --out docs/results/detect-peers
