#!/usr/bin/env python3
"""The switch plot (scripts/plot.py kind switch, and switch_sweep): the threshold line is
labelled, each switching time is drawn on it with its error bar, and a switching-time sweep
draws the errors. Checked on matplotlib's objects, not on pixels.

usage: check_switch_plot.py SOURCE_DIR
"""
import json
import os
import sys
import tempfile

sys.path.insert(0, os.path.join(sys.argv[1], "scripts"))
import plot  # noqa: E402


def main():
    captured = []
    plot.save = lambda fig, d, name, fmt="png": captured.append((name, fig))
    errors = []
    with tempfile.TemporaryDirectory() as d:
        with open(os.path.join(d, "switch.csv"), "w") as f:
            f.write("t_minus_tstar_periods,F1_on_to_off,F1_off_to_on\n")
            for k in range(-20, 60):
                f.write(f"{2 * k},{2e-8 if k < 5 else 2e-10},{2e-10 if k < 3 else 2e-8}\n")
        s = {"mode": "step", "damping": 1e-3, "F1_on": 2e-8, "F1_off": 2e-10,
             "t_s1_periods": 51.0, "t_s1_error_periods": 12.0, "t_s2_periods": 16.5,
             "t_s2_error_periods": 12.5, "p_on": 0.1, "p_off": 0.032}
        with open(os.path.join(d, "summary.json"), "w") as f:
            json.dump(s, f)
        plot.switch(d)
        ax = captured[-1][1].axes[0]
        labels = ax.get_legend_handles_labels()[1]
        if not any("threshold" in l for l in labels):
            errors.append(f"switch: the threshold line has no legend entry (have {labels})")
        thr = [l for l in ax.get_lines() if l.get_label().startswith("threshold")]
        if not thr or abs(thr[0].get_ydata()[0] - 2e-9) > 1e-15:
            errors.append("switch: the threshold line is not at sqrt(F1_on F1_off)")
        # One error bar per switching time, centred on t_s, half-width its error.
        bars = [c for c in ax.containers if hasattr(c, "has_xerr") and c.has_xerr]
        if len(bars) != 2:
            errors.append(f"switch: {len(bars)} switching-time error bars, want 2")
        for c, ts, err in zip(bars, (51.0, 16.5), (12.0, 12.5)):
            seg = c.lines[2][0].get_segments()[0]
            xs = sorted(p[0] for p in seg)
            if abs(xs[0] - (ts - err)) > 1e-9 or abs(xs[1] - (ts + err)) > 1e-9:
                errors.append(f"switch: error bar of t_s = {ts} spans {xs}, want +- {err}")
        if "$\\pm$" not in ax.get_title():
            errors.append(f"switch: the title gives no error: {ax.get_title()}")
    with tempfile.TemporaryDirectory() as d:
        with open(os.path.join(d, "sweep.csv"), "w") as f:
            f.write("value,F1_on,F1_off,t_s1_periods,t_s1_error_periods,t_s2_periods,"
                    "t_s2_error_periods,contacts_changed,network,status\n")
            for b in (1e-3, 2e-3, 4e-3):
                f.write(f"{b},2e-8,2e-10,{0.05 / b},12,{0.02 / b},12,0,0,ok\n")
        with open(os.path.join(d, "summary.json"), "w") as f:
            json.dump({"over": "dynamics.damping"}, f)
        plot.switch_sweep(d)
        ax = captured[-1][1].axes[0]
        bars = [c for c in ax.containers if hasattr(c, "has_yerr") and c.has_yerr]
        if len(bars) != 2:
            errors.append(f"switch_sweep: {len(bars)} curves with error bars, want 2")
    for e in errors:
        print(e)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
