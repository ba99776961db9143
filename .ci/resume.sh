#!/usr/bin/env bash
# Stage "resume" of .ci/run: checkpoint and restart of the two paper drivers
# (issue 5, section 4; examples/support/restart.hpp), at a tiny resolution
# (8: 208 nodes and 416 steps for dc_test, 624 nodes and 457 steps for the
# stack), one thread:
#
#   bitwise   a run stopped by --stop-after-steps and resumed twice ends
#             with the uninterrupted run's outputs, byte for byte: every CSV
#             (the drivers' own and the Recorder's), PVD, VTU and section
#             data file, and summary.json but for its timings, phase costs, command and contact rebuild count
#             (a cost figure; a resumed process counts its own).
#   ADR       the same stop and resume with --integrator adr.
#   SIGTERM   a driver signalled while stepping finishes the step, writes a
#             checkpoint and exits 143 saying how to resume; its outputs are
#             valid up to that step; the resumed run ends bitwise as above.
#   SIGKILL   a run killed hard (no chance to checkpoint) resumes from its
#             last periodic checkpoint (--checkpoint-every): the rows and
#             frames it wrote after it are dropped and recomputed, bitwise.
#   SIGINT    the same as SIGTERM for crushable_stack (exit 130).
#   refusals  a checkpoint with one byte flipped, an option given again with
#             another value, another driver's checkpoint and a directory
#             without one: exit 1 with a message saying why, outputs untouched.
#
# Environment: PDEM_EXAMPLES_BUILD (build dir, default build-examples, shared
# with .ci/examples.sh), PDEM_RESUME_OUT (output dir, default <build>/resume).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

build="${PDEM_EXAMPLES_BUILD:-build-examples}"
out="${PDEM_RESUME_OUT:-$build/resume}"
t0=$SECONDS
# A build directory that exists already (.ci/run passes the tests stage's,
# which has built the examples with the same Release -Werror flags) is used
# as it is configured; otherwise an examples-only Release build.
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release \
    -DPDEM_BUILD_TESTS=OFF -DPDEM_BUILD_EXAMPLES=ON -DPDEM_BUILD_BENCH=OFF -DPDEM_WERROR=ON >/dev/null
fi
cmake --build "$build" -j2 --target dc_test crushable_stack
dc="$build/examples/dc_test"
stack="$build/examples/crushable_stack"
rm -rf "$out"
mkdir -p "$out"

dc_opts=(--resolution 8 --rate 0.05 --strain-max 0.04 --threads 1)
stack_opts=(--resolution 8 --travel 0.011 --rate 0.25 --threads 1)

fail() { echo "resume: FAIL: $*" >&2; exit 1; }
ok() { echo "resume: ok: $*"; }

# run RC LOG CMD...: runs CMD (stdout+stderr to LOG), expects exit status RC.
run() {
  local want=$1 log=$2 rc=0
  shift 2
  "$@" >"$log" 2>&1 || rc=$?
  [[ $rc -eq $want ]] || { cat "$log" >&2; fail "$* exited $rc, expected $want"; }
}

# same REF DIR: DIR holds REF's outputs byte for byte (summary.json: but for timings).
same() {
  python3 - "$1" "$2" <<'PY' || fail "$2 differs from the uninterrupted run $1"
import filecmp, json, os, sys
ref, got = sys.argv[1:]
kinds = (".csv", ".pvd", ".vtu", ".bin")
files = sorted(f for f in os.listdir(ref) if f.endswith(kinds))
extra = sorted(f for f in os.listdir(got) if f.endswith(kinds) and f not in files)
bad = [f for f in files if not os.path.exists(os.path.join(got, f))
       or not filecmp.cmp(os.path.join(ref, f), os.path.join(got, f), shallow=False)]
def summary(d):
    s = json.load(open(os.path.join(d, "summary.json")))
    for k in ("wall_time_s", "cpu_time_s", "setup_time_s", "command", "contact_rebuilds", "contact_rebuild_causes", "phase_costs"):
        s.pop(k, None)
    return s
if summary(ref) != summary(got):
    bad.append("summary.json")
print(f"  {len(files)} files compared, {len(bad)} differ {bad}, {len(extra)} extra {extra}")
sys.exit(1 if bad or extra else 0)
PY
}

