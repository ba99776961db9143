#!/usr/bin/env python3
"""pdem vs LAMMPS speed comparison (driver; see README.md in this directory).

Generates the LAMMPS inputs for every case into a work directory, runs
LAMMPS (`lmp`, through `mpirun -np P`), parses its timing and bond counts,
optionally runs the pdem benchmark binary on the same cases and prints a
side-by-side table. Standard library only.
"""

import argparse
import json
import math
import os
import platform
import random
import re
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))

# ---------------------------------------------------------------------------
# Case definitions (the single source of truth; README.md documents them)
# ---------------------------------------------------------------------------

STEPS = 200
DT = 1.0e-6                     # s, both cases

# Peridynamics (PMB)
PD_H = 7.8125e-4                # m, lattice spacing (= 1/1280 m)
PD_HORIZON_FACTOR = 3.0         # delta = 3 h
PD_CUT_EPS = 1.0e-9             # LAMMPS cutoff = 3h(1+1e-9): include |n|^2 = 9
PD_E = 4.5e6                    # Pa
PD_NU = 0.25                    # fixed by bond-based PMB
PD_RHO = 1900.0                 # kg/m^3
PD_S00 = 1.0                    # critical stretch: huge -> no bond ever breaks
PD_V0 = 1.0e-3                  # m/s, v_x = V0 sin(2 pi x / Lx)
PD_SIZES = [31, 48]             # nodes per side: 29,791 and 110,592 nodes
PD_FULL_FAMILY = 122            # interior family size for delta = 3h

# DEM (Hertz + Mindlin-type tangential history, Coulomb friction)
DEM_D = 7.8125e-4               # m, sphere diameter (all equal)
DEM_RHO = 1900.0                # kg/m^3
DEM_E = 4.5e6                   # Pa
DEM_NU = 0.3
DEM_MU = 0.5                    # Coulomb friction coefficient
DEM_FCC_CELLS = 20              # 20^3 cubic FCC cells * 4 = 32,000 spheres
DEM_NN = 0.998                  # nearest-neighbour distance / d (0.2 % overlap)
DEM_JITTER = 5.0e-4             # uniform jitter per coordinate, +- this * d
DEM_SEED = 20240501             # Python random.Random seed (Mersenne Twister)
DEM_MARGIN = 2.0                # box margin around the packing, in diameters
# Damping: gamma_n such that the normal contact is ~10 % of critical damping
# at 0.2 % overlap (see README); gamma_t = gamma_n / 2.
DEM_GAMMA_N = 2.0e8             # 1/(s m)  (Hertzian units)
DEM_GAMMA_T = 1.0e8             # 1/(s m)
DEM_VARIANTS = ["dem-hertz", "dem-granular"]


def pd_constants():
    delta = PD_HORIZON_FACTOR * PD_H
    bulk = PD_E / (3.0 * (1.0 - 2.0 * PD_NU))          # K = E/1.5 = 3 MPa
    c = 18.0 * bulk / (math.pi * delta ** 4)            # = 12 E / (pi delta^4)
    return {
        "h": PD_H,
        "delta": delta,
        "lammps_cutoff": delta * (1.0 + PD_CUT_EPS),
        "K": bulk,
        "c": c,
        "volume": PD_H ** 3,
        "skin": 0.1 * PD_H,
    }


def dem_constants():
    e_star = DEM_E / (2.0 * (1.0 - DEM_NU ** 2))        # identical spheres
    g = DEM_E / (2.0 * (1.0 + DEM_NU))
    g_star = g / (2.0 * (2.0 - DEM_NU))
    return {
        "E_star": e_star,
        "G": g,
        "G_star": g_star,
        "Kn": 4.0 / 3.0 * e_star,   # F_n = Kn sqrt(R_eff delta) delta
        "Kt": 8.0 * g_star,         # k_t = Kt sqrt(R_eff delta)
        "skin": 0.1 * DEM_D,
    }


