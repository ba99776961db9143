#!/usr/bin/env python3
"""Which knob changes the crack order of the crushable stack (issue 10, item 6).

Runs crushable_stack once per variant, one knob changed at a time from the
defaults (the paper's calibration and walls), and tabulates the order in
which the discs crack, the wall displacement of each crack, and whether the
top wall keeps crushing the stack (the share of the 50 mm travel with a top
wall force above 1 N; the paper's wall crushes through 50 mm). The crack
definition is varied afterwards on the baseline run's wall_force.csv (core
or whole-disc broken-bond fraction, three thresholds): no extra run.

  python3 bench/validation/stack_order.py --exe build/examples/crushable_stack \
      --resolution 20 --out out/stack_order [--only baseline,rate0.01]

Writes OUT/stack_order.md (the table for docs/validation.md) and
OUT/stack_order.csv; each run's outputs stay in OUT/<variant>/.
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import time

VARIANTS = [
    ("baseline", [], "defaults: walls frictionless (paper), fragments mu 0.5, e 0.5, 0.05 m/s, no damping"),
    ("wall_mu0.5", ["--wall-friction", "0.5"], "wall friction 0.5 (paper: 0)"),
    ("mu0", ["--friction", "0"], "frictionless fragments"),
    ("mu1", ["--friction", "1.0"], "fragment friction 1.0"),
    ("e0.1", ["--restitution", "0.1"], "restitution 0.1"),
    ("e0.9", ["--restitution", "0.9"], "restitution 0.9"),
    ("damping0.05", ["--damping", "0.05"], "local damping 0.05"),
    ("damping0.3", ["--damping", "0.3"], "local damping 0.3"),
    ("rate0.01", ["--rate", "0.01"], "top wall at 0.01 m/s (5x slower)"),
]
NAMES = ["lower", "middle", "upper"]
PAPER = "lower, upper, middle (middle from about 40 mm)"


def order_of(disp):
    done = [(d, n) for n, d in disp.items() if d is not None]
    return ", ".join(n for _, n in sorted(done)) or "none"


def crushing_share(rows, travel):
    """Share of the travel with a top wall force above 1 N, and the last such displacement."""
    last, span, prev = 0.0, 0.0, 0.0
    for r in rows:
        u = float(r["wall_displacement_m"])
        if float(r["top_wall_force_N"]) > 1.0:
            span += u - prev
            last = u
        prev = u
    return span / travel, last


def first_crossing(rows, column, threshold):
    for r in rows:
        if float(r[column]) > threshold:
            return float(r["wall_displacement_m"])
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--exe", default="build/examples/crushable_stack")
    ap.add_argument("--resolution", type=int, default=20)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out", default="out/stack_order")
    ap.add_argument("--only", default="", help="comma-separated variant names (default: all)")
    ap.add_argument("--reuse", action="store_true", help="do not rerun a variant whose summary.json is complete")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    only = set(filter(None, a.only.split(",")))
    results = []
    for name, args, what in VARIANTS:
        if only and name not in only:
            continue
        d = os.path.join(a.out, name)
        summ = os.path.join(d, "summary.json")
        done = a.reuse and os.path.exists(summ) and json.load(open(summ)).get("status") == "completed"
        if not done:
            cmd = [a.exe, "--resolution", str(a.resolution), "--threads", str(a.threads), "--out", d] + args
            print("stack_order:", " ".join(cmd), flush=True)
            t0 = time.time()
            with open(os.path.join(a.out, name + ".log"), "w") as log:
                rc = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT)
            if rc != 0:
                sys.exit(f"stack_order: {name} exited {rc} (log: {a.out}/{name}.log)")
            print(f"stack_order: {name} done in {time.time() - t0:.0f} s", flush=True)
        j = json.load(open(summ))
        rows = list(csv.DictReader(open(os.path.join(d, "wall_force.csv"))))
        objs = j["crack"]["objects"]
        disp = {n: (objs[n]["crack_wall_displacement_m"] if objs[n]["crack_wall_displacement_m"] is not None else None)
                for n in NAMES}
        share, last = crushing_share(rows, j["parameters"]["travel_m"])
        results.append(dict(name=name, what=what, order=order_of(disp), disp=disp, share=share, last=last,
                            peak=j["peak_wall_force_N"], cpu=j["cpu_time_s"], rows=rows,
                            final={n: objs[n]["broken_fraction"] for n in NAMES}))

    with open(os.path.join(a.out, "stack_order.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["variant", "order", "lower_mm", "middle_mm", "upper_mm", "top_wall_crushing_share",
                    "last_crushing_mm", "peak_force_N", "cpu_s"])
        for r in results:
            w.writerow([r["name"], r["order"]] + [None if r["disp"][n] is None else 1e3 * r["disp"][n] for n in NAMES] +
                       [r["share"], 1e3 * r["last"], r["peak"], r["cpu"]])

    def mm(x):
        return "-" if x is None else f"{1e3 * x:.1f}"

    lines = [f"Crushable stack, N = {a.resolution}, 50 mm of travel, one knob at a time "
             f"(`python3 bench/validation/stack_order.py --resolution {a.resolution}`). Paper: {PAPER}.", "",
             "| variant | crack order (core > 0.1 %) | lower / middle / upper crack [mm] | top wall force > 1 N: "
             "share of travel, last at | peak force | final broken bonds lower / middle / upper | CPU |",
             "|---|---|---|---|---|---|---|"]
    for r in results:
        lines.append(f"| {r['what']} | {r['order']} | {mm(r['disp']['lower'])} / {mm(r['disp']['middle'])} / "
                     f"{mm(r['disp']['upper'])} | {100 * r['share']:.0f} %, {1e3 * r['last']:.1f} mm | "
                     f"{r['peak']:.1f} N | " + " / ".join(f"{100 * r['final'][n]:.0f} %" for n in NAMES) +
                     f" | {r['cpu']:.0f} s |")
    base = next((r for r in results if r["name"] == "baseline"), None)
    if base:
        lines += ["", "The definition of \"cracked\", on the baseline run (no extra run):", "",
                  "| definition | order | lower / middle / upper [mm] |", "|---|---|---|"]
        for col, label in (("core_broken_fraction_", "core (middle half of the disc)"),
                           ("broken_fraction_", "whole disc")):
            for th in (0.001, 0.01, 0.05):
                disp = {n: first_crossing(base["rows"], col + n, th) for n in NAMES}
                lines.append(f"| {label} > {100 * th:g} % | {order_of(disp)} | "
                             + " / ".join(mm(disp[n]) for n in NAMES) + " |")
    open(os.path.join(a.out, "stack_order.md"), "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
