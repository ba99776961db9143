#!/usr/bin/env python3
"""Resolution study of the DC test: runs examples/paper/dc_test at several
resolutions (nodes across the 50 mm diameter), one after the other, and
tabulates what each buys: peak tensile stress, axial strain at the peak and
wall time, against the paper (experiments 12-15 kPa, peak near 2.6 %).

    python3 examples/resolution_study.py                       # 12 16 20 24
    python3 examples/resolution_study.py --resolutions 16 24 32 --out out/study
    python3 examples/resolution_study.py --resolutions 16 24 -- --rate 0.01

Arguments after `--` go to every dc_test run. A run whose summary.json says
"completed" with the same command is reused (--rerun forces it), so an
interrupted study continues where it stopped. Writes <out>/study.md (the
table, Markdown) and <out>/study.csv. Python 3 standard library only.
"""

import argparse
import csv
import json
import os
import shlex
import subprocess
import sys
import time


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--resolutions", type=int, nargs="+", default=[12, 16, 20, 24],
                    help="even resolutions to run, coarse first (default: 12 16 20 24)")
    ap.add_argument("--dc-test", default=None,
                    help="path of the dc_test executable (default: build/examples/dc_test next to this repo)")
    ap.add_argument("--out", default="out/resolution_study", help="output directory (default: out/resolution_study)")
    ap.add_argument("--rerun", action="store_true", help="run again even when a completed run exists")
    ap.add_argument("extra", nargs="*", help="arguments after -- are passed to dc_test")
    a = ap.parse_args()

    repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    exe = a.dc_test or os.path.join(repo, "build", "examples", "dc_test")
    if not os.access(exe, os.X_OK):
        sys.exit(f"resolution_study: no dc_test executable at {exe}: build it with\n"
                 f"  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build -j2 --target dc_test\n"
                 f"or give --dc-test PATH")
    bad = [n for n in a.resolutions if n % 2 or n < 8]
    if bad:
        sys.exit(f"resolution_study: resolutions must be even and >= 8, got {bad}")
    os.makedirs(a.out, exist_ok=True)

    rows = []
    for n in a.resolutions:
        run_dir = os.path.join(a.out, f"res{n:03d}")
        cmd = [exe, "--resolution", str(n), "--out", run_dir] + a.extra
        summary_path = os.path.join(run_dir, "summary.json")
        s = load(summary_path)
        reuse = (not a.rerun and s is not None and s.get("status") == "completed"
                 and s.get("command", "").split()[1:] == cmd[1:])
        if reuse:
            print(f"resolution_study: resolution {n}: reusing {summary_path}", flush=True)
        else:
            print(f"resolution_study: resolution {n}: {shlex.join(cmd)}", flush=True)
            t0 = time.monotonic()
            with open(os.path.join(a.out, f"res{n:03d}.log"), "w") as log:
                rc = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT)
            if rc != 0:
                print(f"resolution_study: resolution {n} failed (exit {rc}); see {a.out}/res{n:03d}.log",
                      file=sys.stderr)
                continue
            s = load(summary_path)
            print(f"resolution_study: resolution {n} done in {time.monotonic() - t0:.0f} s", flush=True)
        p = s["parameters"]
        rows.append({
            "resolution": n,
            "h_mm": 1e3 * p["h_m"],
            "nodes": s["nodes"],
            "bonds": s["bonds"],
            "steps": s["steps"],
            "dt_s": p["dt_s"],
            "peak_kPa": s["peak_tensile_stress_kPa"],
            "strain_at_peak_percent": s["axial_strain_at_peak_percent"],
            "wall_time_s": s["wall_time_s"],
            "threads": p["threads"],
            "precision": p["precision"],
        })
        write_tables(a.out, rows, a.extra)
    if not rows:
        sys.exit("resolution_study: no run completed")
    print(open(os.path.join(a.out, "study.md")).read())


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def write_tables(out, rows, extra):
    finest = max(rows, key=lambda r: r["resolution"])
    with open(os.path.join(out, "study.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    lines = [
        "| resolution | h [mm] | nodes | bonds | steps | peak [kPa] | vs finest | strain at peak [%] | wall time |",
        "|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        rel = (r["peak_kPa"] / finest["peak_kPa"] - 1.0) * 100.0 if finest["peak_kPa"] else float("nan")
        lines.append(f"| {r['resolution']} | {r['h_mm']:.3f} | {r['nodes']} | {r['bonds']} | {r['steps']} | "
                     f"{r['peak_kPa']:.2f} | {rel:+.1f} % | {r['strain_at_peak_percent']:.2f} | "
                     f"{fmt_time(r['wall_time_s'])} |")
    lines.append("| paper (h = D/64) | 0.781 | ~100,000 | | 2,000,000 | experiments 12-15 | | ~2.6 | |")
    note = ("dc_test extra arguments: " + (" ".join(extra) if extra else "none") +
            f"; threads {rows[0]['threads']}, precision {rows[0]['precision']}.")
    with open(os.path.join(out, "study.md"), "w") as f:
        f.write("\n".join(lines) + "\n\n" + note + "\n")


def fmt_time(s):
    if s < 60:
        return f"{s:.0f} s"
    if s < 3600:
        return f"{int(s // 60)} min {int(s % 60):02d} s"
    return f"{int(s // 3600)} h {int(s % 3600 // 60):02d} min"


if __name__ == "__main__":
    main()
