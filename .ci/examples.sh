#!/usr/bin/env bash
# Stage "examples-smoke" of .ci/run: builds the two paper drivers, runs each
# at a tiny resolution, and checks what they wrote (python3, stdlib only):
#
#   CLI       --help exits 0 and lists every option with its default; an
#             unknown option, an odd resolution, a negative rate, a bad
#             number and a missing value exit 2 with the usage text and a
#             message naming the option, the value and the range; an
#             unwritable --out exits 1 with a message naming the directory.
#   files     every output exists and is well formed: CSV (header, numeric
#             finite rows), JSON, VTU (XML header, NumberOfPoints = nodes of
#             summary.json, raw appended arrays of the right size), PVD (XML,
#             entries exist), PNG (signature).
#   dc_test   the stress rises linearly at first (R^2 >= 0.98 over 15-50 %
#             of the peak) with a slope within [0.7, 1.4] x the elastic
#             estimate below; a peak exists (the stress falls below 90 % of it
#             by the end); the first new damage (the "onset" snapshot
#             against the initial one) lies at the pre-crack tips: every node
#             whose damage grew is within one horizon (+ h) of a tip and
#             nearer to a tip than to either loading point.
#   stack     summary.json names the first object to crack and its wall
#             displacement; the snapshot at 10 mm and the state before the
#             first crack exist.
#   tour      README.md's tour block is examples/tour.cpp byte for byte; run,
#             the wall load it records grows past twice the disc's weight.
#   impact    the total momentum stays the sphere's to 1e-9 (no gravity, no
#             walls), bonds break, contacts act, plate fragments fly.
#   bending   the initial stiffness lies in 0.6-1.1 x Timoshenko's (the
#             example's exit status), the load peaks and falls, PNG written.
#   poured    pure DEM, polydisperse spheres poured into a box: gravity puts
#             work in, the energy account closes to 1 % of it, the packing
#             comes to rest (kinetic < 1e-4 of the work) at a solid fraction
#             of a loose packing (0.3-0.64; a few layers in a walled box are
#             looser than the bulk's 0.55-0.64), and the VTU has the radii.
#
# Elastic estimate of the initial slope: a disc of diameter D between two
# rigid flat platens under the line load P' = P/t (plane strain, Roark's
# formulas, 7th ed., table 14.1 case 1c / Johnson, Contact Mechanics 1985,
# 5.6): the platen approach is dD = 4 P' (1 - nu^2)/(pi E) (1/3 + ln(2D/b)),
# b = sqrt(4 P' R (1 - nu^2) / (pi E)) the contact half-width. With
# sigma_t = 2P'/(pi D) and eps = dD/D this is
#     sigma_t / eps = E / (2 (1 - nu^2) (1/3 + ln(2D/b))),
# evaluated at the middle of the fitted range with b >= h/2 (the contact
# cannot be narrower than one node sphere), nu = 1/4 (bond-based PD). The
# tolerance [0.7, 1.4] covers what this estimate leaves out: the constant
# in the log differs between references (1/3 in Roark, -1/2 in Johnson's
# approach of the centres: +20 % in slope), plane stress vs strain (6 %),
# the continuum micromodulus on the lattice (+5.6 %), the PD surface
# softening and the discrete contact of a 12-node-wide disc. Measured:
# 0.94 at resolution 12, 0.003 m/s (docs/validation.md, "Initial slope", has the
# other resolutions and the split of the wall travel).
#
# Environment: PDEM_EXAMPLES_BUILD (build dir, default build-examples),
# PDEM_EXAMPLES_OUT (output dir, default <build>/smoke).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

build="${PDEM_EXAMPLES_BUILD:-build-examples}"
out="${PDEM_EXAMPLES_OUT:-$build/smoke}"
t0=$SECONDS

# A build directory that exists already (.ci/run passes the tests stage's,
# which has built the examples with the same Release -Werror flags) is used
# as it is configured; otherwise an examples-only Release build.
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release \
    -DPDEM_BUILD_TESTS=OFF -DPDEM_BUILD_EXAMPLES=ON -DPDEM_BUILD_BENCH=OFF -DPDEM_WERROR=ON >/dev/null
