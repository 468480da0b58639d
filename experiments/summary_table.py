"""A sweep's summary.csv as the README's Markdown table.

    python experiments/summary_table.py results/density_sweep/summary.csv
"""
from __future__ import annotations

import argparse
import csv
from pathlib import Path

COLUMNS = (("collision_rate", "collision rate", "{:.2f}"), ("min_ttc_s", "min TTC (s)", "{:.2f}"),
           ("tet_s", "TET (s)", "{:.2f}"), ("max_drac_mps2", "max DRAC (m/s²)", "{:.2f}"),
           ("min_gap_m", "min gap (m)", "{:.2f}"), ("max_abs_ay_mps2", "max abs a_y (m/s²)", "{:.2f}"),
           ("max_decel_mps2", "max decel (m/s²)", "{:.2f}"), ("min_edge_margin_m", "edge margin (m)", "{:.2f}"),
           ("density_veh_per_km", "density (veh/km/lane)", "{:.1f}"))


def cell(row: dict[str, str], metric: str, fmt: str) -> str:
    """mean ± ci95 (collision rate: Wilson interval [lo, hi]); where some values were infinite
    (min TTC when never closing) the mean is over the finite ones and their share is shown."""
    if metric == "collision_rate":
        return (fmt.format(float(row["collision_rate"])) +
                f" [{float(row['collision_rate_lo95']):.2f}, {float(row['collision_rate_hi95']):.2f}]")
    mean, ci = row[f"{metric}_mean"], row[f"{metric}_ci95"]
    if not mean:
        return "-"
    text = fmt.format(float(mean)) + (f" ± {fmt.format(float(ci))}" if ci else "")
    share = float(row.get(f"{metric}_finite_share") or 1.0)
    return text + (f" ({share:.0%} finite)" if share < 1.0 else "")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("summary", type=Path)
    args = parser.parse_args()
    with open(args.summary, newline="") as f:
        rows = list(csv.DictReader(f))
    axes = list(rows[0])[:list(rows[0]).index("n")]
    print("| " + " | ".join(axes + ["n", "errors"] + [c[1] for c in COLUMNS]) + " |")
    print("|" + "---|" * (len(axes) + 2 + len(COLUMNS)))
    for r in rows:
        cells = [r[a] for a in axes] + [r["n"], r["n_error"]] + [cell(r, m, f) for m, _, f in COLUMNS]
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
