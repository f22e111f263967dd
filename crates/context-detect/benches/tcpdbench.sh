#!/usr/bin/env bash
# context-detect on the Turing Change Point Benchmark's protocol, beside the published methods
# (docs/context-detection.md, "The Turing Change Point Benchmark").
#
#   bash crates/context-detect/benches/tcpdbench.sh TCPD_DIR [VENV]
#
# TCPD_DIR: a checkout of alan-turing-institute/TCPD (its annotations.json and the JSON files of
# datasets/; not vendored, its series carry their own licences). Builds `microbot` (release), makes
# the peers' venv (default /tmp/cpd-peers) and writes docs/results/tcpdbench/{results.json,table.md}.
set -euo pipefail
cd "$(dirname "$0")/../../.."
TCPD=${1:?usage: tcpdbench.sh TCPD_DIR [VENV]}
VENV=${2:-/tmp/cpd-peers}
if [ ! -x "$VENV/bin/python" ]; then
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install -q -r crates/context-detect/benches/requirements-peers.txt
fi
cargo build --release -q -p microbot-cli
"$VENV/bin/python" crates/context-detect/benches/tcpdbench.py --tcpd "$TCPD" --microbot target/release/microbot --out docs/results/tcpdbench