def pd_bond_count(n):
    """Exact directed-bond count for an n^3 block, family |xi| <= 3h."""
    r2max = int(PD_HORIZON_FACTOR ** 2 + 0.5)
    m = int(PD_HORIZON_FACTOR)
    total = 0
    family = 0
    for a in range(-m, m + 1):
        for b in range(-m, m + 1):
            for c in range(-m, m + 1):
                if (a, b, c) == (0, 0, 0) or a * a + b * b + c * c > r2max:
                    continue
                family += 1
                total += max(n - abs(a), 0) * max(n - abs(b), 0) * max(n - abs(c), 0)
    interior = max(n - 2 * m, 0) ** 3
    return total, family, interior


# ---------------------------------------------------------------------------
# Input generation
# ---------------------------------------------------------------------------

def fill(template_name, subs):
    with open(os.path.join(HERE, template_name)) as f:
        text = f.read()
    for key, val in subs.items():
        text = text.replace("@" + key + "@", str(val))
    left = re.findall(r"@[A-Z0-9_]+@", text)
    if left:
        raise RuntimeError("unfilled placeholders in %s: %s" % (template_name, left))
    return text


def write_pd_input(workdir, n, steps):
    k = pd_constants()
    text = fill("in.pd.template", {
        "H": repr(k["h"]),
        "N": n,
        "DELTA": repr(k["lammps_cutoff"]),
        "C": repr(k["c"]),
        "S00": repr(PD_S00),
        "RHO": repr(PD_RHO),
        "VOL": repr(k["volume"]),
        "SKIN": repr(k["skin"]),
        "V0": repr(PD_V0),
        "FULLFAMILY": PD_FULL_FAMILY,
        "DT": repr(DT),
        "STEPS": steps,
    })
    path = os.path.join(workdir, "in.pd_n%d" % n)
    with open(path, "w") as f:
        f.write(text)
    return path


def dem_positions():
    """Deterministic jittered FCC packing; returns list of formatted strings."""
    rng = random.Random(DEM_SEED)
    a = math.sqrt(2.0) * DEM_NN * DEM_D           # cubic FCC cell edge
    basis = [(0.0, 0.0, 0.0), (0.5, 0.5, 0.0), (0.5, 0.0, 0.5), (0.0, 0.5, 0.5)]
    amp = DEM_JITTER * DEM_D
    out = []
    n = DEM_FCC_CELLS
    for iz in range(n):
        for iy in range(n):
            for ix in range(n):
                for bx, by, bz in basis:
                    x = (ix + bx + 0.25) * a + amp * (2.0 * rng.random() - 1.0)
                    y = (iy + by + 0.25) * a + amp * (2.0 * rng.random() - 1.0)
                    z = (iz + bz + 0.25) * a + amp * (2.0 * rng.random() - 1.0)
                    out.append(("%.10e" % x, "%.10e" % y, "%.10e" % z))
    return out, a * n


