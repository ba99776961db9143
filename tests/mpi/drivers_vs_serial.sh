#!/usr/bin/env bash
# The paper drivers under mpirun write the serial run's files (ctest label
# "mpi"; docs/scaling.md, "The drivers under mpirun").
#
#   drivers_vs_serial.sh serial WORK DC STACK
#       the serial reference runs, into WORK/serial_{dc,stack} (a fixture)
#   drivers_vs_serial.sh NP WORK DC STACK MPIEXEC [MPIEXEC_FLAGS...]
#       the same runs on NP ranks into WORK/np<NP>_{dc,stack}; every file
#       must be byte for byte the serial one, summary.json but for its
#       timings, command line, rank count and rebalancing cuts (and, for
#       a resumed run, its contact rebuild counts). On 3 ranks the DC run also
#       stops at step 1000 (a checkpoint) and resumes on 2 ranks, into the
#       same files. PDEM_DRIVERS_THREADS=T (default 1) runs each rank on T
#       OpenMP threads (--threads T), into WORK/np<NP>x<T>_{dc,stack}: the
#       hybrid runs a cluster uses, against the same 1-thread serial run.
#
# DC at resolution 12 runs through its peak and the crack's drop (3 %
# strain), the stack to 6 mm, past the first two discs' cracks.
set -euo pipefail
what=$1 work=$2 dc=$3 stack=$4
shift 4
# --rebalance-every 100 --rebalance-cut always: the ranks cut anew at the
# current positions and load every 100 steps (serially a no-op), so that
# nodes change rank in both drivers (the count is printed); the files stay
# the same.
threads=${PDEM_DRIVERS_THREADS:-1}
[[ $what == serial ]] && threads=1
dc_args=(--resolution 12 --strain-max 0.03 --threads "$threads" --rebalance-every 100 --rebalance-cut always)
stack_args=(--resolution 12 --travel 0.006 --threads "$threads" --rebalance-every 100 --rebalance-cut always)

if [[ $what == serial ]]; then
  rm -rf "$work"
  mkdir -p "$work"
  "$dc" "${dc_args[@]}" --out "$work/serial_dc" >"$work/serial_dc.log"
  "$stack" "${stack_args[@]}" --out "$work/serial_stack" >"$work/serial_stack.log"
  echo "drivers_vs_serial: serial references in $work"
  exit 0
fi

np=$what
run=("$@" -n "$np")
tag=np$np
[[ $threads != 1 ]] && tag=np${np}x$threads
same() {  # same NAME SERIAL_DIR DIST_DIR RANKS [THREADS [resumed]]
  local name=$1 a=$2 b=$3 ranks=$4 nt=${5:-1} resumed=${6:-} n=0
  for f in "$a"/*; do
    local base
    base=$(basename "$f")
    [[ -f $f ]] || continue
    [[ $base == summary.json || $base == checkpoint.pdem* ]] && continue
    if ! cmp -s "$f" "$b/$base"; then
      echo "drivers_vs_serial: FAIL: $name on $ranks ranks x $nt threads: $base differs from the serial run's" >&2
      exit 1
    fi
    n=$((n + 1))
  done
  python3 - "$a/summary.json" "$b/summary.json" "$name" "$ranks" "$nt" "$resumed" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
skip = {"wall_time_s", "setup_time_s", "cpu_time_s", "command", "ranks", "threads", "phase_costs",
        "rebalance_cuts", "rebalance"}
# A resumed run lists its contacts afresh at the checkpoint's positions
# (serially too): its rebuild counts are its own.
if sys.argv[6] == "resumed":
    skip |= {"contact_rebuilds", "contact_rebuild_causes"}
bad = []
def walk(x, y, path):
    if isinstance(x, dict) and isinstance(y, dict):
        for k in sorted(set(x) | set(y)):
            if k in skip:
                continue
            if k not in x or k not in y:
                bad.append(path + "/" + k + " (missing)")
            else:
                walk(x[k], y[k], path + "/" + k)
    elif isinstance(x, list) and isinstance(y, list) and len(x) == len(y):
        for i, (u, v) in enumerate(zip(x, y)):
            walk(u, v, "%s[%d]" % (path, i))
    elif x != y:
        bad.append("%s: %r != %r" % (path, x, y))
if b["parameters"]["ranks"] != int(sys.argv[4]):
    bad.append("parameters/ranks = %r, not %s" % (b["parameters"]["ranks"], sys.argv[4]))
if b["parameters"]["threads"] != int(sys.argv[5]):
    bad.append("parameters/threads = %r, not %s" % (b["parameters"]["threads"], sys.argv[5]))
if bad:
    print("drivers_vs_serial: FAIL: %s on %s ranks x %s threads: summary.json differs: %s"
          % (sys.argv[3], sys.argv[4], sys.argv[5], "; ".join(bad[:5])),
          file=sys.stderr)
    sys.exit(1)
PY
  echo "drivers_vs_serial: ok: $name on $ranks ranks x $nt threads: $n files and summary.json as the serial run's" \
    "($(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["rebalance_cuts"])' "$b/summary.json") cuts)"
}

rm -rf "$work/${tag}_dc" "$work/${tag}_stack"
"${run[@]}" "$dc" "${dc_args[@]}" --out "$work/${tag}_dc" >"$work/${tag}_dc.log"
same dc_test "$work/serial_dc" "$work/${tag}_dc" "$np" "$threads"
"${run[@]}" "$stack" "${stack_args[@]}" --out "$work/${tag}_stack" >"$work/${tag}_stack.log"
same crushable_stack "$work/serial_stack" "$work/${tag}_stack" "$np" "$threads"
if [[ $np == 3 && $threads == 1 ]]; then
  rm -rf "$work/np3to2_dc"
  "${run[@]}" "$dc" "${dc_args[@]}" --out "$work/np3to2_dc" --stop-after-steps 1000 >"$work/np3to2_dc.log"
  grep -q "stopped by --stop-after-steps at step 1000" "$work/np3to2_dc.log" ||
    { echo "drivers_vs_serial: FAIL: the 3-rank DC run did not stop at step 1000" >&2; exit 1; }
  run2=("$@" -n 2)
  "${run2[@]}" "$dc" --resume "$work/np3to2_dc" --threads 1 >>"$work/np3to2_dc.log"
  same "dc_test (3 ranks, resumed on 2)" "$work/serial_dc" "$work/np3to2_dc" 2 1 resumed
fi