fi
cmake --build "$build" -j2 --target dc_test crushable_stack tour impact three_point_bending poured_spheres
dc="$build/examples/dc_test"
stack="$build/examples/crushable_stack"
echo "examples: built in $((SECONDS - t0)) s"

rm -rf "$out"
mkdir -p "$out"

# ------------------------------------------------------------------ CLI ---
expect_rc() {  # expect_rc RC DESCRIPTION CMD...
  local want=$1 what=$2
  shift 2
  local rc=0
  "$@" >"$out/cli.stdout" 2>"$out/cli.stderr" || rc=$?
  if [[ $rc -ne $want ]]; then
    echo "examples: FAIL: $what: exit $rc, expected $want" >&2
    cat "$out/cli.stdout" "$out/cli.stderr" >&2
    exit 1
  fi
  echo "examples: ok: $what (exit $rc)"
}
for prog in "$dc" "$stack"; do
  name=$(basename "$prog")
  expect_rc 0 "$name --help" "$prog" --help
  for opt in resolution dt dt-safety rate strain-max precision threads out E sigma-u Gf rho nu restitution \
             friction wall-friction; do
    [[ $name == crushable_stack && $opt == strain-max ]] && continue
    grep -q -- "--$opt " "$out/cli.stdout" || { echo "examples: FAIL: $name --help lacks --$opt" >&2; exit 1; }
  done
  grep -q -- "(default: " "$out/cli.stdout" || { echo "examples: FAIL: $name --help names no default" >&2; exit 1; }
  # Each refusal names the option, the value and what it must be.
  says() {  # says TEXT: the last refusal's stderr holds TEXT
    grep -qF -- "$1" "$out/cli.stderr" ||
      { echo "examples: FAIL: the message does not say '$1':" >&2; cat "$out/cli.stderr" >&2; exit 1; }
  }
  expect_rc 2 "$name rejects an unknown option" "$prog" --no-such-option
  grep -q "usage:" "$out/cli.stderr" || { echo "examples: FAIL: no usage text on a bad option" >&2; exit 1; }
  says "--no-such-option"
  expect_rc 2 "$name rejects an odd resolution" "$prog" --resolution 13
  says "option --resolution = 13: must be an even integer in [8, 400]"
  expect_rc 2 "$name rejects a negative rate" "$prog" --rate -1
  says "option --rate = -1: must be > 0"
  expect_rc 2 "$name rejects a malformed number" "$prog" --rate 1e-3x
  says "option --rate needs a number, got '1e-3x'"
  expect_rc 2 "$name rejects a missing value" "$prog" --rate
  says "--rate"
  expect_rc 2 "$name rejects --precision half" "$prog" --precision half
  expect_rc 2 "$name rejects --dt with --dt-safety" "$prog" --dt 1e-5 --dt-safety 0.5
  expect_rc 1 "$name refuses an unwritable --out" "$prog" --resolution 8 --out /proc/pdem-no-such-dir/x
  grep -q "/proc/pdem-no-such-dir/x" "$out/cli.stderr" ||
    { echo "examples: FAIL: the unwritable-directory message does not name it" >&2; cat "$out/cli.stderr" >&2; exit 1; }
done

# ----------------------------------------------------------------- runs ---
# One thread: a 672-node disc gains nothing from two, and CI machines are
# often shared (an OpenMP barrier on a contended core costs more than the
# work). DC, under the default (paper's) softening rule: at resolution 12
# the peak is at 2.14 % and the stress is down to zero by 3 %, past the
# paper's last snapshot strain (2.96 %), so run to 3 %. At 0.003 m/s, not
# the default 0.01: the disc's first mode rings less (R^2 of the rising
# branch 0.999 against 0.974), for 2.8 s of CPU.
t1=$SECONDS
"$dc" --resolution 12 --strain-max 0.03 --rate 0.003 --threads 1 --out "$out/dc" | tee "$out/dc.log"
echo "examples: dc_test ran in $((SECONDS - t1)) s"
# Stack: the first crack comes near 4 mm at resolution 12; run past the
# first snapshot (10 mm).
t2=$SECONDS
"$stack" --resolution 12 --travel 0.011 --threads 1 --out "$out/stack" | tee "$out/stack.log"
echo "examples: crushable_stack ran in $((SECONDS - t2)) s"

