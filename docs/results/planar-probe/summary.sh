#!/usr/bin/env bash
# The table of docs/studies.md §12 from the runs' outputs (planar_specialist's, one file each):
# per run, its settings, the last test of the learning curve, the 48 held-out courses, the paths.
# Usage: bash summary.sh > summary.md
set -euo pipefail
cd "$(dirname "$0")"
echo "| run | medium | target distance | test episode cap | training episode cap | γ | joint bound | minibatch | obstacles | env steps | reached (last test, 32) | reached (48 more) | their mean steps | circle of radius 3 | figure eight of 3 | flow along +x |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for run in friction friction-10 friction-10-obstacle viscous viscous-short viscous-straight viscous-long viscous-flow; do
  [ -f "$run.txt" ] || continue
  awk -v run="$run" '
    NR == 1 {
      medium = $3; d = $4; cap = $5
      gamma = (NF >= 8) ? $8 : 0.99
      joints = (NF >= 9) ? sprintf("%.4g", $9) : "2.094"
      train = (NF >= 10) ? $10 : cap
      batch = (NF >= 11) ? $11 : 256
      obstacles = (NF >= 13 && $13 > 0) ? $13 " of radius " ((NF >= 14) ? $14 : 0.5) : "none"
      flow = (NF >= 15 && $15 != 0) ? $15 : "none"
    }
    /^# update/ { part = "curve"; next }
    /^# test courses/ { part = "courses"; next }
    /^# paths/ { part = "paths"; next }
    /^#/ { next }
    part == "curve" { steps = $2; last = $4 }
    part == "courses" { n++; if ($2 != "-") { r++; s += $2 } }
    part == "paths" { p[$1] = $2 " waypoints in " $3 " steps, mean gap " $4 ", max " $5 }
    END {
      mean = (r > 0) ? sprintf("%.0f", s / r) : "—"
      if (!("circle-3" in p)) { p["circle-3"] = "not traced"; p["eight-3"] = "not traced" }
      printf "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %.0f %% | %d of %d | %s | %s | %s | %s |\n", run, medium, d, cap, train, gamma, joints, batch, obstacles, steps, 100 * last, r, n, mean, p["circle-3"], p["eight-3"], flow
    }' "$run.txt"
done