# valid DIR STEP: every CSV of DIR is complete (a line break after each row,
# one number per column), the Recorder's series ends at STEP, and every PVD
# entry exists.
valid() {
  python3 - "$1" "$2" <<'PY' || fail "the outputs of the stopped run in $1 are not valid"
import math, os, sys
import xml.etree.ElementTree as ET
d, step = sys.argv[1], int(sys.argv[2])
for f in sorted(os.listdir(d)):
    p = os.path.join(d, f)
    if f.endswith(".csv"):
        text = open(p).read()
        assert text.endswith("\n"), f"{f}: torn last row"
        rows = [r.split(",") for r in text.splitlines()]
        assert all(len(r) == len(rows[0]) for r in rows), f"{f}: ragged rows"
        assert all(math.isfinite(float(x)) for r in rows[1:] for x in r), f"{f}: not numbers"
        if rows[0][0] == "step":
            assert int(float(rows[-1][0])) == step, f"{f}: last row at step {rows[-1][0]}, stopped at {step}"
        print(f"  {f}: {len(rows) - 1} complete rows")
    elif f.endswith(".pvd"):
        for e in ET.parse(p).getroot().iter("DataSet"):
            assert os.path.exists(os.path.join(d, e.get("file"))), f"{f}: {e.get('file')} missing"
PY
}

# signal_run SIG PATTERN LOG CMD...: starts CMD, sends SIG once its output has
# a line matching PATTERN (it is stepping), and waits; sets $rc.
signal_run() {
  local sig=$1 pattern=$2 log=$3
  shift 3
  "$@" >"$log" 2>&1 &
  local pid=$! i
  for ((i = 0; i < 1200; i++)); do
    grep -q -- "$pattern" "$log" && break
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.1
  done
  kill "-$sig" "$pid" 2>/dev/null || true
  rc=0
  { wait "$pid"; } 2>/dev/null || rc=$?  # (no "Killed" notice from bash)
}

# ------------------------------------------------------------- dc_test ---
run 0 "$out/dc_ref.log" "$dc" "${dc_opts[@]}" --out "$out/dc_ref"

run 0 "$out/dc_stop1.log" "$dc" "${dc_opts[@]}" --out "$out/dc_stop" --stop-after-steps 150
grep -q "stopped by --stop-after-steps at step 150" "$out/dc_stop1.log" || fail "no stop message at step 150"
grep -q -- "resume with: .*dc_test --resume $out/dc_stop" "$out/dc_stop1.log" || fail "no 'resume with' hint"
valid "$out/dc_stop" 150
run 0 "$out/dc_stop2.log" "$dc" --resume "$out/dc_stop" --stop-after-steps 150
grep -q "resuming .* from step 150" "$out/dc_stop2.log" || fail "the resumed run does not start at step 150"
run 0 "$out/dc_stop3.log" "$dc" --resume "$out/dc_stop"
same "$out/dc_ref" "$out/dc_stop"
ok "dc_test stopped at steps 150 and 300 and resumed: outputs bitwise those of the uninterrupted run"

# Adaptive dynamic relaxation keeps its own state (increments, previous
# forces, damping): the checkpoint holds it, so this resumes bitwise too.
run 0 "$out/adr_ref.log" "$dc" "${dc_opts[@]}" --integrator adr --out "$out/adr_ref"
run 0 "$out/adr_stop1.log" "$dc" "${dc_opts[@]}" --integrator adr --out "$out/adr_stop" --stop-after-steps 150
run 0 "$out/adr_stop2.log" "$dc" --resume "$out/adr_stop"
same "$out/adr_ref" "$out/adr_stop"
ok "dc_test --integrator adr stopped at step 150 and resumed: outputs bitwise those of the uninterrupted run"

signal_run TERM '^\[ 10%\]' "$out/dc_term.log" "$dc" "${dc_opts[@]}" --out "$out/dc_term"
[[ $rc -eq 143 ]] || { cat "$out/dc_term.log" >&2; fail "dc_test after SIGTERM exited $rc, expected 143"; }
step=$(sed -n 's/.*stopped by SIGTERM at step \([0-9]*\).*/\1/p' "$out/dc_term.log")
[[ -n $step ]] || fail "no SIGTERM message"
grep -q "resume with:" "$out/dc_term.log" || fail "no 'resume with' hint after SIGTERM"
valid "$out/dc_term" "$step"
run 0 "$out/dc_term2.log" "$dc" --resume "$out/dc_term"
same "$out/dc_ref" "$out/dc_term"
ok "dc_test after SIGTERM at step $step (exit 143): valid outputs; resumed to the end, bitwise"

