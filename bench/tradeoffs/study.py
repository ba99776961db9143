#!/usr/bin/env python3
"""The accuracy-cost frontier of the DC test (issue 5, section 2).

Runs examples/paper/dc_test over the knobs a user can turn -- resolution, time
step, loading rate, precision, micromodulus calibration and corrections,
quasi-static acceleration (local damping, adaptive dynamic relaxation) --
one at a time around a base setting and in the combinations that matter,
and tabulates for each run: peak tensile stress, axial strain at the peak,
the error of each against the reference run (the finest affordable), the
initial slope, wall time, CPU time and peak memory.

python3 standard library only. Each run goes to RUNS/<id>/ (the driver's
outputs plus study.json: command, binary, timings, load); a run whose
study.json matches its command is not run again (--force reruns).

    python3 bench/tradeoffs/study.py --list
    python3 bench/tradeoffs/study.py --only ref          # the reference (long)
    python3 bench/tradeoffs/study.py --group res,rate    # some groups
    python3 bench/tradeoffs/study.py                     # everything not yet run
    python3 bench/tradeoffs/study.py --table-only        # CSV, table, plot from what exists

Outputs: --results (CSV of every completed run), --markdown (the table),
--plot (error against CPU time, PNG via gnuplot).

Timing: wall time from the parent; CPU time (user + system, dc_test and the
gnuplot processes it starts) and the tree's max RSS from wait4; the peak
resident memory of dc_test itself from /proc/<pid>/status VmHWM, polled.
The 1-minute load average is sampled before, during and after each run:
on a shared machine the wall time depends on it, the CPU time much less.
"""

import argparse
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import time
from datetime import datetime, timezone

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))

# The base setting of the one-at-a-time sweeps: coarse enough that a run is
# about a minute of CPU, fine enough that the curve has a clear peak.
BASE = {
    "resolution": 24,
    "rate": 0.01,
    "dt-safety": 0.8,
    "precision": "double",
    "calibration": "continuum",
    "partial-volume": "off",
    "surface-correction": "off",
    "integrator": "verlet",
    "damping": 0.0,
    "softening-rule": "paper",  # the drivers' default; --rule energy-equivalent runs the other
    "strain-max": 0.032,  # paper's rule: the peak is near 2 %, the stress is down by 2.8 %; the paper's last
                          # snapshot strain is 2.96 % (energy-equivalent rule: use 0.045)
    "threads": 1,         # on 2 shared cores, 2 OpenMP threads ran 8x slower than 1
}

# Option order on the command line and the CSV's knob columns.
KNOBS = ["resolution", "rate", "dt-safety", "precision", "calibration", "softening-rule", "partial-volume",
         "surface-correction", "integrator", "damping", "strain-max", "threads"]


def run(id_, group, note="", **over):
    o = dict(BASE)
    for k, v in over.items():
        o[k.replace("_", "-")] = v
    return {"id": id_, "group": group, "note": note, "opts": o}