# ---------------------------------------------------- one-file examples ---
# The README tour is examples/tour.cpp byte for byte; it, the impact and the
# bending example run as printed (the last two at a small size) in their own
# directories, one thread each; their checks are in the python block below.
cmake -DREADME=README.md -DSOURCE=examples/tour.cpp -P cmake/pdemCheckReadmeTour.cmake
t3=$SECONDS
mkdir -p "$out/tour" && (cd "$out/tour" && OMP_NUM_THREADS=1 "$OLDPWD/$build/examples/tour")
OMP_NUM_THREADS=1 "$build/examples/impact" "$out/impact" 24 | tee "$out/impact.log"
# three_point_bending exits 3 when its initial stiffness leaves 0.6-1.1 x Timoshenko's.
OMP_NUM_THREADS=1 "$build/examples/three_point_bending" "$out/bending" 10 | tee "$out/bending.log"
OMP_NUM_THREADS=1 "$build/examples/poured_spheres" "$out/poured" 5 | tee "$out/poured.log"
echo "examples: tour, impact, three_point_bending and poured_spheres ran in $((SECONDS - t3)) s"

# --------------------------------------------------------------- checks ---
python3 - "$out" <<'PY'
import csv, json, math, os, re, struct, sys
import xml.etree.ElementTree as ET

out = sys.argv[1]
failures = []

def check(ok, what):
    print(("ok:   " if ok else "FAIL: ") + what)
    if not ok:
        failures.append(what)
    return ok

def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    data = [[float(x) for x in r] for r in body]
    check(len(body) > 0 and all(len(r) == len(header) for r in body), f"{path}: {len(body)} rows of {len(header)} columns")
    check(all(math.isfinite(v) for r in data for v in r), f"{path}: every value finite")
    return {h: [r[k] for r in data] for k, h in enumerate(header)}

def png_ok(path):
    with open(path, "rb") as f:
        return f.read(8) == b"\x89PNG\r\n\x1a\n"

def read_vtu(path):
    """Header XML + raw appended arrays -> (n_points, {name: list})."""
    with open(path, "rb") as f:
        raw = f.read()
    start = raw.find(b"<AppendedData")
    arrays = {}
    if start < 0:
        root = ET.fromstring(raw)
        head = raw
        blob = None
    else:
        mark = raw.index(b"_", raw.index(b">", start)) + 1
        head = raw[:start] + b"</VTKFile>"
        head = head.replace(b"</VTKFile></VTKFile>", b"</VTKFile>")
        root = ET.fromstring(head)
        blob = raw[mark:]
        end = blob.rfind(b"</AppendedData>")
        check(end >= 0, f"{path}: AppendedData closed")
    piece = root.find(".//Piece")
    n = int(piece.get("NumberOfPoints"))
    sizes = {"Float32": ("f", 4), "Float64": ("d", 8), "Int32": ("i", 4), "Int64": ("q", 8), "UInt8": ("B", 1),
             "UInt64": ("Q", 8)}
    for da in root.iter("DataArray"):
        name = da.get("Name") or "?"
        if da.get("format") == "appended" and blob is not None:
            off = int(da.get("offset"))
            (nbytes,) = struct.unpack_from("<Q", blob, off)
            code, size = sizes[da.get("type")]
            count = nbytes // size
            arrays[name] = list(struct.unpack_from("<%d%s" % (count, code), blob, off + 8))
        elif da.text and da.text.strip():
            arrays[name] = [float(x) for x in da.text.split()]
    return n, arrays

def check_vtu(path, n_expected):
    n, arrays = read_vtu(path)
    check(n == n_expected, f"{os.path.basename(path)}: {n} points = {n_expected} nodes")
    pts = arrays.get("Points", [])
    check(len(pts) == 3 * n, f"{os.path.basename(path)}: Points hold 3 x {n} values")
    check("damage" in arrays and len(arrays["damage"]) == n, f"{os.path.basename(path)}: damage field of {n} values")
    return n, arrays