def write_dem_inputs(workdir, steps):
    pos, length = dem_positions()
    posfile = os.path.join(workdir, "dem_positions.txt")
    with open(posfile, "w") as f:
        for x, y, z in pos:
            f.write("%s %s %s\n" % (x, y, z))
    lo = -DEM_MARGIN * DEM_D
    hi = length + DEM_MARGIN * DEM_D
    datafile = os.path.join(workdir, "dem.data")
    with open(datafile, "w") as f:
        f.write("pdem benchmark DEM packing (same x y z strings as dem_positions.txt)\n\n")
        f.write("%d atoms\n1 atom types\n\n" % len(pos))
        for ax in "xyz":
            f.write("%.10e %.10e %slo %shi\n" % (lo, hi, ax, ax))
        f.write("\nAtoms # sphere\n\n")
        for i, (x, y, z) in enumerate(pos, 1):
            f.write("%d 1 %r %r %s %s %s\n" % (i, DEM_D, DEM_RHO, x, y, z))
    k = dem_constants()
    pairs = {
        "dem-hertz": (
            "pair_style      gran/hertz/history %r %r %r %r %r 1\n"
            "pair_coeff      * *" % (k["Kn"], k["Kt"], DEM_GAMMA_N, DEM_GAMMA_T, DEM_MU)),
        "dem-granular": (
            "pair_style      granular\n"
            "pair_coeff      * * hertz/material %r %r %r tangential mindlin NULL %r %r "
            "damping viscoelastic" % (DEM_E, DEM_GAMMA_N, DEM_NU,
                                      DEM_GAMMA_T / DEM_GAMMA_N, DEM_MU)),
    }
    inputs = {}
    for variant in DEM_VARIANTS:
        text = fill("in.dem.template", {
            "VARIANT": variant,
            "DATA": os.path.basename(datafile),
            "PAIR": pairs[variant],
            "SKIN": repr(k["skin"]),
            "DT": repr(DT),
            "STEPS": steps,
        })
        path = os.path.join(workdir, "in." + variant)
        with open(path, "w") as f:
            f.write(text)
        inputs[variant] = path
    return posfile, len(pos), inputs


# ---------------------------------------------------------------------------
# Running and parsing
# ---------------------------------------------------------------------------

FLOAT = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
LOOP_RE = re.compile(r"^Loop time of (%s) on (\d+) procs for (\d+) steps with (\d+) atoms"
                     % FLOAT, re.M)
PAIR_RE = re.compile(r"^Pair\s*\|\s*(%s)\s*\|\s*(%s)\s*\|\s*(%s)\s*\|" % (FLOAT, FLOAT, FLOAT),
                     re.M)
BONDS_RE = re.compile(r"total # of bonds = (\d+)")
CHECK_RE = re.compile(r"^PDEMCHECK (.*)$", re.M)
CPU_RE = re.compile(r"^(%s)%% CPU use" % FLOAT, re.M)
VERSION_RE = re.compile(r"^LAMMPS \((.*)\)", re.M)
PDEM_RE = re.compile(r"^pdem: bonds=(\d+) bond_updates_per_s=(\S+) "
                     r"particle_steps_per_s=(\S+) seconds=(\S+)\s*$", re.M)


def mpirun_prefix(procs, mpirun):
    cmd = [mpirun, "-np", str(procs)]
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        cmd.append("--allow-run-as-root")
    return cmd


def busy_cores(window=0.5):
    """CPU cores busy (any process) during `window` seconds, from /proc/stat."""
    def sample():
        with open("/proc/stat") as f:
            vals = [int(v) for v in f.readline().split()[1:]]
        return sum(vals), vals[3] + (vals[4] if len(vals) > 4 else 0)
    try:
        t0, i0 = sample()
        time.sleep(window)
        t1, i1 = sample()
    except (OSError, ValueError, IndexError):
        return float("nan")
    if t1 == t0:
        return 0.0
    return (1.0 - (i1 - i0) / float(t1 - t0)) * (os.cpu_count() or 1)


def wait_for_idle(max_wait, threshold=0.25):
    """Block until < threshold cores are busy (1 s samples) or max_wait s passed.
    Returns the last busy-core sample."""
    t0 = time.time()
    while True:
        b = busy_cores(1.0)
        if b < threshold or time.time() - t0 >= max_wait:
            return b