def grid():
    g = []
    # The reference: the finest resolution affordable here, at a rate the
    # rate sweep shows converged (see docs/tradeoffs.md).
    g.append(run("ref", "ref", "reference: the paper's resolution", resolution=64))
    # Resolution (the paper's is 64, the reference).
    for n in (12, 16, 24, 32, 40, 48, 56):
        g.append(run(f"res{n}", "res", f"resolution {n}", resolution=n))
    # Loading rate, the paper's 0.001 m/s and faster, at two resolutions.
    for r in (0.001, 0.003, 0.03, 0.1):
        g.append(run(f"rate16_{r:g}", "rate", f"rate {r:g} m/s at N=16", resolution=16, rate=r))
    for r in (0.003, 0.03, 0.1):
        g.append(run(f"rate24_{r:g}", "rate", f"rate {r:g} m/s", rate=r))
    g.append(run("rate24_0.001", "rate-slow", "rate 0.001 m/s (the paper's)", rate=0.001))
    # At the default resolution; the stress is down to zero by 2.2 % (N = 40).
    g.append(run("rate40_0.001", "rate-slow", "rate 0.001 m/s (the paper's) at N=40", resolution=40, rate=0.001,
                 **{"strain-max": 0.025}))
    # Time step as a fraction of the stable estimate (at N=16: 0.3 costs 2.7x
    # the base's CPU), and the largest one at N=24 as a check.
    for f in (0.3, 0.6, 0.9):
        g.append(run(f"dt16_{f:g}", "dt", f"dt = {f:g} x stable at N=16", resolution=16, **{"dt-safety": f}))
    g.append(run("dt24_0.9", "dt", "dt = 0.9 x stable", **{"dt-safety": 0.9}))
    # Precision.
    g.append(run("float24", "precision", "float", precision="float"))
    g.append(run("float16_0.001", "precision", "float at N=16, 0.001 m/s (36k+ steps)", resolution=16,
                 rate=0.001, precision="float"))
    # Micromodulus calibration and corrections, at two resolutions (each
    # changes the model; the pair shows whether it changes the convergence).
    for n in (16, 24):
        g.append(run(f"lattice{n}", "model", f"lattice calibration N={n}", resolution=n, calibration="lattice"))
        g.append(run(f"pv{n}", "model", f"partial volume N={n}", resolution=n, **{"partial-volume": "on"}))
        g.append(run(f"sc{n}", "model", f"surface correction N={n}", resolution=n, **{"surface-correction": "on"}))
        g.append(run(f"pvsc{n}", "model", f"partial volume + surface correction N={n}", resolution=n,
                     **{"partial-volume": "on", "surface-correction": "on"}))
    g.append(run("pvsc32", "model", "partial volume + surface correction N=32", resolution=32,
                 **{"partial-volume": "on", "surface-correction": "on"}))
    # Quasi-static acceleration: local damping and ADR at fast rates.
    for r in (0.03, 0.1):
        for a in (0.1, 0.3, 0.7):
            g.append(run(f"damp{a:g}_{r:g}", "damping", f"local damping {a:g} at {r:g} m/s", rate=r, damping=a))
    for r in (0.01, 0.03, 0.1):
        g.append(run(f"adr_{r:g}", "adr", f"ADR, wall increment rate x dt, {r:g} m/s", rate=r, integrator="adr"))
    # Combinations.
    g += combos()
    return g


def combos():
    return [
        run("c32_0.03", "combo", "N=32 at 0.03 m/s", resolution=32, rate=0.03),
        run("c40_0.03", "combo", "N=40 at 0.03 m/s", resolution=40, rate=0.03),
        run("c32_0.03_f", "combo", "N=32 at 0.03 m/s, float", resolution=32, rate=0.03, precision="float"),
        run("c16_0.1_f", "combo", "N=16 at 0.1 m/s, float, dt 0.9", resolution=16, rate=0.1, precision="float",
            **{"dt-safety": 0.9}),
        run("c24_0.03_f", "combo", "N=24 at 0.03 m/s, float, dt 0.9", rate=0.03, precision="float",
            **{"dt-safety": 0.9}),
        run("c40_0.03_f", "combo", "N=40 at 0.03 m/s, float, dt 0.9", resolution=40, rate=0.03, precision="float",
            **{"dt-safety": 0.9}),
    ]


def command(dc_test, spec, out):
    cmd = [dc_test]
    for k in KNOBS:
        cmd += [f"--{k}", f"{spec['opts'][k]:g}" if isinstance(spec["opts"][k], float) else str(spec["opts"][k])]
    cmd += ["--out", out]
    return cmd