def check_pvd(path):
    root = ET.parse(path).getroot()
    files = [d.get("file") for d in root.iter("DataSet")]
    check(len(files) > 0 and all(os.path.exists(os.path.join(os.path.dirname(path), f)) for f in files),
          f"{os.path.basename(path)}: {len(files)} data sets, all present")
    return files

# ------------------------------------------------------------ dc_test ---
d = os.path.join(out, "dc")
for f in ["stress_strain.csv", "stress_strain.png", "summary.json", "dc.csv", "dc.pvd", "dc_initial.vtu",
          "dc_onset.vtu", "dc_drop.vtu", "dc_final.vtu", "dc_peak.pvd", "dc_peak_peak.vtu", "damage_initial.png",
          "damage_onset.png", "damage_peak.png", "damage_drop.png", "damage_final.png", "softening_peak.png",
          "softening_drop.png"]:
    check(os.path.exists(os.path.join(d, f)), f"dc: {f} written")
for f in sorted(os.listdir(d)):
    if f.endswith(".png"):
        check(png_ok(os.path.join(d, f)), f"dc: {f} is a PNG")
s = json.load(open(os.path.join(d, "summary.json")))
check(s.get("status") == "completed", "dc: summary.json status completed")
for key in ["peak_tensile_stress_Pa", "axial_strain_at_peak", "nodes", "bonds", "steps", "wall_time_s", "resolution",
            "parameters"]:
    check(key in s and s[key] is not None, f"dc: summary.json has {key}")
p = s["parameters"]
for key in ["E_Pa", "sigma_u_Pa", "Gf_J_per_m2", "rho_kg_per_m3", "nu", "restitution", "friction", "wall_friction",
            "rate_m_per_s", "dt_s", "precision", "threads", "strain_max"]:
    check(key in p, f"dc: summary.json parameters has {key}")
nodes = s["nodes"]
check_pvd(os.path.join(d, "dc.pvd"))
check_pvd(os.path.join(d, "dc_peak.pvd"))
for f in ["dc_initial.vtu", "dc_onset.vtu", "dc_peak_peak.vtu", "dc_drop.vtu", "dc_final.vtu"]:
    check_vtu(os.path.join(d, f), nodes)

c = read_csv(os.path.join(d, "stress_strain.csv"))
eps, sig = c["axial_strain"], c["tensile_stress_Pa"]
check(all(b >= a - 1e-15 for a, b in zip(eps, eps[1:])), "dc: axial strain never decreases")
peak = max(sig)
ipk = sig.index(peak)
check(abs(peak - s["peak_tensile_stress_Pa"]) <= 1e-9 * peak, "dc: summary peak = CSV maximum")
check(s.get("peak_detected") is True, "dc: summary.json says the peak was detected")
check(sig[-1] < 0.9 * peak and ipk < len(sig) - 1, f"dc: a peak exists ({peak / 1e3:.2f} kPa at {100 * eps[ipk]:.2f} %, "
      f"final {sig[-1] / 1e3:.2f} kPa)")
# Linear fit of the rising branch between 15 % and 50 % of the peak.
xs = [e for e, v in zip(eps[:ipk], sig[:ipk]) if 0.15 * peak <= v <= 0.5 * peak]
ys = [v for v in sig[:ipk] if 0.15 * peak <= v <= 0.5 * peak]
if check(len(xs) >= 10, f"dc: {len(xs)} samples on the rising branch"):
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    sxy = sum((x - mx) * (y - my) for x, y in zip(xs, ys))
    syy = sum((y - my) ** 2 for y in ys)
    slope = sxy / sxx
    r2 = sxy * sxy / (sxx * syy)
    E, nu, D, h = p["E_Pa"], 0.25, s["geometry"]["diameter_m"], p["h_m"]
    sig_mid = 0.325 * peak
    P_line = sig_mid * math.pi * D / 2.0          # P' = pi D sigma_t / 2 [N/m]
    b = max(math.sqrt(4.0 * P_line * (D / 2) * (1 - nu * nu) / (math.pi * E)), h / 2)
    k_el = E / (2.0 * (1 - nu * nu) * (1.0 / 3.0 + math.log(2 * D / b)))
    check(r2 >= 0.98, f"dc: the stress rises linearly at first (R^2 = {r2:.4f} over 15-50 % of the peak)")
    check(0.7 <= slope / k_el <= 1.4, f"dc: initial slope {slope / 1e6:.3f} MPa = {slope / k_el:.2f} x the elastic "
          f"estimate {k_el / 1e6:.3f} MPa (accepted 0.7-1.4)")

