#!/usr/bin/env python3
"""Where the initial slope of the DC curve comes from (docs/validation.md,
"Initial slope").

Reads dc_test run directories (dc.csv with the columns disc_shortening_m and
wall_contact_compliance_m, summary.json) and, over the rising branch between
two tensile stresses (default 2 and 6 kPa: 15-50 % of the paper's peak),
fits the tensile stress against

  - the axial strain the driver reports (lower-wall travel / D),
  - the disc's own strain: the shortening between its lowest and highest
    node rows (the rows the walls touch) / D,

so the wall travel splits into the disc's shortening and the compliance of
the two wall contacts (node spheres of diameter h on a rigid plane, Hertz
with the clay's E). It compares both with the elastic solution for a disc
between flat rigid platens with contact flattening (plane strain and plane
stress; Roark's constant 1/3 and Johnson's approach of the centres, -1/2 +
ln: Johnson, Contact Mechanics, 1985, 5.6), and prints what two candidate
re-readings of the paper would do to the slope: a 2-D micromodulus in a 3-D
lattice, and another stress normalisation.

python3 standard library only.

    python3 bench/validation/dc_slope.py out/slope/n24 out/slope/n48 [--lo 2000 --hi 6000]
"""

import argparse
import csv
import json
import math
import os


def read(run):
    with open(os.path.join(run, "dc.csv")) as f:
        rows = list(csv.DictReader(f))
    with open(os.path.join(run, "summary.json")) as f:
        summ = json.load(f)
    return rows, summ


def fit(xs, ys):
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    sxy = sum((x - mx) * (y - my) for x, y in zip(xs, ys))
    syy = sum((y - my) ** 2 for y in ys)
    return sxy / sxx, (sxy * sxy / (sxx * syy) if syy > 0 else 1.0)


def elastic_slopes(E, nu, D, h, sigma):
    """sigma_t / eps of a disc between rigid platens at tensile stress sigma:
    platen approach dD = 4 P' (1 - nu^2) / (pi E) (C + ln(2 D / b)) (plane
    strain; plane stress: drop the (1 - nu^2)), P' = pi D sigma / 2 the line
    load, b = sqrt(4 P' R (1 - nu^2) / (pi E)) the contact half-width (at
    least h / 2, one node sphere). C = 1/3 (Roark) or -1/2 + ln 2 ... see
    Johnson 5.6: the approach of the centres uses ln(4 R / b) - 1/2 =
    ln(2 D / b) - 1/2. Returns a dict of slopes [Pa per unit strain]."""
    P = sigma * math.pi * D / 2.0
    out = {}
    for name, k in (("plane strain", 1.0 - nu * nu), ("plane stress", 1.0)):
        b = max(math.sqrt(4.0 * P * (D / 2) * k / (math.pi * E)), h / 2)
        for cname, C in (("Roark 1/3", 1.0 / 3.0), ("Johnson -1/2", -0.5)):
            out[f"{name}, {cname}"] = E / (2.0 * k * (C + math.log(2 * D / b)))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", help="dc_test output directories")
    ap.add_argument("--lo", type=float, default=2000.0, help="lower tensile stress of the fit [Pa]")
    ap.add_argument("--hi", type=float, default=6000.0, help="upper tensile stress of the fit [Pa]")
    ap.add_argument("--paper-slope", type=float, default=5.0e5,
                    help="the paper's slope [Pa per unit strain]: 13 kPa at 2.6 %% (default 5e5)")
    a = ap.parse_args()
    print(f"fit over {a.lo / 1e3:g}-{a.hi / 1e3:g} kPa of the rising branch; slopes in kPa per % axial strain\n")
    print("| N, rate | wall-travel slope | disc-shortening slope | contact share of the travel | elastic, plane strain "
          "(Roark / Johnson) | elastic, plane stress (Roark / Johnson) | wall / paper |")
    print("|---|---:|---:|---:|---|---|---:|")
    for run in a.runs:
        rows, summ = read(run)
        p = summ["parameters"]
        D, h, E = summ["geometry"]["diameter_m"], p["h_m"], p["E_Pa"]
        sig = [float(r["tensile_stress_Pa"]) for r in rows]
        k = next((i for i, v in enumerate(sig) if v > a.hi), len(sig))
        sel = [i for i in range(k) if a.lo <= sig[i] <= a.hi]
        if len(sel) < 5:
            print(f"| {summ['resolution']} | too few samples in the window ({len(sel)}) |")
            continue
        ys = [sig[i] for i in sel]
        e_wall = [float(rows[i]["axial_strain"]) for i in sel]
        e_disc = [float(rows[i]["disc_shortening_m"]) / D for i in sel]
        comp = [float(rows[i]["wall_contact_compliance_m"]) for i in sel]
        k_wall, r2w = fit(e_wall, ys)
        k_disc, r2d = fit(e_disc, ys)
        # Share of the travel increment the contacts take over the window.
        d_travel = (e_wall[-1] - e_wall[0]) * D
        share = (comp[-1] - comp[0]) / d_travel if d_travel > 0 else math.nan
        el = elastic_slopes(E, 0.25, D, h, 0.5 * (a.lo + a.hi))
        pct = 1e-5  # Pa per unit strain -> kPa per %
        print(f"| {summ['resolution']}, {p['rate_m_per_s']:g} m/s | {k_wall * pct:.2f} (R^2 {r2w:.3f}) | {k_disc * pct:.2f} (R^2 {r2d:.3f}) | "
              f"{100 * share:.1f} % | {el['plane strain, Roark 1/3'] * pct:.2f} / "
              f"{el['plane strain, Johnson -1/2'] * pct:.2f} | {el['plane stress, Roark 1/3'] * pct:.2f} / "
              f"{el['plane stress, Johnson -1/2'] * pct:.2f} | {k_wall / a.paper_slope:.2f} |")
    # The candidate re-readings, as factors on the slope.
    print("\nre-readings of the paper, as factors on pdem's slope:")
    print("- a 2-D plane-stress micromodulus c = 9 E / (pi t delta^3) used in the 3-D lattice, t = h (one layer): "
          f"c2D / c3D = 9 delta / (12 t) = {9 * 3 / 12:.2f} (stiffer, not softer)")
    print("- plane strain 2-D, c = 48 E / (5 pi t delta^3), t = h: "
          f"c2D / c3D = 48 delta / (60 t) = {48 * 3 / 60:.2f} (stiffer)")
    print("- sigma_t = P / (D t) instead of 2 P / (pi D t): factor pi / 2 = 1.57 (stiffer); P / (pi D t): 0.5")
    print("- the load of the moving lower wall (P plus the disc's weight, 0.9 N) instead of the fixed upper wall's: "
          "an offset of 0.47 kPa, no change of slope")


if __name__ == "__main__":
    main()
