#!/usr/bin/env bash
# microbot-rl against Stable-Baselines3 PPO, side by side in one run (docs/ppo.md, "Performance").
#
#   bash crates/microbot-rl/benches/compare_sb3.sh [PYTHON]
#
# PYTHON is an interpreter with stable-baselines3 and gymnasium installed (default: python3);
# make one with `python3 -m venv /tmp/sb3 && /tmp/sb3/bin/pip install stable-baselines3 gymnasium`.
# Both sides run on one thread: the Rust bench is single-threaded, SB3 sets torch threads to 1
# and the BLAS/OpenMP pools are pinned to 1 below. PPO_BENCH_UPDATES sets the timed updates (5).
set -euo pipefail
cd "$(dirname "$0")/../../.."
PY=${1:-python3}
CORES=$(nproc)
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
UPDATES=${PPO_BENCH_UPDATES:-5}
echo "# $(date -u +%FT%TZ) $(lscpu | sed -n 's/^Model name: *//p'), $CORES cores; rustc $(rustc --version | cut -d' ' -f2)"
cargo bench --quiet -p microbot-rl --features flex --bench train 2>/dev/null | grep -v fnv
"$PY" -W ignore crates/microbot-rl/benches/sb3_ppo.py --updates "$UPDATES"