def run_lammps(lmp, mpirun, infile, procs, tag, workdir, rep=0, wait_idle=0.0):
    log = os.path.join(workdir, "log.%s.np%d.r%d" % (tag, procs, rep))
    cmd = mpirun_prefix(procs, mpirun) + [lmp, "-in", os.path.basename(infile),
                                          "-log", os.path.basename(log), "-screen", "none",
                                          "-nocite"]
    env = dict(os.environ, OMP_NUM_THREADS="1")
    load0 = wait_for_idle(wait_idle) if wait_idle > 0 else busy_cores()
    t0 = time.time()
    proc = subprocess.run(cmd, cwd=workdir, env=env, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, universal_newlines=True)
    wall = time.time() - t0
    text = open(log).read() if os.path.exists(log) else ""
    if proc.returncode != 0 or "ERROR" in text:
        sys.stderr.write(proc.stdout + "\n" + text[-3000:])
        raise RuntimeError("LAMMPS failed: %s (see %s)" % (" ".join(cmd), log))
    loops = LOOP_RE.findall(text)
    pairs = PAIR_RE.findall(text)
    if not loops or not pairs:
        raise RuntimeError("could not parse LAMMPS timing in " + log)
    loop_time, nprocs, nsteps, natoms = loops[-1]
    res = {
        "log": log,
        "busy_cores_before": load0,
        "cpu_use_pct": float(CPU_RE.findall(text)[-1]) if CPU_RE.findall(text) else None,
        "wall_s": wall,
        "loop_s": float(loop_time),
        "procs": int(nprocs),
        "steps": int(nsteps),
        "atoms": int(natoms),
        "pair_min_s": float(pairs[-1][0]),
        "pair_avg_s": float(pairs[-1][1]),
        "pair_max_s": float(pairs[-1][2]),
    }
    m = VERSION_RE.search(text)
    res["version"] = m.group(1) if m else "?"
    b = BONDS_RE.findall(text)
    if b:
        res["bonds"] = int(b[0])
    for line in CHECK_RE.findall(text):
        for item in line.split():
            key, _, val = item.partition("=")
            res[key] = int(val)
    return res


def run_pdem(pdem, args, threads, repeat, wait_idle=0.0):
    """Run pdem `repeat` times, keep the run with the smallest seconds."""
    best = None
    for _ in range(repeat):
        if wait_idle > 0:
            wait_for_idle(wait_idle)
        q = run_pdem_once(pdem, args, threads)
        if best is None or q["seconds"] < best["seconds"]:
            best = q
    return best


def run_pdem_once(pdem, args, threads):
    cmd = pdem.split() + args + ["--threads", str(threads)]
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          universal_newlines=True)
    if proc.returncode != 0:
        sys.stderr.write(proc.stdout + proc.stderr)
        raise RuntimeError("pdem failed: " + " ".join(cmd))
    m = PDEM_RE.findall(proc.stdout)
    if not m:
        sys.stderr.write(proc.stdout)
        raise RuntimeError("no 'pdem: bonds=... seconds=...' line from: " + " ".join(cmd))
    bonds, bups, psps, secs = m[-1]
    return {"cmd": " ".join(cmd), "bonds": int(bonds), "bond_updates_per_s": float(bups),
            "particle_steps_per_s": float(psps), "seconds": float(secs)}