signal_run KILL '^\[ 50%\]' "$out/dc_kill.log" "$dc" "${dc_opts[@]}" --checkpoint-every 50 --out "$out/dc_kill"
[[ $rc -eq 137 ]] || { cat "$out/dc_kill.log" >&2; fail "dc_test after SIGKILL exited $rc, expected 137"; }
rows=$(($(wc -l <"$out/dc_kill/dc.csv") - 2))
run 0 "$out/dc_kill2.log" "$dc" --resume "$out/dc_kill"
from=$(sed -n 's/.*from step \([0-9]*\).*/\1/p' "$out/dc_kill2.log")
((rows > from)) || fail "the killed run wrote no rows after its checkpoint at step $from (a test of nothing)"
same "$out/dc_ref" "$out/dc_kill"
ok "dc_test killed (SIGKILL) at step $rows: resumed from its checkpoint at step $from, rows after it dropped, bitwise"

run 0 "$out/dc_bad.log" "$dc" "${dc_opts[@]}" --out "$out/dc_bad" --stop-after-steps 20
run 0 "$out/dc_same.log" "$dc" --resume "$out/dc_bad" --resolution 8 --threads 1 --stop-after-steps 1
grep -q "stopped by --stop-after-steps at step 21" "$out/dc_same.log" || fail "options given again, same values"
sum=$(cat "$out"/dc_bad/*.csv "$out"/dc_bad/*.pvd | md5sum)
run 1 "$out/dc_rate.log" "$dc" --resume "$out/dc_bad" --rate 0.01
grep -q -- "option --rate = 0.01 conflicts with the checkpoint" "$out/dc_rate.log" || fail "the conflict does not name --rate"
run 1 "$out/dc_other.log" "$stack" --resume "$out/dc_bad"
grep -q "is a checkpoint of dc_test, not of crushable_stack" "$out/dc_other.log" || fail "another driver's checkpoint"
run 1 "$out/dc_none.log" "$dc" --resume "$out/no_such_run"
grep -q "no checkpoint" "$out/dc_none.log" || fail "a directory without a checkpoint"
python3 -c "import sys; p = sys.argv[1]; b = bytearray(open(p, 'rb').read()); b[len(b) // 2] ^= 0x10; open(p, 'wb').write(b)" \
  "$out/dc_bad/checkpoint.pdem"
run 1 "$out/dc_corrupt.log" "$dc" --resume "$out/dc_bad"
grep -q "is corrupt (checksum mismatch)" "$out/dc_corrupt.log" || fail "the corrupt checkpoint message"
[[ $(cat "$out"/dc_bad/*.csv "$out"/dc_bad/*.pvd | md5sum) == "$sum" ]] || fail "a refused resume changed the outputs"
ok "options given again with the same values are accepted; refused with exit 1, outputs untouched:"
sed 's/^/    /' "$out/dc_rate.log" "$out/dc_other.log" "$out/dc_none.log" "$out/dc_corrupt.log"

# ----------------------------------------------------- crushable_stack ---
run 0 "$out/stack_ref.log" "$stack" "${stack_opts[@]}" --out "$out/stack_ref"
run 0 "$out/stack_stop1.log" "$stack" "${stack_opts[@]}" --out "$out/stack_stop" --stop-after-steps 60
run 0 "$out/stack_stop2.log" "$stack" --resume "$out/stack_stop" --stop-after-steps 150
run 0 "$out/stack_stop3.log" "$stack" --resume "$out/stack_stop"
same "$out/stack_ref" "$out/stack_stop"
ok "crushable_stack stopped at steps 60 (before the first crack) and 210 and resumed: bitwise"

signal_run INT '^\[ 10%\]' "$out/stack_int.log" "$stack" "${stack_opts[@]}" --out "$out/stack_int"
[[ $rc -eq 130 ]] || { cat "$out/stack_int.log" >&2; fail "crushable_stack after SIGINT exited $rc, expected 130"; }
step=$(sed -n 's/.*stopped by SIGINT at step \([0-9]*\).*/\1/p' "$out/stack_int.log")
valid "$out/stack_int" "$step"
run 0 "$out/stack_int2.log" "$stack" --resume "$out/stack_int"
same "$out/stack_ref" "$out/stack_int"
ok "crushable_stack after SIGINT at step $step (exit 130): valid outputs; resumed to the end, bitwise"

echo "resume: all checks passed in $((SECONDS - t0)) s"
