#!/usr/bin/env bash
# The ten-seed table of docs/studies.md §12 (the crawler at ten arm lengths, registered in
# docs/preregistration-planar.md) from the training and test outputs of seeds 1-10, and the two
# registered verdicts. Usage: bash summary.sh > summary.md; for a later registration's seeds in a
# folder of their own, bash summary.sh DIR FIRST LAST (e.g. normalized 11 20).
set -euo pipefail
cd "$(dirname "$0")/${1:-.}"
seeds=$(seq "${2:-1}" "${3:-10}")
echo "| seed | last training test, reached (of 32) | seed 4242, reached (of 48) | test courses reached (of 100) | learned speed v | time / straight-line time |"
echo "|---|---|---|---|---|---|"
for s in $seeds; do
  last=$(awk '/^1500 / { printf "%.0f", $4 * 32 }' "train-s$s.txt")
  held=$(awk '/^# test courses/ { on = 1; next } /^#/ { on = 0 } on && $2 != "-" { n++ } END { print n + 0 }' "train-s$s.txt")
  awk -F'[ =]' -v s="$s" -v last="$last" -v held="$held" '/^summary/ {
    printf "| %s | %s | %s | %s | %s | %s |\n", s, last, held, $3, $9, $11 }' "test-s$s.txt"
done
# The verdicts: mean over seeds with its 95 % t interval (t_{0.975, 9} = 2.2622 for ten seeds).
awk -F'[ =]' '
  /^summary/ {
    n++; x[n] = $7
    if ($11 != "-") { m++; r[m] = $11 }
  }
  function stats(a, k,   i, mean, ss) {
    mean = 0; for (i = 1; i <= k; i++) mean += a[i]; mean /= k
    ss = 0; for (i = 1; i <= k; i++) ss += (a[i] - mean) ^ 2
    half = (k > 1) ? t[k - 1] * sqrt(ss / (k - 1)) / sqrt(k) : 0
    return mean
  }
  BEGIN { t[9] = 2.2622; t[8] = 2.3060; t[7] = 2.3646; t[6] = 2.4469; t[5] = 2.5706; t[4] = 2.7764; t[3] = 3.1824; t[2] = 4.3027; t[1] = 12.7062 }
  END {
    if (n != 10) { print "expected ten seeds, found " n > "/dev/stderr"; exit 1 }
    at = 0; for (i = 1; i <= n; i++) if (x[i] >= 0.95) at++
    mean = stats(x, n)
    printf "\n| claim | mean over seeds [95 %% t] | seeds | verdict |\n|---|---|---|---|\n"
    verdict = (mean >= 0.95) ? ((mean - half >= 0.95) ? "holds, firm" : "holds") : "fails"
    printf "| P1 success ≥ 0.95 | %.3f [%.3f, %.3f] | %d of %d at or above 0.95 | **%s** |\n", mean, mean - half, mean + half, at, n, verdict
    worst = 0; for (i = 1; i <= m; i++) if (r[i] > worst) worst = r[i]
    if (m > 0) {
      mean = stats(r, m)
      verdict = (worst <= 2) ? "holds" : "fails"
      printf "| P2 time / straight-line time ≤ 2 in every seed that reached a course | %.3f [%.3f, %.3f] | %d seeds reached a course; the largest %.3f | **%s** |\n", mean, mean - half, mean + half, m, worst, verdict
    }
  }' $(for s in $seeds; do echo "test-s$s.txt"; done)