# Onset of damage at the pre-crack tips.
tips = s["geometry"]["precrack_tips_m"]
delta, h = p["horizon_m"], p["h_m"]
zl, zu = s["geometry"]["lower_wall_z_m"], s["geometry"]["upper_wall_z_m"]
n0, a0 = read_vtu(os.path.join(d, "dc_initial.vtu"))
n1, a1 = read_vtu(os.path.join(d, "dc_onset.vtu"))
grown = [i for i in range(n0) if a1["damage"][i] > a0["damage"][i] + 1e-6]
if check(len(grown) > 0, f"dc: {len(grown)} nodes with new damage at the onset snapshot"):
    ok_tip = True
    worst = 0.0
    for i in grown:
        x = a1["Points"][3 * i:3 * i + 3]
        dt_ = min(math.dist((x[0], x[2]), (t[0], t[2])) for t in tips)
        dl = min(math.dist((x[0], x[2]), (0.0, zl)), math.dist((x[0], x[2]), (0.0, zu)))
        worst = max(worst, dt_)
        ok_tip = ok_tip and dt_ <= delta + h and dt_ < dl
    check(ok_tip, f"dc: new damage starts at the pre-crack tips (farthest damaged node {1e3 * worst:.1f} mm from a "
          f"tip, horizon {1e3 * delta:.1f} mm)")

# ---------------------------------------------------- crushable_stack ---
d = os.path.join(out, "stack")
for f in ["wall_force.csv", "wall_force.png", "damage_per_object.png", "summary.json", "stack.csv", "stack.pvd",
          "stack_initial.vtu", "stack_disp_10mm.vtu", "damage_disp_10mm.png", "before_crack.pvd",
          "before_crack_state.vtu", "sigma_xx_before_crack.png", "sigma_yy_before_crack.png"]:
    check(os.path.exists(os.path.join(d, f)), f"stack: {f} written")
for f in sorted(os.listdir(d)):
    if f.endswith(".png"):
        check(png_ok(os.path.join(d, f)), f"stack: {f} is a PNG")
s = json.load(open(os.path.join(d, "summary.json")))
check(s.get("status") == "completed", "stack: summary.json status completed")
check_pvd(os.path.join(d, "stack.pvd"))
check_pvd(os.path.join(d, "before_crack.pvd"))
for f in ["stack_initial.vtu", "stack_disp_10mm.vtu", "before_crack_state.vtu"]:
    n, arrays = check_vtu(os.path.join(d, f), s["nodes"])
check("stress" in arrays and len(arrays["stress"]) == 9 * s["nodes"], "stack: before_crack_state.vtu has the stress tensor")
c = read_csv(os.path.join(d, "wall_force.csv"))
for name in ["lower", "middle", "upper"]:
    check(f"broken_fraction_{name}" in c and f"core_broken_fraction_{name}" in c,
          f"stack: wall_force.csv has broken_fraction_{name} and core_broken_fraction_{name}")
check(max(c["top_wall_force_N"]) > 0, "stack: the top wall is loaded")
cr = s["crack"]
check(cr.get("first_object") in ("lower", "middle", "upper"),
      f"stack: first object to crack reported: {cr.get('first_object')} at "
      f"{cr.get('first_crack_wall_displacement_m')} m")
