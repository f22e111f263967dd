#!/usr/bin/env bash
# The tables of docs/studies.md §12 (detection across a planar shore, a probe registered in
# docs/preregistration-planar.md) from planar_shore's outputs, one file per place of the shore.
# Usage: bash summary.sh > summary.md
set -euo pipefail
cd "$(dirname "$0")"
files="probe-at0.1.txt probe-at0.2.txt probe-at0.3.txt probe.txt"
echo "| shore at | agent | reached (of 100) | mean steps of those reached | handovers per course |"
echo "|---|---|---|---|---|"
for f in $files; do
  awk '/^# planar_shore/ { at = $(NF - 3) } /^#/ { next } { printf "| %s | %s | %s | %s | %s |\n", at, $1, $2, ($2 > 0 ? $4 : "—"), $7 }' "$f"
done
echo
echo "| shore at | detector's switches | false alarms (courses) | courses with most spheres ashore | their delay to the substrate's context, median [min, max] (steps) |"
echo "|---|---|---|---|---|"
for f in $files; do
  awk '
    /^# planar_shore/ { at = $(NF - 3) }
    /^# detect: .* switches/ { sw = $3; fa = $8; c = $(NF - 1) }
    /^# detect: .* ashore/ {
      n = $3; k = split($NF, d, ",")
      if (k > 0 && d[1] != "") { med = d[int(k / 2) + 1]; range = sprintf("%s [%s, %s]", med, d[1], d[k]) } else { range = "—" }
    }
    END { printf "| %s | %s | %s (%s) | %s | %s |\n", at, sw, fa, c, n, range }' "$f"
done