def fmt(x):
    return "-" if x is None else "%.3e" % x


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--work", default="build/compare_lammps",
                    help="work directory for inputs, logs, results (default %(default)s)")
    ap.add_argument("--pdem", default=os.environ.get("PDEM_BIN"),
                    help="pdem benchmark command (default: $PDEM_BIN); omitted -> LAMMPS only")
    ap.add_argument("--lmp", default=os.environ.get("LMP", "lmp"))
    ap.add_argument("--mpirun", default=os.environ.get("MPIRUN", "mpirun"))
    ap.add_argument("--procs", default="1,2", help="comma list of MPI ranks / pdem threads")
    ap.add_argument("--sizes", default=",".join(map(str, PD_SIZES)),
                    help="comma list of PD nodes per side (default %(default)s)")
    ap.add_argument("--cases", default="pd," + ",".join(DEM_VARIANTS),
                    help="comma list from: pd,dem-hertz,dem-granular")
    ap.add_argument("--steps", type=int, default=STEPS)
    ap.add_argument("--repeat", type=int, default=2,
                    help="runs per case; the fastest (smallest loop time) is kept "
                         "(default %(default)s)")
    ap.add_argument("--wait-idle", type=float, default=0.0, metavar="SECONDS",
                    help="before each run wait (up to SECONDS) until fewer than 0.25 "
                         "cores are busy; for shared machines (default 0: don't wait)")
    ap.add_argument("--generate-only", action="store_true",
                    help="write inputs and the DEM positions file, run nothing")
    a = ap.parse_args()

    procs = [int(p) for p in a.procs.split(",") if p]
    sizes = [int(s) for s in a.sizes.split(",") if s]
    cases = [c for c in a.cases.split(",") if c]
    for c in cases:
        if c not in ["pd"] + DEM_VARIANTS:
            ap.error("unknown case " + c)
    workdir = os.path.abspath(a.work)
    os.makedirs(workdir, exist_ok=True)

    pd_inputs = {n: write_pd_input(workdir, n, a.steps) for n in sizes} if "pd" in cases else {}
    posfile, ndem, dem_inputs = write_dem_inputs(workdir, a.steps)
    print("work dir: %s" % workdir)
    print("DEM positions file: %s (%d spheres)" % (posfile, ndem))
    if a.generate_only:
        return 0
    if shutil.which(a.lmp) is None:
        sys.exit("LAMMPS binary '%s' not found" % a.lmp)

    rows = []
    version = None
    t_start = time.time()
    pdem_cache = {}
    for case in cases:
        items = sizes if case == "pd" else [None]
        for n in items:
            for p in procs:
                if case == "pd":
                    infile, tag = pd_inputs[n], "pd_n%d" % n
                else:
                    infile, tag = dem_inputs[case], case
                r = None
                for rep in range(a.repeat):
                    q = run_lammps(a.lmp, a.mpirun, infile, p, tag, workdir, rep,
                                   a.wait_idle)
                    if r is None or q["loop_s"] < r["loop_s"]:
                        r = q
                version = r["version"]
                row = {"case": case, "procs": p, "lammps": r}
                if case == "pd":
                    exp_bonds, family, exp_interior = pd_bond_count(n)
                    row.update(size="%d^3=%d" % (n, n ** 3), nodes_per_side=n,
                               expected_bonds=exp_bonds, expected_interior=exp_interior)
                    work = r["bonds"] * r["steps"]
                    row["rate_loop"] = work / r["loop_s"]
                    row["rate_pair"] = work / r["pair_avg_s"]
                    ok = (r["bonds"] == exp_bonds and r.get("coord_sum") == exp_bonds
                          and r.get("full_family_nodes") == exp_interior)
                    row["lammps_count_check"] = "OK" if ok else "MISMATCH"
                else:
                    row.update(size="%d" % r["atoms"])
                    work = r["atoms"] * r["steps"]
                    row["rate_loop"] = work / r["loop_s"]
                    row["rate_pair"] = work / r["pair_avg_s"]
                if a.pdem:
                    if case == "pd":
                        key = ("pd", n, p)
                        pargs = ["--case", "pd", "--nodes-per-side", str(n),
                                 "--steps", str(a.steps)]
                    else:
                        key = ("dem", p)
                        pargs = ["--case", "dem", "--positions", posfile,
                                 "--steps", str(a.steps)]
                    if key not in pdem_cache:
                        pdem_cache[key] = run_pdem(a.pdem, pargs, p, a.repeat,
                                                   a.wait_idle)
                    q = pdem_cache[key]
                    row["pdem"] = q
                    row["pdem_rate"] = (q["bond_updates_per_s"] if case == "pd"
                                        else q["particle_steps_per_s"])
                    row["ratio"] = row["pdem_rate"] / row["rate_loop"]
                    if case == "pd":
                        row["bond_check"] = "OK" if q["bonds"] == r["bonds"] else "MISMATCH"
                    else:
                        row["bond_check"] = "n/a"
                rows.append(row)
                print("  done %-12s %-14s np=%d  loop %.3f s  pair %.3f s  (best of %d; "
                      "%s%% CPU use; %.2f cores busy just before)" % (
                          case, row["size"], p, r["loop_s"], r["pair_avg_s"], a.repeat,
                          r["cpu_use_pct"], r["busy_cores_before"]), flush=True)

    total = time.time() - t_start
    cpu = "?"
    try:
        for line in subprocess.run(["lscpu"], stdout=subprocess.PIPE,
                                   universal_newlines=True).stdout.splitlines():
            if line.startswith("Model name:"):
                cpu = line.split(":", 1)[1].strip()
    except OSError:
        pass

    print()
    print("LAMMPS %s, %s, %d logical CPUs, %s" % (version, cpu, os.cpu_count() or 0,
                                                  platform.platform()))
    print("steps=%d dt=%g s; rate units: pd = directed bond updates/s, "
          "dem = particle-steps/s" % (a.steps, DT))
    print("LAMMPS(loop) = work / 'Loop time'; LAMMPS(pair) = work / avg Pair time; "
          "ratio = pdem / LAMMPS(loop)")
    hdr = ("%-12s %-14s %5s %12s %12s %12s %12s %5s %9s %7s %9s"
           % ("case", "size", "procs", "bonds", "LMP(loop)", "LMP(pair)", "LMP/core",
              "cpu%", "pdem", "ratio", "bonds?"))
    print(hdr)
    print("-" * len(hdr))
    for row in rows:
        r = row["lammps"]
        bonds = r.get("bonds")
        check = row.get("bond_check", "-")
        if row["case"] == "pd" and row["lammps_count_check"] != "OK":
            check = "LMP-MISMATCH"
        print("%-12s %-14s %5d %12s %12s %12s %12s %5s %9s %7s %9s" % (
            row["case"], row["size"], row["procs"], "-" if bonds is None else bonds,
            fmt(row["rate_loop"]), fmt(row["rate_pair"]), fmt(row["rate_loop"] / row["procs"]),
            "-" if r["cpu_use_pct"] is None else "%.0f" % r["cpu_use_pct"],
            "-" if "pdem_rate" not in row else "%.2e" % row["pdem_rate"],
            "-" if "ratio" not in row else "%.2f" % row["ratio"], check))
    print()
    for row in rows:
        if row["case"] == "pd" and row["procs"] == procs[0]:
            r = row["lammps"]
            print("pd n=%d: LAMMPS directed bonds=%d (expected %d), coord/atom sum=%s, "
                  "nodes with %d bonds=%s (expected %d) -> %s" % (
                      row["nodes_per_side"], r["bonds"], row["expected_bonds"],
                      r.get("coord_sum"), PD_FULL_FAMILY, r.get("full_family_nodes"),
                      row["expected_interior"], row["lammps_count_check"]))
        if row["case"] != "pd" and row["procs"] == procs[0]:
            print("%s: %d spheres, contacts at step 0 (sum of contact/atom, i.e. 2x pairs)=%s"
                  % (row["case"], row["lammps"]["atoms"], row["lammps"].get("contact_sum")))
    busy = [row for row in rows if row["lammps"]["busy_cores_before"] > 0.25
            or (row["lammps"]["cpu_use_pct"] or 100.0) < 95.0]
    if busy:
        print("WARNING: in %d of %d rows other processes were using the CPUs (>0.25 core "
              "busy just before the kept run, or LAMMPS reported < 95%% CPU use): those "
              "rates are probably low. Re-run on an idle machine." % (len(busy), len(rows)))
    print("total benchmark time %.1f s" % total)

    with open(os.path.join(workdir, "results.json"), "w") as f:
        json.dump({"lammps_version": version, "cpu": cpu, "steps": a.steps, "dt": DT,
                   "pd": pd_constants(), "dem": dem_constants(), "rows": rows}, f, indent=1)
    print("results: %s" % os.path.join(workdir, "results.json"))
    bad = [r for r in rows if r.get("bond_check") == "MISMATCH"
           or r.get("lammps_count_check") == "MISMATCH"]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
