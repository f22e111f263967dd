#!/usr/bin/env bash
# The table of docs/studies.md §12 (the swimmer in a flow) from planar_flow's outputs, one file
# per temperature. Usage: bash summary.sh > summary.md
set -euo pipefail
cd "$(dirname "$0")"
echo "| k_BT | learned speed v | flow / v | flow speed | reached (of 48) | mean time / straight-line time | bearings missed, from the flow (°) |"
echo "|---|---|---|---|---|---|---|"
for kt in 0 2e-5 1e-4; do
  awk -v kt="$kt" '
    /^# learned speed/ { v = $6; sub(":", "", v); next }
    /^#/ { next }
    { printf "| %s | %s | %s | %s | %s | %s | %s |\n", kt, v, $1, $2, $3, $5, $6 }' "viscous-long-kt$kt.txt"
done