def git_commit():
    try:
        return subprocess.run(["git", "-C", REPO, "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""


def binary_commit(dc_test):
    """The commit the binary was built from: a COMMIT file at its source root
    (written by whoever exported the tree), else the repository's HEAD."""
    d = os.path.dirname(os.path.abspath(dc_test))
    for _ in range(4):
        d = os.path.dirname(d)
        f = os.path.join(d, "COMMIT")
        if os.path.isfile(f):
            return open(f).read().strip()
    return git_commit()


def vm_hwm_kb(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return None


def execute(spec, args):
    out = os.path.join(args.runs, spec["id"])
    cmd = command(args.dc_test, spec, out)
    meta_file = os.path.join(out, "study.json")
    if not args.force and os.path.isfile(meta_file):
        meta = json.load(open(meta_file))
        if meta.get("command") == cmd and meta.get("returncode") == 0:
            print(f"[{spec['id']}] done before ({meta['cpu_s']:.1f} s CPU), skipped", flush=True)
            return
    if os.path.isdir(out):
        shutil.rmtree(out)
    os.makedirs(out)
    print(f"[{spec['id']}] {' '.join(cmd)}", flush=True)
    load0 = os.getloadavg()[0]
    started = datetime.now(timezone.utc).isoformat(timespec="seconds")
    t0 = time.monotonic()
    with open(os.path.join(out, "stdout.log"), "w") as log:
        p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
        hwm, loads = 0, []
        status = None
        next_load = t0
        while status is None:
            h = vm_hwm_kb(p.pid)
            if h is not None:
                hwm = max(hwm, h)
            if time.monotonic() >= next_load:
                loads.append(os.getloadavg()[0])
                next_load += 10.0
            pid, st, ru = os.wait4(p.pid, os.WNOHANG)
            if pid == p.pid:
                status, rusage = st, ru
                break
            time.sleep(0.2)
        p.returncode = os.waitstatus_to_exitcode(status)
    wall = time.monotonic() - t0
    meta = {
        "id": spec["id"], "group": spec["group"], "note": spec["note"], "opts": spec["opts"], "command": cmd,
        "binary_commit": binary_commit(args.dc_test), "started_utc": started, "returncode": p.returncode,
        "wall_s": wall, "cpu_s": rusage.ru_utime + rusage.ru_stime, "user_s": rusage.ru_utime,
        "sys_s": rusage.ru_stime, "rss_peak_kb": hwm, "tree_maxrss_kb": rusage.ru_maxrss,
        "load_start": load0, "load_end": os.getloadavg()[0],
        "load_mean": sum(loads) / len(loads) if loads else load0, "cpus": os.cpu_count(),
    }
    with open(meta_file, "w") as f:
        json.dump(meta, f, indent=1)
    ok = "ok" if p.returncode == 0 else f"FAILED rc={p.returncode} (see {out}/stdout.log)"
    print(f"[{spec['id']}] {ok}: {wall:.1f} s wall, {meta['cpu_s']:.1f} s CPU, load {load0:.1f}->"
          f"{meta['load_end']:.1f}, {hwm / 1024:.0f} MB", flush=True)


# ----------------------------------------------------------------- analysis

def read_curve(path):
    eps, sig = [], []
    with open(path) as f:
        for r in csv.DictReader(f):
            eps.append(float(r["axial_strain"]))
            sig.append(float(r["tensile_stress_Pa"]))
    return eps, sig


def analyse(out):
    """Peak, strain at peak, initial slope and whether the curve has a real
    peak (the stress falls below 80 % of it before the end)."""
    eps, sig = read_curve(os.path.join(out, "stress_strain.csv"))
    k = max(range(len(sig)), key=lambda i: sig[i])
    peak, at = sig[k], eps[k]
    dropped = min(sig[k:]) < 0.8 * peak
    # Initial slope: a least-squares line through the rising branch between
    # 15 % and 50 % of the peak (as .ci/examples.sh; under the paper's rule
    # the peak comes near 2 %, so a fixed strain window would take in the
    # bend before it).
    xs = [e for e, s in zip(eps[:k], sig[:k]) if 0.15 * peak <= s <= 0.5 * peak]
    ys = [s for s in sig[:k] if 0.15 * peak <= s <= 0.5 * peak]
    slope = math.nan
    if len(xs) > 2:
        mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
        sxx = sum((x - mx) ** 2 for x in xs)
        slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else math.nan
    # Noise: RMS of the stress about a running mean of 2 % of the records, over 0.5-2.0 %.
    w = max(3, len(sig) // 50)
    res = []
    for i in range(len(sig)):
        if 0.005 <= eps[i] <= 0.020:
            lo, hi = max(0, i - w // 2), min(len(sig), i + w // 2 + 1)
            res.append(sig[i] - sum(sig[lo:hi]) / (hi - lo))
    noise = math.sqrt(sum(r * r for r in res) / len(res)) if res else math.nan
    return {"peak_Pa": peak, "strain_at_peak": at, "has_peak": dropped, "slope_Pa": slope, "noise_Pa": noise}


def collect(args, specs):
    rows = []
    known = {s["id"]: s for s in specs}
    ids = sorted(os.listdir(args.runs)) if os.path.isdir(args.runs) else []
    order = {s["id"]: i for i, s in enumerate(specs)}
    ids.sort(key=lambda i: order.get(i, 10 ** 6))
    for id_ in ids:
        out = os.path.join(args.runs, id_)
        mf, sf = os.path.join(out, "study.json"), os.path.join(out, "summary.json")
        if not (os.path.isfile(mf) and os.path.isfile(sf)):
            continue
        meta, summ = json.load(open(mf)), json.load(open(sf))
        if meta.get("returncode") != 0 or summ.get("status") != "completed":
            continue
        if id_ in known and meta["command"][1:] != command(args.dc_test, known[id_], out)[1:]:
            print(f"note: {id_} was run with other options than the grid's now; kept as run", file=sys.stderr)
        a = analyse(out)
        p = summ["parameters"]
        rows.append({
            "id": id_, "group": meta["group"], "note": meta["note"],
            "resolution": summ["resolution"], "rate_m_per_s": p["rate_m_per_s"],
            "dt_safety": round(p["dt_safety"], 6), "precision": p["precision"], "calibration": p["calibration"],
            "softening_rule": p.get("softening_rule", "energy-equivalent"),
            "partial_volume": p.get("partial_volume", False), "surface_correction": p.get("surface_correction", False),
            "integrator": p.get("integrator", "velocity-verlet"), "damping": p.get("damping", 0.0),
            "strain_max": p["strain_max"], "threads": p["threads"],
            "nodes": summ["nodes"], "bonds": summ["bonds"], "steps": summ["steps"], "dt_s": p["dt_s"],
            "peak_kPa": a["peak_Pa"] / 1e3, "strain_at_peak_pct": 100 * a["strain_at_peak"],
            "has_peak": a["has_peak"], "slope_kPa_per_pct": a["slope_Pa"] / 1e5, "noise_kPa": a["noise_Pa"] / 1e3,
            "summary_peak_kPa": summ["peak_tensile_stress_kPa"],
            "wall_s": meta["wall_s"], "cpu_s": meta["cpu_s"], "driver_wall_s": summ["wall_time_s"],
            "cpu_share": meta["cpu_s"] / meta["wall_s"] if meta["wall_s"] > 0 else math.nan,
            "rss_MB": meta["rss_peak_kb"] / 1024, "tree_maxrss_MB": meta["tree_maxrss_kb"] / 1024,
            "load_start": meta["load_start"], "load_mean": meta["load_mean"], "load_end": meta["load_end"],
            "started_utc": meta["started_utc"], "binary_commit": meta["binary_commit"],
            "command": " ".join(meta["command"]),
        })
    ref = next((r for r in rows if r["id"] == args.reference), None)
    # The knob's own effect: against the run at the same resolution with
    # every other knob at the base setting (0.01 m/s, 0.8, double, ...).
    def base_key(r, resolution):
        return (resolution, r["strain_max"])
    bases = {}
    for r in rows:
        if (r["rate_m_per_s"] == BASE["rate"] and r["dt_safety"] == BASE["dt-safety"] and r["precision"] == "double"
                and r["calibration"] == "continuum" and not r["partial_volume"] and not r["surface_correction"]
                and r["integrator"] == "velocity-verlet" and not r["damping"]):
            bases.setdefault(base_key(r, r["resolution"]), r)
    for r in rows:
        b = bases.get(base_key(r, r["resolution"]))
        r["base_id"] = b["id"] if b else ""
        for key, col in (("peak_kPa", "peak_vs_base_pct"), ("strain_at_peak_pct", "strain_vs_base_pct"),
                         ("slope_kPa_per_pct", "slope_vs_base_pct")):
            r[col] = 100 * (r[key] / b[key] - 1) if b else math.nan
    for r in rows:
        for key, col in (("peak_kPa", "peak_err_pct"), ("strain_at_peak_pct", "strain_err_pct"),
                         ("slope_kPa_per_pct", "slope_err_pct")):
            r[col] = 100 * (r[key] / ref[key] - 1) if ref else math.nan
    return rows, ref


def fmt(v, spec):
    if isinstance(v, float) and math.isnan(v):
        return "-"
    return format(v, spec)


def write_csv(rows, path):
    if not rows:
        return
    cols = ["id", "group", "note", "resolution", "rate_m_per_s", "dt_safety", "precision", "calibration",
            "softening_rule",
            "partial_volume", "surface_correction", "integrator", "damping", "strain_max", "threads", "nodes",
            "bonds", "steps", "dt_s", "peak_kPa", "peak_err_pct", "strain_at_peak_pct", "strain_err_pct",
            "has_peak", "slope_kPa_per_pct", "slope_err_pct", "noise_kPa", "base_id", "peak_vs_base_pct",
            "strain_vs_base_pct", "slope_vs_base_pct", "summary_peak_kPa", "wall_s", "cpu_s",
            "driver_wall_s", "cpu_share", "rss_MB", "tree_maxrss_MB", "load_start", "load_mean", "load_end",
            "started_utc", "binary_commit", "command"]
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k]) for k in cols})


def knob_text(r):
    parts = []
    if r["calibration"] != "continuum":
        parts.append(r["calibration"])
    if r["partial_volume"]:
        parts.append("PV")
    if r["surface_correction"]:
        parts.append("SC")
    if r["integrator"] == "adaptive-dynamic-relaxation":
        parts.append("ADR")
    if r["damping"]:
        parts.append(f"damp {r['damping']:g}")
    return ", ".join(parts) or "-"


def markdown(rows):
    lines = ["| run | N | rate m/s | dt/dt_c | prec | model / integrator | peak kPa | err % | strain at peak % | "
             "err % | slope err % | peak vs same-N base % | strain vs base % | CPU s | wall s | load | RSS MB |",
             "|---|---:|---:|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        peak = fmt(r["peak_kPa"], ".2f") + ("" if r["has_peak"] else " (no drop)")
        lines.append(
            f"| {r['id']} | {r['resolution']} | {r['rate_m_per_s']:g} | {r['dt_safety']:g} | {r['precision']} | "
            f"{knob_text(r)} | {peak} | {fmt(r['peak_err_pct'], '+.1f')} | {fmt(r['strain_at_peak_pct'], '.2f')} | "
            f"{fmt(r['strain_err_pct'], '+.1f')} | {fmt(r['slope_err_pct'], '+.1f')} | "
            f"{'' if r['base_id'] == r['id'] else fmt(r['peak_vs_base_pct'], '+.2f')} | "
            f"{'' if r['base_id'] == r['id'] else fmt(r['strain_vs_base_pct'], '+.2f')} | {r['cpu_s']:.0f} | "
            f"{r['wall_s']:.0f} | {r['load_mean']:.1f} | {r['rss_MB']:.0f} |")
    return "\n".join(lines) + "\n"


GROUP_STYLE = [  # group, gnuplot point type, colour, legend
    ("res", 7, "#1f77b4", "resolution N (rate 0.01)"),
    ("rate", 5, "#d62728", "loading rate (N=16, 24)"),
    ("rate-slow", 5, "#d62728", None),
    ("dt", 9, "#2ca02c", "time step fraction"),
    ("precision", 11, "#9467bd", "float"),
    ("model", 13, "#8c564b", "calibration / corrections"),
    ("damping", 3, "#e377c2", "local damping"),
    ("adr", 2, "#7f7f7f", "ADR"),
    ("combo", 15, "#ff7f0e", "combinations"),
]


def plot(rows, ref, png):
    """Four panels against CPU time: the error of the peak stress and of the
    strain at peak against the reference (top), and the change each knob
    makes against the same-resolution base run (bottom)."""
    if not ref or not shutil.which("gnuplot"):
        print("no reference run or no gnuplot: plot skipped", file=sys.stderr)
        return
    work = os.path.join(os.path.dirname(os.path.abspath(png)), ".plot")
    os.makedirs(work, exist_ok=True)
    cols = {"peak_err_pct": 2, "strain_err_pct": 3, "peak_vs_base_pct": 4, "strain_vs_base_pct": 5}
    plots = {c: [] for c in cols}
    for group, pt, colour, title in GROUP_STYLE:
        sel = [r for r in rows if r["group"] == group]
        if not sel:
            continue
        dat = os.path.join(work, f"{group}.dat")
        with open(dat, "w") as f:
            for r in sel:
                vals = []
                for c in cols:
                    v = r[c]
                    vals.append("NaN" if (math.isnan(v) or r["base_id"] == r["id"] and "base" in c)
                                else f"{max(abs(v), 0.01):.6g}")
                f.write(f"{r['cpu_s']:.6g} {' '.join(vals)} {r['id']}\n")
        for c, k in cols.items():
            t = f"title '{title}'" if title and c == "strain_vs_base_pct" else "notitle"
            plots[c].append(f"'{dat}' using 1:{k} with points pt {pt} ps 1.6 lc rgb '{colour}' {t}")
            plots[c].append(f"'{dat}' using 1:{k}:{len(cols) + 2} with labels offset 0,0.7 font ',7' "
                            f"tc rgb '{colour}' notitle")
    ylabels = {"peak_err_pct": "|peak tensile stress - reference| [%]",
               "strain_err_pct": "|strain at peak - reference| [%]",
               "peak_vs_base_pct": "|peak stress - same-N base run| [%]",
               "strain_vs_base_pct": "|strain at peak - same-N base run| [%]"}
    gp = os.path.join(work, "tradeoffs.gp")
    with open(gp, "w") as f:
        f.write(f"""set terminal pngcairo noenhanced size 1600,1150 font ',10'
set output '{png}'
set multiplot layout 2,2 title "DC test: error against cost. Reference: N = {ref['resolution']}, {ref['rate_m_per_s']:g} m/s, \
{ref['peak_kPa']:.2f} kPa at {ref['strain_at_peak_pct']:.2f} % ({ref['cpu_s']:.0f} CPU s). Bottom: each knob's own effect, \
against the run at the same resolution with the base knobs (0.01 m/s, dt 0.8, double, continuum, Verlet); \
values below 0.01 % drawn at 0.01 %"
set logscale xy
set grid
set xlabel 'CPU time of the run [s], 1 thread (log)'
set yrange [0.01:100]
set format y '%g'
set key off
""")
        for c in cols:
            if c == "strain_vs_base_pct":
                f.write("set key top right font ',9' box opaque\n")
            f.write(f"set ylabel '{ylabels[c]}'\nplot {', '.join(plots[c])}\n")
        f.write("unset multiplot\n")
    subprocess.run(["gnuplot", gp], check=True)
    print(f"plot: {png}")


CURVE_PANELS = [  # title, run ids
    ("resolution (0.01 m/s)", ["res12", "res16", "res24", "res32", "res40", "res48", "res56", "ref"]),
    ("N = 24: loading rate, local damping, ADR", ["rate24_0.001", "rate24_0.003", "res24", "rate24_0.03", "rate24_0.1",
                                                  "damp0.3_0.1", "adr_0.01", "adr_0.03"]),
]


def plot_curves(args, png):
    """Stress-strain curves of selected runs (the ones that exist), for the doc."""
    if not shutil.which("gnuplot"):
        return
    panels = []
    for title, ids in CURVE_PANELS:
        items = []
        for id_ in ids:
            f = os.path.join(args.runs, id_, "stress_strain.csv")
            meta = os.path.join(args.runs, id_, "study.json")
            if os.path.isfile(f) and os.path.isfile(meta):
                o = json.load(open(meta))["opts"]
                label = f"{id_}: N={o['resolution']}, {o['rate']:g} m/s"
                if o["integrator"] == "adr":
                    label += ", ADR"
                if o["damping"]:
                    label += f", damping {o['damping']:g}"
                items.append(f"'{f}' using (100*column('axial_strain')):(column('tensile_stress_Pa')/1e3) "
                             f"with lines lw 1.5 title '{label}'")
        if items:
            panels.append((title, items))
    if not panels:
        return
    work = os.path.join(os.path.dirname(os.path.abspath(png)), ".plot")
    os.makedirs(work, exist_ok=True)
    gp = os.path.join(work, "curves.gp")
    with open(gp, "w") as f:
        f.write(f"""set terminal pngcairo noenhanced size 1400,{500 * len(panels)} font ',10'
set output '{png}'
set datafile separator ','
set multiplot layout {len(panels)},1
set grid
set key outside right top
set xlabel 'axial strain [%]'
set ylabel 'tensile stress 2P/(pi D t) [kPa]'
set xrange [0:4.5]
set yrange [0:*]
""")
        for title, items in panels:
            f.write(f"set title '{title}'\nplot {', '.join(items)}\n")
        f.write("unset multiplot\n")
    subprocess.run(["gnuplot", gp], check=True)
    print(f"curves: {png}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dc-test", default=os.path.join(REPO, "build", "examples", "dc_test"),
                    help="the dc_test binary (default: build/examples/dc_test)")
    ap.add_argument("--runs", default=os.path.join(REPO, "out", "tradeoffs"), help="run directories")
    ap.add_argument("--results", default=os.path.join(HERE, "results", "runs.csv"), help="CSV of all runs")
    ap.add_argument("--markdown", default=None, help="write the table here (default: print it)")
    ap.add_argument("--plot", default=None, help="PNG of error against CPU time")
    ap.add_argument("--curves", default=None, help="PNG of the stress-strain curves of selected runs")
    ap.add_argument("--reference", default="ref", help="run id of the reference (default: ref)")
    ap.add_argument("--only", default="", help="comma-separated run ids")
    ap.add_argument("--group", default="", help="comma-separated groups")
    ap.add_argument("--list", action="store_true", help="list the grid and exit")
    ap.add_argument("--force", action="store_true", help="rerun runs done before")
    ap.add_argument("--table-only", action="store_true", help="run nothing; tabulate what exists")
    args = ap.parse_args()

    specs = grid()
    sel = specs
    if args.only:
        want = set(args.only.split(","))
        unknown = want - {s["id"] for s in specs}
        if unknown:
            ap.error(f"unknown run id(s): {', '.join(sorted(unknown))} (see --list)")
        sel = [s for s in specs if s["id"] in want]
    if args.group:
        want = set(args.group.split(","))
        sel = [s for s in sel if s["group"] in want]
    if args.list:
        for s in sel:
            print(f"{s['id']:16s} {s['group']:10s} {' '.join(command('dc_test', s, 'RUNS/' + s['id'])[1:])}")
        return 0
    if not args.table_only:
        if not os.access(args.dc_test, os.X_OK):
            ap.error(f"{args.dc_test} is not an executable; build it: cmake --build build --target dc_test")
        for s in sel:
            execute(s, args)
    rows, ref = collect(args, specs)
    write_csv(rows, args.results)
    table = markdown(rows)
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write(table)
    else:
        print(table)
    if args.plot:
        plot(rows, ref, os.path.abspath(args.plot))
    if args.curves:
        plot_curves(args, os.path.abspath(args.curves))
    if not ref:
        print(f"note: no completed reference run '{args.reference}' yet: errors are blank", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