check(isinstance(cr.get("first_crack_wall_displacement_m"), float), "stack: with its wall displacement")
b = s["before_first_crack"]
check(b.get("wall_displacement_m") is not None and b["wall_displacement_m"] <= cr["first_crack_wall_displacement_m"],
      "stack: the stress snapshot precedes the first crack")

# ------------------------------------------------- one-file examples ---
# Tour: the lower wall moves up into the disc, so the force the disc exerts
# on it (P, along -z) grows beyond the disc's weight rho pi (D/2)^2 t g.
c = read_csv(os.path.join(out, "tour", "out", "tour", "disc.csv"))
weight = 1900.0 * math.pi * 0.025 ** 2 * 0.025 * 9.81
P = [-p for p in c["P"]]
check(P[-1] > 2 * weight and P[-1] > P[len(P) // 2],
      f"tour: the wall load grows past twice the disc's weight ({P[len(P) // 2]:.2f} N at mid-run, {P[-1]:.2f} N at "
      f"the end, weight {weight:.2f} N)")
check(os.path.exists(os.path.join(out, "tour", "out", "tour", "disc.ckpt")), "tour: checkpoint written")
# Impact: no gravity, no walls: the momentum is the sphere's all along
# (bond and contact forces come in equal and opposite pairs); the plate
# breaks and its fragments move.
c = read_csv(os.path.join(out, "impact", "impact.csv"))
pz = c["momentum_z"]
drift = max(abs(p - pz[0]) for p in pz) / abs(pz[0])
check(drift < 1e-9, f"impact: momentum conserved to {drift:.1e} (relative) through the impact")
check(c["broken_bonds"][-1] > 0 and c["contacts"][-1] > 0,
      f"impact: {c['broken_bonds'][-1]:.0f} bonds broken, {c['contacts'][-1]:.0f} contacts at the end")
log = open(os.path.join(out, "impact.log")).read()
m = re.search(r"(\d+) plate nodes faster than", log)
check(m is not None and int(m.group(1)) > 0, f"impact: fragments fly ({m.group(1) if m else '?'} plate nodes faster than v0/10)")
# Bending: a load-deflection curve with a peak (the notch tip cracks); the
# initial slope against Timoshenko is checked by the example itself.
c = read_csv(os.path.join(out, "bending", "load_deflection.csv"))
pk = max(c["load_N"])
check(pk > 0 and c["load_N"][-1] < 0.9 * pk and c["broken_bonds"][-1] > c["broken_bonds"][0],
      f"bending: the load peaks at {pk:.3f} N and falls to {c['load_N'][-1]:.3f} N as the notch cracks")
check(png_ok(os.path.join(out, "bending", "load_deflection.png")), "bending: load_deflection.png is a PNG")
# Poured spheres: gravity's work is dissipated by the contacts, the account
# closes, the packing is at rest and loose.
c = read_csv(os.path.join(out, "poured", "poured.csv"))
W, res, ke = c["gravity_work_J"][-1], c["residual_J"][-1], c["kinetic"][-1] + c["rotational_J"][-1]
check(W > 0 and abs(res) < 0.01 * W, f"poured: energy residual {res / W if W else float('nan'):.2e} of the gravity work")
check(ke < 1e-4 * W, f"poured: at rest at the end (kinetic {ke / W if W else float('nan'):.1e} of the work)")
m = re.search(r"solid fraction ([0-9.]+)", open(os.path.join(out, "poured.log")).read())
check(m is not None and 0.3 < float(m.group(1)) < 0.64, f"poured: solid fraction {m.group(1) if m else '?'}")
vtus = sorted(f for f in os.listdir(os.path.join(out, "poured")) if f.endswith(".vtu"))
check(vtus and b'Name="radius"' in open(os.path.join(out, "poured", vtus[-1]), "rb").read(),
      "poured: the VTU snapshots carry the sphere radii")
check(png_ok(os.path.join(out, "poured", "energy.png")), "poured: energy.png is a PNG")

print(f"examples: {len(failures)} check(s) failed" if failures else "examples: all output checks passed")
sys.exit(1 if failures else 0)
PY
echo "examples: smoke stage done in $((SECONDS - t0)) s"
