#!/usr/bin/env python3
"""The sweep plots (scripts/plot.py kinds sweep, gain_sweep, switch_sweep) on a sweep folder with
a failed point and a change of contact network: no line joins across either, both are marked
and named in the legend. Checked on matplotlib's objects, not on pixels.

usage: check_sweep_plot.py SOURCE_DIR
"""
import csv
import json
import os
import sys
import tempfile

sys.path.insert(0, os.path.join(sys.argv[1], "scripts"))
import plot  # noqa: E402

FAILED_AT, CHANGED_FROM, NEXT_NETWORK = 3.0, 5.0, 7.0


def folder(d, over, columns, value):
    """A sweep folder: values 1..8, the point at 3 failed, the network changed from 5 on and
    again from 7 on."""
    rows = []
    for x in [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]:
        r = {"value": x}
        ok = x != FAILED_AT
        for c in columns:
            r[c] = value(c, x) if ok else "nan"
        r["contacts_changed"] = ("1" if x >= CHANGED_FROM else "0") if ok else "nan"
        # Two networks other than the base's: from 5, and another from 7 on.
        r["network"] = (str(int(x >= CHANGED_FROM) + int(x >= NEXT_NETWORK))) if ok else "nan"
        r["status"] = "ok" if ok else "failed: key 'pressure.target' = 3: unstable"
        rows.append(r)
    with open(os.path.join(d, "sweep.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["value"] + columns +
                           ["contacts_changed", "network", "status"])
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(d, "summary.json"), "w") as f:
        json.dump({"over": over, "method": "linear"}, f)


def check(fig, what):
    errors = []
    for ax in fig.axes:
        labels = ax.get_legend_handles_labels()[1]
        for want in ("failed point", "contact network changed"):
            if want not in labels:
                errors.append(f"{what}: no legend entry '{want}' (have {labels})")
        if not any(abs(l.get_xdata()[0] - FAILED_AT) < 1e-12 and len(set(l.get_xdata())) == 1
                   for l in ax.get_lines() if len(l.get_xdata())):
            errors.append(f"{what}: the failed point is not marked at x = {FAILED_AT}")
        for line in ax.get_lines():
            x = [float(v) for v in line.get_xdata()]
            if line.get_linestyle() in ("None", "", " ") or len(x) < 2:
                continue
            if len(set(x)) == 1:
                continue  # the failed point's vertical marker
            lo, hi = min(x), max(x)
            if lo < FAILED_AT < hi:
                errors.append(f"{what}: a line joins across the failed point: x = {x}")
            for change in (CHANGED_FROM, NEXT_NETWORK):
                if lo < change <= hi:
                    errors.append(f"{what}: a line joins across the network change at {change}: "
                                  f"x = {x}")
    return errors


def main():
    captured = []
    plot.save = lambda fig, d, name, fmt="png": captured.append((name, fig))
    errors = []
    with tempfile.TemporaryDirectory() as d:
        folder(d, "pressure.target", ["pressure", "gap_width"], lambda c, x: 0.1 * x)
        plot.sweep(d)
        errors += check(captured[-1][1], "sweep")
    with tempfile.TemporaryDirectory() as d:
        cols = ["pressure", "gain", "error_estimate", "gain_linear", "off_gain",
                "off_error_estimate", "gain_ratio", "gain_ratio_error"]
        folder(d, "drive.omega", cols, lambda c, x: 1e-3 * x if "error" in c else x)
        plot.gain_sweep(d)
        fig = captured[-1][1]
        if len(fig.axes) != 2:
            errors.append(f"gain_sweep: {len(fig.axes)} panels, want 2 (gains, ratio)")
        errors += check(fig, "gain_sweep")
    with tempfile.TemporaryDirectory() as d:
        folder(d, "dynamics.damping", ["F1_on", "F1_off", "t_s1_periods", "t_s2_periods"],
               lambda c, x: 10 * x)
        plot.switch_sweep(d)
        errors += check(captured[-1][1], "switch_sweep")
    with tempfile.TemporaryDirectory() as d:  # with the switching times' errors
        folder(d, "dynamics.damping", ["F1_on", "F1_off", "t_s1_periods", "t_s1_error_periods",
                                       "t_s2_periods", "t_s2_error_periods"],
               lambda c, x: x if "error" in c else 10 * x)
        plot.switch_sweep(d)
        errors += check(captured[-1][1], "switch_sweep with errors")
    # A sweep without failures or changes draws one line through all its points.
    with tempfile.TemporaryDirectory() as d:
        with open(os.path.join(d, "sweep.csv"), "w") as f:
            f.write("value,pressure,gap_width,contacts_changed,network,status\n")
            for x in range(1, 6):
                f.write(f"{x},{x},{x},0,0,ok\n")
        with open(os.path.join(d, "summary.json"), "w") as f:
            json.dump({"over": "masses.ratio"}, f)
        plot.sweep(d)
        lines = [l for l in captured[-1][1].axes[0].get_lines() if len(l.get_xdata()) > 1]
        if len(lines) != 1 or len(lines[0].get_xdata()) != 5:
            errors.append("sweep: a plain sweep is not one line through its 5 points")
    if errors:
        sys.exit("FAIL:\n  " + "\n  ".join(errors))
    print("sweep plots: failed points and network changes marked, never joined across")


main()
