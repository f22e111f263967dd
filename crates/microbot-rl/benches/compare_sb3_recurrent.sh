#!/usr/bin/env bash
# microbot-rl's recurrent PPO against sb3-contrib's RecurrentPPO, side by side in one run on the
# same task and shapes (docs/ppo.md, "Recurrent PPO").
#
#   bash crates/microbot-rl/benches/compare_sb3_recurrent.sh [PYTHON]
#
# PYTHON has sb3-contrib and gymnasium installed (default: python3). Both sides run on one
# thread. RECURRENT_BENCH_UPDATES sets sb3-contrib's timed updates (5); the Rust side is
# criterion's `recurrent_update_cycle`.
set -euo pipefail
cd "$(dirname "$0")/../../.."
PY=${1:-python3}
CORES=$(nproc) # before the pools are pinned: nproc honours OMP_NUM_THREADS
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
echo "# $(date -u +%FT%TZ) $(lscpu | sed -n 's/^Model name: *//p'), $CORES cores; rustc $(rustc --version | cut -d' ' -f2)"
cargo bench --quiet -p microbot-rl --bench recurrent 2>/dev/null | grep -E "^recurrent|time:|thrpt:" | grep -v "%"
"$PY" -W ignore crates/microbot-rl/benches/sb3_recurrent_ppo.py --updates "${RECURRENT_BENCH_UPDATES:-5}"
