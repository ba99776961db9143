#!/usr/bin/env bash
# Interleaved A/B runs of bench_bonds builds on a noisy machine: each round
# runs every binary once, in turn; the report is the median over the rounds
# of pdem's rate over the plain CSR loop's in the same iterations
# (x_plain), which moves much less than the rates (docs/performance.md).
#   bench/interleave.sh FILTER ROUNDS "ENV=VALUE ..." BIN [BIN ...]
#   bench/interleave.sh 'threads:1/' 5 "PDEM_CONTACT_LOADS=scalar" old/bench_bonds build/bench/bench_bonds
set -euo pipefail
if (($# < 4)); then
  echo "usage: $0 FILTER ROUNDS \"ENV=VALUE ...\" BIN [BIN ...]" >&2
  exit 2
fi
filter=$1 rounds=$2 envs=$3
shift 3
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
for ((r = 1; r <= rounds; ++r)); do
  for b in "$@"; do
    # shellcheck disable=SC2086
    env $envs OMP_NUM_THREADS=1 "$b" --benchmark_filter="$filter" --benchmark_min_time=0.2 \
      --benchmark_repetitions=1 2>/dev/null | grep -E 'x_plain=' |
      sed -E "s|^([^ ]+) .*bond_updates/s=([0-9.]+)M.*x_plain=([0-9.]+).*|$b \1 \2 \3|" >>"$tmp"
  done
done
# binary, case -> median x_plain and median rate
sort -k1,1 -k2,2 -k4,4n "$tmp" | awk '
  { key = $1 " " $2; x[key, ++n[key]] = $4; r[key, n[key]] = $3; if (!(key in seen)) { seen[key] = 1; order[++k] = key } }
  END {
    for (q = 1; q <= k; ++q) {
      key = order[q]; m = n[key]; mid = int((m + 1) / 2)
      # the rates, sorted separately for their own median
      for (i = 1; i <= m; ++i) rr[i] = r[key, i]
      for (i = 1; i <= m; ++i) for (j = i + 1; j <= m; ++j) if (rr[j] + 0 < rr[i] + 0) { t = rr[i]; rr[i] = rr[j]; rr[j] = t }
      printf "%s  x_plain median %s (of %d)  rate median %sM bond updates/s\n", key, x[key, mid], m, rr[mid]
    }
  }'
