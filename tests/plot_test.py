"""Every plot kind of scripts/plot.py on small synthetic folders: labels with units, the swept
key's label from summary.json, legends without empty or invisible entries, one colour and marker
per curve, several labelled ticks on log axes, a log time axis on the switch plot, and the PNG
(200 dpi) and SVG beside each other. Checked on matplotlib's objects, not on pixels.

Run: /usr/bin/python3 -m pytest tests/plot_test.py (ctest: Plot.EveryKind*).
"""
import csv
import json
import math
import os
import sys

import matplotlib.image
import matplotlib.pyplot as plt
import pytest
from matplotlib.container import ErrorbarContainer
from matplotlib.lines import Line2D

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
import plot  # noqa: E402

FREQ = r"\sqrt{\epsilon/m\sigma^2}"
OMEGA_AXIS = {"key": "drive.omega", "symbol": r"drive frequency $\omega_0$",
              "unit": r"$\sqrt{\epsilon/m\sigma^2}$",
              "label": r"drive frequency $\omega_0$ [$\sqrt{\epsilon/m\sigma^2}$]"}
P_AXIS = {"key": "pressure.target", "symbol": "pressure $p$", "unit": r"$\epsilon/\sigma^2$",
          "label": r"pressure $p$ [$\epsilon/\sigma^2$]"}
B_AXIS = {"key": "dynamics.damping", "symbol": "damping $b$",
          "unit": r"mass / time = $\sqrt{m\epsilon}/\sigma$",
          "label": r"damping $b$ [mass / time = $\sqrt{m\epsilon}/\sigma$]"}
A_AXIS = {"key": "drive.amplitude", "symbol": "drive amplitude $A_0$", "unit": r"$\sigma$",
          "label": r"drive amplitude $A_0$ [$\sigma$]"}
RATIO_AXIS = {"key": "masses.ratio", "symbol": "mass ratio $m_L/m_S$", "unit": "",
              "label": "mass ratio $m_L/m_S$"}
KEYS = ("drive.omega", "pressure.target", "dynamics.damping", "masses.ratio", "drive.amplitude")


def write_csv(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)


def write_json(path, j):
    with open(path, "w") as f:
        json.dump(j, f)


def sweep_rows(values, columns):
    """Rows of a sweep.csv: value, the columns (functions of the value), network and status."""
    return [[x] + [c(x) for c in columns] + [0, 0, "ok"] for x in values]


def write_configuration(path, grains, lx=6.0, ly=5.0):
    """A configuration in grains' extended XYZ (the fields read_configuration reads)."""
    with open(path, "w") as f:
        f.write(f"{len(grains)}\n")
        f.write(f'Lattice="{lx} 0 0 0 {ly} 0 0 0 1" pbc="T F F" '
                'Properties=species:S:1:pos:R:2:z:R:1:diameter:R:1:radius:R:1:mass:R:1:'
                'theta:R:1:knobs:I:1\n')
        for (sp, x, y, knobs) in grains:
            f.write(f"{sp} {x} {y} 0 1.0 0.5 {1.0 if sp == 'L' else 0.1} 0.0 {knobs}\n")


def device_grains():
    return [("L" if (i + j) % 2 else "S", 0.5 + i + 0.5 * (j % 2), 0.5 + 0.87 * j, 0)
            for j in range(5) for i in range(5)]


# One synthetic folder per kind: (summary, files); each builder writes into d.

def make_spectrum(d):
    write_csv(os.path.join(d, "spectrum.csv"), ["k", "omega"],
              [[k, 0.5 * k] for k in range(1, 41)])
    write_json(os.path.join(d, "summary.json"),
               {"n_grains": 20, "pressure": 0.1, "target_omega": 14.9, "gap_width": 2.0,
                "gap_low": 10.0, "gap_high": 12.0})


def make_spectra(d):
    write_csv(os.path.join(d, "spectra.csv"), ["variant", "k", "omega"],
              [[v, k, (1 + 0.1 * v) * k] for v in range(3) for k in range(1, 30)])
    write_json(os.path.join(d, "summary.json"),
               {"labels": ["p = 0.1", "p = 0.032", "p = 0.01"], "lines": [14.9],
                "title": "N = 6 x 5 device", "png": "spectra.png"})


def band_of(x):
    """The synthetic BandGap sweep's widest gap: above mode 30 below x = 30, above 50 from it."""
    return 30 if x < 30 else 50


def make_sweep(d):
    write_csv(os.path.join(d, "sweep.csv"), ["value", "pressure", "gap_width", "gap_low",
                                             "gap_high", "gap_modes_below", "contacts_changed",
                                             "network", "status"],
              sweep_rows([1, 3, 10, 30, 100, 300, 1000],
                         [lambda x: 1e-3, lambda x: math.log(x) + 0.5,
                          lambda x: 2.0 * band_of(x) / 10, lambda x: 2.0 * band_of(x) / 10 +
                          math.log(x) + 0.5, band_of]))
    write_json(os.path.join(d, "summary.json"), {"over": "masses.ratio", "x_axis": RATIO_AXIS,
                                                 "title": "pattern (d)"})


def make_dpdr(d):
    write_csv(os.path.join(d, "sweep.csv"),
              ["value", "pressure", "pressure_before_control", "control_grain_contacts",
               "contacts_changed", "network", "status"],
              [[-10 ** -k, 0.1 * (1 - 10 ** -k), 0.1, 6 if k > 3 else 5, 0, 0, "ok"]
               for k in range(1, 8)])
    write_json(os.path.join(d, "summary.json"),
               {"over": "pressure.control_delta", "title": "single control grain"})


def make_vacf(d):
    write_csv(os.path.join(d, "vacf.csv"), ["k0_per_n", "omega", "D"],
              [[k, w * 0.5, math.exp(-(w * 0.5 - 10) ** 2)] for k in (1e-10, 1e-8, 1e-6)
               for w in range(60)])
    write_json(os.path.join(d, "summary.json"), {"onset_k0_per_n": 1e-8, "omega_plot_max": 30})


def make_gain_sweep(d, linear=True, off=True):
    cols = ["pressure", "gain", "error_estimate", "gain_linear"]
    fns = [lambda x: 0.1, lambda x: 2.0 / (1 + (x - 14.5) ** 2), lambda x: 1e-3,
           (lambda x: 2.0 / (1 + (x - 14.5) ** 2)) if linear else (lambda x: 0.0)]
    if off:
        cols += ["off_gain", "off_error_estimate", "gain_ratio", "gain_ratio_error"]
        fns += [lambda x: 1e-2, lambda x: 1e-5, lambda x: 200.0 / (1 + (x - 14.5) ** 2),
                lambda x: 0.1]
    write_csv(os.path.join(d, "sweep.csv"), ["value"] + cols + ["contacts_changed", "network",
                                                                 "status"],
              sweep_rows([14.0, 14.25, 14.5, 14.75, 15.0], fns))
    write_json(os.path.join(d, "summary.json"),
               {"over": "drive.omega", "x_axis": OMEGA_AXIS, "method": "md",
                "title": "on/off gain against omega0"})


def make_gain_sweep_md(d):
    make_gain_sweep(d, linear=False, off=False)


def gain_curve_folders(d, over_values, n=3, pressure=None):
    for i in range(n):
        os.makedirs(os.path.join(d, f"curve{i}"))
        write_csv(os.path.join(d, f"curve{i}", "sweep.csv"),
                  ["value", "pressure", "gain", "error_estimate", "contacts_changed", "network",
                   "status"],
                  sweep_rows(over_values, [pressure or (lambda x: 0.1),
                                           lambda x, i=i: (1 + i) * x ** 0.5,
                                           lambda x: 1e-3, ]))


def add_columns(path, names, cells, at=None):
    """Columns added to a test's CSV: `names` in its header and cells(k, row) in its k-th row
    (a list, inserted at `at`, else appended; cells may also edit the row it is given)."""
    data = list(csv.reader(open(path)))
    for k, r in enumerate([data[0]] + data[1:]):
        new = names if k == 0 else [str(c) for c in cells(k - 1, r)]
        if at is None:
            r += new
        else:
            r[at:at] = new
    write_csv(path, data[0], data[1:])


def md_gain_curves_with(d, values, column, per_curve):
    """MD gain curve folders over `values`, each with `column` set to its own per_curve[i]
    (beside the gain, at every point)."""
    gain_curve_folders(d, values, n=len(per_curve))
    for i, v in enumerate(per_curve):
        write_json(os.path.join(d, f"curve{i}", "summary.json"), {"method": "md"})
        add_columns(os.path.join(d, f"curve{i}", "sweep.csv"), [column],
                    lambda k, r, v=v: [v], at=4)


def make_gain_curves(d):
    gain_curve_folders(d, [1e-9, 1e-8, 1e-7, 1e-6, 1e-5])
    write_json(os.path.join(d, "summary.json"),
               {"curves": 3, "labels": ["p = 0.1", "p = 0.032", "p = 0.01"],
                "over": "drive.amplitude", "x_axis": A_AXIS, "title": "G vs A0",
                "png": "gain_curves.png"})


def make_gain_ratio(d):
    ps = [0.02, 0.04, 0.06, 0.08, 0.1]
    gain_curve_folders(d, ps, pressure=lambda x: x)
    write_json(os.path.join(d, "summary.json"),
               {"curves": 3, "labels": ["m 10", "m 3", "m 1"], "over": "pressure.target",
                "x_axis": P_AXIS, "title": "ratio", "png": "gain_ratio.png"})


def make_gain_ratio_pon(d):
    ps = [0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.29]
    gain_curve_folders(d, ps, pressure=lambda x: x)
    write_json(os.path.join(d, "summary.json"),
               {"curves": 3, "labels": ["omega0 = 14.9", "13.1", "15.7"], "over": "pressure.target",
                "x_axis": P_AXIS, "p_on": [0.29, 0.1, 0.02], "title": "G vs p",
                "png": "gain_ratio_pon.png"})


def make_switch(d):
    write_csv(os.path.join(d, "switch.csv"), ["t_minus_tstar_periods", "F1_on_to_off",
                                              "F1_off_to_on"],
              [[t, 2e-8 if t < 30 else 2e-10, 2e-10 if t < 20 else 2e-8]
               for t in range(-2000, 3000, 2)])
    write_json(os.path.join(d, "summary.json"),
               {"mode": "step", "damping": 1e-3, "F1_on": 2e-8, "F1_off": 2e-10,
                "t_s1_periods": 31.0, "t_s1_error_periods": 6.0, "t_s2_periods": 21.0,
                "t_s2_error_periods": 5.0, "p_on": 0.1, "p_off": 0.032, "window_periods": 10})


def make_switch_sweep(d):
    write_csv(os.path.join(d, "sweep.csv"),
              ["value", "F1_on", "F1_off", "t_s1_periods", "t_s1_error_periods", "t_s2_periods",
               "t_s2_error_periods", "contacts_changed", "network", "status"],
              sweep_rows([1e-3, 3e-3, 1e-2, 3e-2],
                         [lambda x: 2e-8, lambda x: 2e-10, lambda x: 0.1 / x, lambda x: 1.0,
                          lambda x: 0.05 / x, lambda x: 1.0]))
    write_json(os.path.join(d, "summary.json"), {"over": "dynamics.damping", "x_axis": B_AXIS,
                                                 "title": "switching times vs b"})


def make_switch_sweep_with_floor(d):
    """make_switch_sweep whose points say their window and hop (W + h = 12 periods)."""
    make_switch_sweep(d)
    j = json.load(open(os.path.join(d, "summary.json")))
    j["points"] = [{"value": b, "status": "ok", "window_periods": 10.0, "hop_periods": 2.0}
                   for b in (1e-3, 3e-3, 1e-2, 3e-2)]
    write_json(os.path.join(d, "summary.json"), j)


def make_fourier(d):
    for name, scale in (("fourier_on.csv", 1.0), ("fourier_off.csv", 0.01)):
        write_csv(os.path.join(d, name), ["omega", "F1", "F3"],
                  [[0.1 * k, scale / (1 + (0.1 * k - 14.9) ** 2), 1.0 / (1 + (0.1 * k - 14.9) ** 2)]
                   for k in range(1, 300)])
    write_json(os.path.join(d, "summary.json"), {"on": {"pressure": 0.1}, "off": {"pressure": 0.032},
                                                 "png": "fourier.png"})


CONVERGENCE_KEYS = ["gain.periods", "omega0 Delta / 2 pi", "dynamics.steps_per_period"]


def make_convergence(d):
    write_csv(os.path.join(d, "convergence.csv"),
              ["axis", "value", "gain", "rel_error_vs_linear", "own_error_estimate",
               "wall_seconds"],
              [[a, 10 ** k, 1.0 + 10 ** -k, 10 ** -k, 3 * 10 ** -k, 0.1 * 10 ** k]
               for a in range(3) for k in range(1, 5)])
    write_json(os.path.join(d, "summary.json"),
               {"axes": CONVERGENCE_KEYS,
                "points": [{"axis": "gain.periods", "gain_linear": 1.0}],
                "scene": {"description": "N = 30 device", "pressure": {"target": 0.1},
                          "drive": {"omega": 14.9}}})


def make_band_knobs(d):
    write_csv(os.path.join(d, "band_knobs.csv"), ["ratio", "n_kk_over_n", "mean_w", "std_w"],
              [[r, k / 30, 3 - 0.1 * k, 0.1] for r in (10, 3) for k in range(10)])
    write_json(os.path.join(d, "summary.json"), {"title": "band gap vs N_kk",
                                                 "png": "band_knobs.png"})


def make_nkkvst(d):
    rows = []
    for c in range(4):
        for b in range(-20, -8):
            t = 10 ** ((b + 0.5) / 4)
            rows.append([c, (b + 0.5) / 4, t, 0.3 + 0.01 * b + 0.02 * c, 0.01, 10,
                         0.8 - 0.001 * b, 0.002])
    write_csv(os.path.join(d, "nkkvst.csv"), ["curve", "log10_t", "temperature", "nkk_over_n",
                                              "stderr", "ics", "phi", "phi_stderr"], rows)
    curves = [{"label": lab, "knobs_per_grain": n, "method": m,
               "random_placement_final_nkk_over_n": {"mean": 0.2, "stderr": 0.01}}
              for lab, n, m in (("n = 3, cooling", 3, "cooling"),
                                ("n = 3, umbrella", 3, "umbrella sampling"),
                                ("n = 6, cooling", 6, "cooling"),
                                ("n = 6, umbrella", 6, "umbrella sampling"))]
    paired = [{"umbrella": "n = %d, umbrella" % n, "cooling": "n = %d, cooling" % n,
               "knobs_per_grain": n, "pairs": 6, "pairs_with_the_same_melt": 6,
               "umbrella_minus_cooling": {"mean": -0.0123, "stderr": 0.0046}} for n in (3, 6)]
    write_json(os.path.join(d, "summary.json"), {"title": "N = 6 x 5, 6 ICs per curve",
                                                 "curves": curves, "paired": paired,
                                                 "png": "NkkvsT.png"})


def make_crystallize(d, ics=4):
    nkk, ens = [], []
    for ic in range(ics):
        for k in range(60):
            t = 1e-3 * 10 ** (-k / 15)
            nkk.append([ic, 10 * k, t, 0.4 - 0.002 * k + 0.01 * ic])
            ens.append([ic, 10 * k, 40.0 - 0.05 * k, 23.5 / (40.0 - 0.05 * k), 0 if k < 5 else 1, 0])
    write_csv(os.path.join(d, "crystallize.csv"), ["ic", "time", "temperature", "nkk_over_n"], nkk)
    write_csv(os.path.join(d, "crystallize_ensemble.csv"),
              ["ic", "time", "area", "packing_fraction", "phase", "round"], ens)
    write_json(os.path.join(d, "summary.json"),
               {"method": "cooling", "ensemble": "constant pressure", "n_grains": 30,
                "n_knobbed": 9, "knobs_per_grain": 3, "initial_conditions": [{}] * ics,
                "random_placement_final_nkk_over_n": {"mean": 0.22, "stderr": 0.004}})


def make_crystallize_sweep(d):
    write_csv(os.path.join(d, "sweep.csv"),
              ["value", "liquid_nkk_over_n", "liquid_stderr", "final_nkk_over_n", "final_stderr",
               "final_packing_fraction", "contacts_changed", "network", "status"],
              [[b, 0.25, 0.01, 0.2 + b, 0.02, 0.9 - b, 0, 0, "ok"] for b in (0.03, 0.05, 0.1)])
    write_json(os.path.join(d, "summary.json"),
               {"over": "crystallize.damping", "measure": "crystallize",
                "x_axis": {"key": "crystallize.damping", "symbol": "cooling damping $b$",
                           "unit": "mass / time", "label": "cooling damping $b$ [mass / time]"}})


def make_knobs(d):
    rows = []
    for n in (0, 3, 6):
        rows.append([n, 0, 0.0, 0.0, 1.0])
        for k in range(n):
            a = 2 * math.pi * k / n
            rows.append([n, k + 1, 0.5 * math.cos(a), 0.5 * math.sin(a), 0.1547])
    write_csv(os.path.join(d, "knob_sites.csv"), ["n_knobs", "site", "x", "y", "diameter"], rows)
    write_json(os.path.join(d, "summary.json"),
               {"grains": [{"n_knobs": 0}, {"n_knobs": 3}, {"n_knobs": 6}],
                "knob_diameter_over_sigma": 0.1547, "png": "Knobs.png"})


def make_packings(d):
    write_configuration(os.path.join(d, "packing_0.xyz"), device_grains())
    write_configuration(os.path.join(d, "packing_1.xyz"), device_grains())
    write_json(os.path.join(d, "summary.json"),
               {"packings": [{"file": "packing_0.xyz", "label": "(a)", "n_heavy": 12,
                              "n_light": 13},
                             {"file": "packing_1.xyz", "label": "(b)", "n_heavy": 12,
                              "n_light": 13}],
                "title": "N = 5 x 5", "png": "EigenFreq.png"})


def make_three_port(d):
    write_configuration(os.path.join(d, "packing_0.xyz"), device_grains())
    write_configuration(os.path.join(d, "snapshot.xyz"), device_grains())
    for name in ("contacts_0.csv", "snapshot_contacts.csv", "broken.csv"):
        write_csv(os.path.join(d, name), ["i", "j"], [[0, 1], [1, 2]])
    write_csv(os.path.join(d, "broken_timeline.csv"), ["period", "max_broken"],
              [[p, p % 5] for p in range(100)])
    write_json(os.path.join(d, "summary.json"),
               {"ports": {"output": 24, "control": 12, "input": 2},
                "a": [{"file": "packing_0.xyz", "contacts_file": "contacts_0.csv", "label": "p = 0.1",
                       "n_contacts": 60}],
                "b": {"snapshot_file": "snapshot.xyz", "pressure": 1e-6, "amplitude": 1e-6,
                      "omega": 16, "max_broken": 4, "n_contacts_undriven": 60,
                      "max_broken_at_periods": 40, "paper_lost_contacts": 4},
                "title": "device", "png": "ThreePort.png"})


def make_knobs_config(d):
    bodies = [{"x": 0.5 + i, "y": 0.5 + j, "theta": 0.1, "knobbed": (i + j) % 3 == 0}
              for i in range(5) for j in range(4)]
    snap = {"box": {"lx": 5.0, "ly": 4.0, "periodic_x": True, "periodic_y": True}, "sigma": 1.0,
            "knob_diameter": 0.1547, "knob_offset": 0.5, "knobs_per_grain": 3, "bodies": bodies,
            "kk_pairs": [[0, 3]], "nkk": 1, "wanted_nkk": 1}
    write_json(os.path.join(d, "snapshots.json"), [snap, snap])
    write_json(os.path.join(d, "summary.json"), {"title": "N = 5 x 4 (9 with 3 knobs)",
                                                 "png": "Knobs_config.png"})


def make_nkkvst_protocols(d):
    pts = []
    for sel in ("instantaneous", "inherent"):
        paired = [{"knobs_per_grain": n, "pairs": 8, "pairs_with_the_same_melt": 8,
                   "umbrella_minus_cooling": {"mean": -0.01 * (n + 1), "stderr": 0.01}}
                  for n in (0, 3, 6)]
        pts.append({"sets": ["crystallize.selection=" + sel, "crystallize.copies=8"],
                    "curves": [], "paired": paired})
    write_json(os.path.join(d, "summary.json"), {"title": "N = 6 x 5, 8 ICs per curve",
                                                 "points": pts, "png": "NkkvsT_protocols.png"})


BUILDERS = {
    "spectrum": make_spectrum, "spectra": make_spectra, "sweep": make_sweep, "vacf": make_vacf,
    "gain_sweep": make_gain_sweep, "gain_curves": make_gain_curves, "gain_ratio": make_gain_ratio,
    "gain_ratio_pon": make_gain_ratio_pon, "switch": make_switch, "switch_sweep": make_switch_sweep,
    "fourier": make_fourier, "convergence": make_convergence, "band_knobs": make_band_knobs,
    "nkkvst": make_nkkvst, "crystallize": make_crystallize, "knobs": make_knobs,
    "packings": make_packings, "three_port": make_three_port, "knobs_config": make_knobs_config,
    "nkkvst_protocols": make_nkkvst_protocols, "crystallize_sweep": make_crystallize_sweep,
}
# Drawings of packings: axes without ticks; their checks are the title and the files.
DRAWINGS = {"knobs", "packings", "knobs_config"}


# Tiny runs: one point (or none), zero gains, times never crossed, T = 0. Every kind draws them
# without a crash; a log axis with nothing positive to draw falls back to linear and says so.

def tiny_sweep(d, columns, values, over="pressure.target", axis=P_AXIS, **extra):
    write_csv(os.path.join(d, "sweep.csv"), ["value"] + list(columns) +
              ["contacts_changed", "network", "status"],
              [[v] + [columns[c] for c in columns] + [0, 0, "ok"] for v in values])
    write_json(os.path.join(d, "summary.json"), dict({"over": over, "x_axis": axis}, **extra))


def tiny_spectrum(d):
    write_csv(os.path.join(d, "spectrum.csv"), ["k", "omega"], [[1, 0.0]])
    write_json(os.path.join(d, "summary.json"), {"n_grains": 1, "pressure": 0.0})


def tiny_spectra(d):
    write_csv(os.path.join(d, "spectra.csv"), ["variant", "k", "omega"], [[0, 1, 0.0]])
    write_json(os.path.join(d, "summary.json"), {"labels": ["one"], "lines": [], "title": ""})


def tiny_sweep_kind(d):
    tiny_sweep(d, {"pressure": 0.0, "gap_width": 0.0, "gap_low": 0.0, "gap_high": 0.0},
               [10.0], "masses.ratio", RATIO_AXIS)


def tiny_vacf(d):
    write_csv(os.path.join(d, "vacf.csv"), ["k0_per_n", "omega", "D"], [[1e-10, 0.0, 0.0]])
    write_json(os.path.join(d, "summary.json"), {})


def tiny_gain_sweep(d):
    tiny_sweep(d, {"pressure": 0.1, "gain": 0.0, "error_estimate": 0.0, "gain_linear": 0.0},
               [14.9], "drive.omega", OMEGA_AXIS, method="md")


def tiny_curves(d, over_values, pressure=0.1, n=2):
    for i in range(n):
        os.makedirs(os.path.join(d, f"curve{i}"))
        write_csv(os.path.join(d, f"curve{i}", "sweep.csv"),
                  ["value", "pressure", "gain", "error_estimate", "contacts_changed", "network",
                   "status"], [[v, pressure if pressure is not None else v, 0.0, 0.0, 0, 0, "ok"]
                               for v in over_values])


def tiny_gain_curves(d):
    tiny_curves(d, [1e-6])
    write_json(os.path.join(d, "summary.json"),
               {"curves": 2, "labels": ["a", "b"], "over": "drive.amplitude", "x_axis": A_AXIS})


def tiny_gain_ratio(d):
    tiny_curves(d, [0.1], pressure=None)
    write_json(os.path.join(d, "summary.json"),
               {"curves": 2, "labels": ["a", "b"], "over": "pressure.target", "x_axis": P_AXIS})


def tiny_gain_ratio_pon(d):
    tiny_curves(d, [0.05, 0.1], pressure=None)
    write_json(os.path.join(d, "summary.json"),
               {"curves": 2, "labels": ["a", "b"], "over": "pressure.target", "x_axis": P_AXIS,
                "p_on": [0.1]})


def tiny_switch(d):
    write_csv(os.path.join(d, "switch.csv"), ["t_minus_tstar_periods", "F1_on_to_off",
                                              "F1_off_to_on"], [[0.0, 0.0, 0.0]])
    write_json(os.path.join(d, "summary.json"),
               {"mode": "step", "damping": 1e-3, "F1_on": 0.0, "F1_off": 0.0,
                "t_s1_periods": -1.0, "t_s1_error_periods": 0.0, "t_s2_periods": -1.0,
                "t_s2_error_periods": 0.0, "window_periods": 10})


def tiny_switch_sweep(d):
    tiny_sweep(d, {"F1_on": 0.0, "F1_off": 0.0, "t_s1_periods": -1.0, "t_s1_error_periods": 0.0,
                   "t_s2_periods": -1.0, "t_s2_error_periods": 0.0}, [1e-3],
               "dynamics.damping", B_AXIS)


def tiny_fourier(d):
    write_csv(os.path.join(d, "fourier_on.csv"), ["omega", "F1", "F3"], [[1.0, 0.0, 0.0]])
    write_json(os.path.join(d, "summary.json"), {"on": {"pressure": 0.1}})


def tiny_convergence(d):
    write_csv(os.path.join(d, "convergence.csv"),
              ["axis", "value", "gain", "rel_error_vs_linear", "wall_seconds"],
              [[0, 100, 0.0, 0.0, 0.0]])
    write_json(os.path.join(d, "summary.json"), {"axes": ["T", "Delta", "dt"]})


def tiny_band_knobs(d):
    write_csv(os.path.join(d, "band_knobs.csv"), ["ratio", "n_kk_over_n", "mean_w", "std_w"],
              [[10, 0.0, 0.0, 0.0]])
    write_json(os.path.join(d, "summary.json"), {"title": ""})


def tiny_nkkvst(d):
    write_csv(os.path.join(d, "nkkvst.csv"), ["curve", "log10_t", "temperature", "nkk_over_n",
                                              "stderr", "ics", "phi", "phi_stderr"],
              [[0, 0.0, 0.0, 0.0, 0.0, 3, 0.0, 0.0]])
    write_json(os.path.join(d, "summary.json"),
               {"title": "", "curves": [{"label": "n = 3, cooling", "knobs_per_grain": 3,
                                         "method": "cooling"}]})


def tiny_crystallize(d):
    write_csv(os.path.join(d, "crystallize.csv"), ["ic", "time", "temperature", "nkk_over_n"],
              [[0, 0.0, 0.0, 0.0]])
    write_csv(os.path.join(d, "crystallize_ensemble.csv"),
              ["ic", "time", "area", "packing_fraction", "phase", "round"],
              [[0, 0.0, 30.0, 0.8, 0, 0]])
    write_json(os.path.join(d, "summary.json"), {"initial_conditions": [{}]})


def tiny_knobs_config(d):
    write_json(os.path.join(d, "snapshots.json"), [])
    write_json(os.path.join(d, "summary.json"), {"title": ""})


def tiny_packings(d):
    write_json(os.path.join(d, "summary.json"), {"packings": [], "title": ""})


TINY = dict(BUILDERS, spectrum=tiny_spectrum, spectra=tiny_spectra, sweep=tiny_sweep_kind,
            vacf=tiny_vacf, gain_sweep=tiny_gain_sweep, gain_curves=tiny_gain_curves,
            gain_ratio=tiny_gain_ratio, gain_ratio_pon=tiny_gain_ratio_pon, switch=tiny_switch,
            switch_sweep=tiny_switch_sweep, fourier=tiny_fourier, convergence=tiny_convergence,
            band_knobs=tiny_band_knobs, nkkvst=tiny_nkkvst, crystallize=tiny_crystallize,
            knobs_config=tiny_knobs_config, packings=tiny_packings)


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


def test_every_kind_has_a_synthetic_folder():
    assert set(BUILDERS) == set(plot.KINDS)


def is_drawing_axis(ax):
    return not ax.axison or (not ax.get_xticks().size and not ax.get_yticks().size)


def labelled_artists(ax):
    return [a for a in ax.lines + ax.containers + ax.patches + ax.collections
            if not a.get_label().startswith("_")]


def draws_something(artist, ax):
    if isinstance(artist, ErrorbarContainer):
        artist = artist.lines[0]
    if not isinstance(artist, Line2D):
        return True
    for x, y in zip(artist.get_xdata(), artist.get_ydata()):
        x, y = float(x), float(y)
        if not (math.isfinite(x) and math.isfinite(y)):
            continue
        if (ax.get_xscale() == "log" and x <= 0) or (ax.get_yscale() == "log" and y <= 0):
            continue
        return True
    return False


def style_of(artist):
    line = artist.lines[0] if isinstance(artist, ErrorbarContainer) else artist
    if not isinstance(line, Line2D) or len(line.get_xdata()) < 2:
        return None  # a single marked point (a switching time) is not a curve
    # A curve's faded twin (its points not resolved, named so) and marks at the frame's edge
    # (a bar's end beyond the axis) share its colour on purpose: they are not other curves.
    if (line.get_alpha() or 1.0) < 1.0 or line.get_transform() is not line.axes.transData:
        return None
    return (line.get_color(), line.get_marker(), line.get_linestyle())


def titles(fig):
    t = [ax.title for ax in fig.axes]
    return t + [fig._suptitle] if fig._suptitle is not None else t


def _outside(fig, kind, what, artists):
    """Each artist of `artists` (title or legend, with its name in messages) that runs outside
    the figure (cut off at an edge of the PNG)."""
    errors = []
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    box = fig.bbox
    for name, a in artists:
        e = a.get_window_extent(r)
        if e.x0 < box.x0 - 1 or e.x1 > box.x1 + 1 or e.y0 < box.y0 - 1 or e.y1 > box.y1 + 1:
            errors.append(f"{kind}: the {what} {name} runs outside the figure "
                          f"({e.x0:.0f}..{e.x1:.0f} x {e.y0:.0f}..{e.y1:.0f} of {box.width:.0f} x "
                          f"{box.height:.0f})")
    return errors


def titles_inside(fig, kind):
    """Every title lies inside the figure (none is cut off at an edge)."""
    return _outside(fig, kind, "title", [(f"'{t.get_text()[:40]}...'", t) for t in titles(fig)
                                         if t.get_text().strip()])


def legends_inside(fig, kind):
    """Every legend lies inside the figure (none is cut off at an edge of the PNG)."""
    legends = [leg for leg in [ax.get_legend() for ax in fig.axes] + list(fig.legends)
               if leg is not None and leg.get_visible()]
    return _outside(fig, kind, "legend",
                    [(f"('{leg.get_texts()[0].get_text()[:30] if leg.get_texts() else ''}'...)",
                      leg) for leg in legends])


def tick_labels_apart(fig, kind):
    """No two tick labels of one axis overlap (14.35014.375... on a narrow panel)."""
    errors = []
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    for n, ax in enumerate(fig.axes):
        for axis in (ax.xaxis, ax.yaxis):
            lo, hi = sorted(ax.get_xlim() if axis is ax.xaxis else ax.get_ylim())
            boxes = [(t.label1.get_text(), t.label1.get_window_extent(r))
                     for t in axis.get_major_ticks()
                     if t.label1.get_visible() and t.label1.get_text() and lo <= t.get_loc() <= hi]
            for i in range(len(boxes)):
                for j in range(i + 1, len(boxes)):
                    (ta, a), (tb, b) = boxes[i], boxes[j]
                    if a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1:
                        errors.append(f"{kind}, panel {n}: tick labels '{ta}' and '{tb}' of the "
                                      f"{axis.axis_name} axis overlap")
    return errors


def check_figure(kind, fig, d):
    errors = []
    fig.canvas.draw()
    for n, ax in enumerate(fig.axes):
        where = f"{kind}, panel {n}"
        if is_drawing_axis(ax):
            continue
        if not ax.get_xlabel() and not any(o is not ax and o.get_xlabel() for o in
                                           ax.get_shared_x_axes().get_siblings(ax)):
            errors.append(f"{where}: no x label")
        if not ax.get_ylabel():
            errors.append(f"{where}: no y label")
        for k in KEYS:
            for lab in (ax.get_xlabel(), ax.get_ylabel()):
                if k in lab:
                    errors.append(f"{where}: the axis label names the key {k}: {lab}")
        # Legends: every entry has text and an artist of that label that draws something.
        leg = ax.get_legend()
        if leg is not None:
            arts = {a.get_label(): a for a in labelled_artists(ax)}
            for t in leg.get_texts():
                text = t.get_text()
                if not text.strip():
                    errors.append(f"{where}: an empty legend entry")
                elif text in arts and not draws_something(arts[text], ax):
                    errors.append(f"{where}: legend entry '{text}' draws nothing")
            # One colour and one marker per marked curve of the legend.
            styles = [style_of(arts[t.get_text()]) for t in leg.get_texts() if t.get_text() in arts]
            marked = [s for s in styles if s and s[1] not in ("None", "", " ", None)]
            colours = [s[0] for s in marked]
            if len(set(colours)) != len(colours):
                errors.append(f"{where}: two marked curves share a colour: {marked}")
            if len({s[1] for s in marked}) != len(marked):
                errors.append(f"{where}: two marked curves share a marker: {marked}")
        # Log axes: at least three labelled ticks in view.
        for axis, lim, scale in ((ax.xaxis, ax.get_xlim(), ax.get_xscale()),
                                 (ax.yaxis, ax.get_ylim(), ax.get_yscale())):
            if scale != "log":
                continue
            lo, hi = sorted(lim)
            shown = [t for t in axis.get_major_ticks()
                     if t.label1.get_visible() and t.label1.get_text()
                     and lo * (1 - 1e-9) <= t.get_loc() <= hi * (1 + 1e-9)]
            if len(shown) < 3:
                errors.append(f"{where}: log axis {axis.axis_name} over [{lo:.3g}, {hi:.3g}] "
                              f"labels {len(shown)} ticks")
    errors += titles_inside(fig, kind)
    errors += legends_inside(fig, kind)
    errors += tick_labels_apart(fig, kind)
    png = [f for f in os.listdir(d) if f.endswith(".png")]
    if len(png) != 1:
        errors.append(f"{kind}: {len(png)} PNG files: {png}")
    else:
        stem = png[0][:-4]
        if not os.path.exists(os.path.join(d, stem + ".svg")):
            errors.append(f"{kind}: no {stem}.svg beside {stem}.png")
        h, w = matplotlib.image.imread(os.path.join(d, png[0])).shape[:2]
        fw, fh = fig.get_size_inches()
        if abs(w - fw * 200) > 2 or abs(h - fh * 200) > 2:
            errors.append(f"{kind}: PNG of {w} x {h} pixels, not 200 dpi of {fw} x {fh} in")
    return errors


@pytest.mark.parametrize("kind", sorted(BUILDERS))
def test_kind_is_labelled_with_units_and_clean_legends(kind, tmp_path):
    d = str(tmp_path)
    BUILDERS[kind](d)
    fig = plot.KINDS[kind](d)
    assert fig is not None, f"plot.{kind} returns no Figure"
    errors = check_figure(kind, fig, d)
    if kind in DRAWINGS:
        titles = [ax.get_title() for ax in fig.axes] + [fig._suptitle.get_text()
                                                         if fig._suptitle else ""]
        if not any(titles):
            errors.append(f"{kind}: a drawing without a title")
    assert not errors, "\n".join(errors)


@pytest.mark.parametrize("kind,axis", [("sweep", RATIO_AXIS), ("gain_sweep", OMEGA_AXIS),
                                       ("switch_sweep", B_AXIS), ("gain_curves", A_AXIS),
                                       ("gain_ratio_pon", P_AXIS)])
def test_swept_axis_is_the_label_grains_wrote(kind, axis, tmp_path):
    d = str(tmp_path)
    BUILDERS[kind](d)
    fig = plot.KINDS[kind](d)
    assert fig.axes[0].get_xlabel() == axis["label"]


def test_units_on_the_quantities(tmp_path):
    for kind, want in (("spectrum", FREQ), ("sweep", FREQ), ("band_knobs", FREQ),
                       ("switch", "drive periods"), ("switch_sweep", "drive periods"),
                       ("nkkvst", r"\epsilon")):
        d = str(tmp_path / kind)
        os.makedirs(d)
        BUILDERS[kind](d)
        ax = plot.KINDS[kind](d).axes[0]
        assert want in ax.get_xlabel() + ax.get_ylabel(), (kind, ax.get_xlabel(), ax.get_ylabel())


def test_control_grain_sweep_draws_dpdr(tmp_path):
    d = str(tmp_path)
    make_dpdr(d)
    fig = plot.sweep(d)
    errors = check_figure("sweep (dpdr)", fig, d)
    assert not errors, "\n".join(errors)
    assert "p_{on}" in fig.axes[0].get_ylabel()
    # Without a figure title, the sweep's own names the points as the x axis does (positive),
    # and as typed (the sign flip alone read as a mistake).
    j = json.load(open(os.path.join(d, "summary.json")))
    del j["title"]
    write_json(os.path.join(d, "summary.json"), j)
    title = plot.sweep(d).axes[0].get_title()
    assert "7 points from 1e-07 to 0.1 (pressure.control_delta from -0.1 to -1e-07)" in \
        " ".join(title.split()), title
    ax = plot.sweep(d).axes[0]
    assert not [t for t in ax.texts if t.get_gid() == "no-contact-lost"]  # the line is drawn
    # No contact lost anywhere (the device at p_on = 0.1): the missing line is explained.
    data = list(csv.reader(open(os.path.join(d, "sweep.csv"))))
    i = data[0].index("control_grain_contacts")
    for r in data[1:]:
        r[i] = "6"
    write_csv(os.path.join(d, "sweep.csv"), data[0], data[1:])
    ax = plot.sweep(d).axes[0]
    note = [t.get_text() for t in ax.texts if t.get_gid() == "no-contact-lost"]
    assert note and "keeps its 6 contacts" in note[0], note


def test_md_gain_sweep_lists_no_invisible_linear_response(tmp_path):
    d = str(tmp_path)
    make_gain_sweep_md(d)
    ax = plot.gain_sweep(d).axes[0]
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "linear response" not in texts, texts


def test_undetermined_gains_are_faded_unjoined_and_kept_off_the_axis(tmp_path):
    # Rows whose error is not below their value (a drive under the output's floor) are not drawn
    # as measured points: no line through them, no bar, faded; one of 1e281 does not stretch the
    # axis, and the legend counts it.
    d = str(tmp_path)
    make_gain_sweep(d, linear=False, off=True)
    p = os.path.join(d, "sweep.csv")

    def cells(k, r):
        if k == 0:  # far beyond every determined value
            r[2], r[3] = "1.5e281", "1e290"
        if k == 1:  # within the axis
            r[2], r[3] = "0.5", "7"
        return [0 if k < 2 else 1, 1, 0 if k < 2 else 1]
    add_columns(p, ["determined", "off_determined", "ratio_determined"], cells)
    fig = plot.gain_sweep(d)
    ax = fig.axes[0]
    faded = [l for l in ax.lines if l.get_gid() == "undetermined"]
    assert len(faded) == 1 and list(faded[0].get_xdata()) == [14.25], faded
    assert faded[0].get_marker() == "d"  # not the measured points' circles
    assert ax.get_ylim()[1] < 1e3, ax.get_ylim()
    edge = [l for l in ax.lines if l.get_gid() == "undetermined-off-axis"]
    assert len(edge) == 1 and list(edge[0].get_xdata()) == [14.0] and \
        edge[0].get_marker() == "^", edge
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(t.startswith("not determined (error") for t in texts), texts
    assert any("beyond the axis" in t for t in texts), texts
    # The on state's joined line and bars leave both rows out.
    for line in ax.lines:
        if line.get_gid() != "undetermined" and line.get_label() != "_nolegend_":
            xs = [float(x) for x in line.get_xdata()]
            if len(xs) > 1:
                assert 14.0 not in xs and 14.25 not in xs, (line.get_label(), xs)
    # The ratio panel: both rows faded (the second within the axis), the x range the gains'.
    rax = fig.axes[1]
    assert [l for l in rax.lines if l.get_gid() == "undetermined"]
    assert rax.get_xlim() == ax.get_xlim()


def test_switch_time_axis_shows_the_transient(tmp_path):
    d = str(tmp_path)
    make_switch(d)
    ax = plot.switch(d).axes[0]
    assert ax.get_xscale() == "symlog"
    # The first 50 periods after the switch take a good part of the axis, not 1% of it.
    tr = ax.xaxis.get_transform()
    lo, hi = ax.get_xlim()
    span = tr.transform([hi])[0] - tr.transform([lo])[0]
    assert (tr.transform([50.0])[0] - tr.transform([0.0])[0]) / span > 0.1


def test_crystallize_panels_and_random_placement(tmp_path):
    d = str(tmp_path)
    make_crystallize(d)
    fig = plot.crystallize(d)
    assert len(fig.axes) == 2
    assert "N_{kk}/N" in fig.axes[0].get_ylabel()
    assert r"\phi" in fig.axes[1].get_ylabel()
    texts = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any("random placement" in t and "0.220" in t for t in texts), texts
    assert "4 initial conditions" in fig._suptitle.get_text()


def test_nkkvst_has_the_phi_panel_and_distinct_curves(tmp_path):
    d = str(tmp_path)
    make_nkkvst(d)
    fig = plot.nkkvst(d)
    assert len(fig.axes) == 2
    assert r"\phi" in fig.axes[1].get_ylabel()
    texts = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any("random placement" in t for t in texts), texts
    title = fig.axes[0].get_title().replace("\n", " ")
    assert "paired" in title and "n = 3: -0.012" in title and "0.005" in title, title
    # Cooling and umbrella sampling of one n share a hue (dark and light), n's differ.
    hue = {}
    for bars in fig.axes[0].containers:
        if not bars.get_label().startswith("_"):
            hue[bars.get_label()] = bars.lines[0].get_color()
    assert plot.PAIRED.index(hue["n = 3, umbrella"]) == 0, hue
    assert plot.PAIRED.index(hue["n = 3, cooling"]) == 1, hue
    assert plot.PAIRED.index(hue["n = 6, umbrella"]) == 2, hue
    assert plot.PAIRED.index(hue["n = 6, cooling"]) == 3, hue


@pytest.mark.parametrize("kind", sorted(TINY))
def test_tiny_runs_draw_without_a_crash(kind, tmp_path, capsys):
    d = str(tmp_path)
    TINY[kind](d)
    fig = plot.KINDS[kind](d)
    assert fig is not None
    err = capsys.readouterr().err
    for n, ax in enumerate(fig.axes):
        notes = [t.get_text() for t in ax.texts if t.get_gid() == "linear-note"]
        for which, scale in (("x", ax.get_xscale()), ("y", ax.get_yscale())):
            if scale == "log":
                assert any(v > 0 for v in plot._data_values(ax, which)), (kind, n, which)
            elif any(f"{which}: " in t for t in notes):
                assert "linear axis" in err, (kind, err)
    pngs = [f for f in os.listdir(d) if f.endswith(".png")]
    assert len(pngs) == 1 and os.path.exists(os.path.join(d, pngs[0][:-4] + ".svg")), pngs


def test_a_log_axis_without_positive_values_is_linear_and_says_so(tmp_path, capsys):
    d = str(tmp_path)
    tiny_nkkvst(d)
    fig = plot.nkkvst(d)
    ax = fig.axes[0]
    assert ax.get_xscale() == "linear"
    notes = [t.get_text() for t in ax.texts if t.get_gid() == "linear-note"]
    assert notes and "no positive values" in notes[0], notes
    assert "drawn on a linear axis" in capsys.readouterr().err


SWEEP_KINDS = ("sweep", "gain_sweep", "switch_sweep", "gain_curves", "gain_ratio",
               "gain_ratio_pon")
LONG = ("pattern ($d$), N = 10 x 10, p = 0.001, $m_L/m_S$ from 1 to 1000, sixteen points on a "
        "log grid, the widest band gap $w$ of each relaxed packing between its modes, with the "
        r"damping b = 0.001 and A0 = 1e-06, drive frequency $\omega_0$ = 14.9 (paper Fig. BandGap)")


@pytest.mark.parametrize("kind", SWEEP_KINDS + ("dpdr",))
def test_a_sweep_without_a_title_gets_one_from_the_sweep(kind, tmp_path):
    """grains sweep writes no title: the plot says what is measured against what is swept."""
    d = str(tmp_path)
    (make_dpdr if kind == "dpdr" else BUILDERS[kind])(d)
    j = json.load(open(os.path.join(d, "summary.json")))
    j.pop("title", None)
    j.update({"measure": "gain", "sets": ["gain.p_off=0.032"], "scene_source": "/x/device.toml"})
    write_json(os.path.join(d, "summary.json"), j)
    fig = plot.sweep(d) if kind == "dpdr" else plot.KINDS[kind](d)
    text = " ".join(t.get_text() for t in titles(fig)).replace("\n", " ")
    assert " against " in text, text
    axis = j.get("x_axis", {}).get("symbol", j.get("over"))
    if kind == "dpdr":  # its x axis is (sigma_on - sigma_off)/sigma_on = -control_delta
        axis = r"(\sigma_{on} - \sigma_{off}) / \sigma_{on}"
    assert axis in text, (axis, text)
    assert "--set gain.p_off=0.032" in text and "device.toml" in text, text
    assert not titles_inside(fig, kind)


@pytest.mark.parametrize("kind", sorted(BUILDERS))
def test_long_titles_are_wrapped_never_cut(kind, tmp_path):
    d = str(tmp_path)
    BUILDERS[kind](d)
    j = json.load(open(os.path.join(d, "summary.json")))
    j["title"] = LONG
    write_json(os.path.join(d, "summary.json"), j)
    fig = plot.KINDS[kind](d)
    errors = titles_inside(fig, kind)
    assert not errors, "\n".join(errors)
    shown = [t.get_text() for t in titles(fig)]
    if kind in SWEEP_KINDS:  # the whole title, only wrapped at spaces outside $...$
        # (its plain quantities, A0 here, shown as their symbols: plot.symbols)
        assert any(t.replace("\n", " ") == plot.symbols(LONG) and "\n" in t for t in shown), shown
        for t in shown:
            for line in t.split("\n"):
                assert line.count("$") % 2 == 0, line


def lines_within_one_band(fig, band):
    """The joined lines of every panel, each checked to hold points of one band only."""
    errors = []
    for n, ax in enumerate(fig.axes):
        for line in ax.get_lines():
            xs = [float(v) for v in line.get_xdata()]
            if line.get_linestyle() in ("None", "", " ") or len(set(xs)) < 2:
                continue
            if len({band(x) for x in xs}) > 1:
                errors.append(f"panel {n}: a line joins the bands {sorted({band(x) for x in xs})}")
    return errors


def test_band_gap_sweep_draws_each_band_as_its_own_line(tmp_path):
    d = str(tmp_path)
    make_sweep(d)
    fig = plot.sweep(d)
    assert len(fig.axes) == 2, "the gap's width and its edges"
    assert not lines_within_one_band(fig, band_of)
    joined = [l for l in fig.axes[0].get_lines() if len(l.get_xdata()) > 1]
    assert len(joined) == 2, "one line per band"
    texts = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any("above the 30 lowest modes" in t for t in texts) and \
        any("above the 50 lowest modes" in t for t in texts), texts
    assert "edges" in fig.axes[1].get_ylabel()


def test_a_band_gap_sweep_on_an_even_grid_is_drawn_on_a_linear_axis(tmp_path):
    # 0.005:0.4:80 was drawn on a log axis: the points crowded where the rows slide, and the
    # edges' 80 markers drew a staircase. An even grid is drawn evenly, a geometric one on a log
    # axis; the edges carry no marks beyond 30 points.
    d = str(tmp_path)
    grid = [0.005 + (0.4 - 0.005) * k / 79 for k in range(80)]
    write_csv(os.path.join(d, "sweep.csv"),
              ["value", "gap_width", "gap_low", "gap_high", "contacts_changed", "network",
               "status"],
              [[p, 8 - 5 * p, 7 - 5 * p, 15 - 10 * p, 0, 0, "ok"] for p in grid])
    write_json(os.path.join(d, "summary.json"), {"over": "pressure.target", "x_axis": P_AXIS})
    fig = plot.sweep(d)
    assert [a.get_xscale() for a in fig.axes] == ["linear", "linear"]
    assert all(l.get_marker() in (None, "None", "") for l in fig.axes[1].get_lines()
               if len(l.get_xdata()) > 1)
    geometric = [0.005 * 1.1 ** k for k in range(47)]
    write_csv(os.path.join(d, "sweep.csv"),
              ["value", "gap_width", "gap_low", "gap_high", "contacts_changed", "network",
               "status"],
              [[p, 8 - 5 * p, 7 - 5 * p, 15 - 10 * p, 0, 0, "ok"] for p in geometric])
    assert [a.get_xscale() for a in plot.sweep(d).axes] == ["log", "log"]


def test_band_gap_sweep_of_an_older_folder_finds_the_bands_in_spectra_csv(tmp_path):
    d = str(tmp_path)
    make_sweep(d)
    data = list(csv.DictReader(open(os.path.join(d, "sweep.csv"))))
    write_csv(os.path.join(d, "sweep.csv"), [k for k in data[0] if k != "gap_modes_below"],
              [[r[k] for k in r if k != "gap_modes_below"] for r in data])
    modes = []
    for r in data:
        x, low = float(r["value"]), float(r["gap_low"])
        k = band_of(x)
        modes += [[x, i + 1, low * (i + 1) / k] for i in range(k)]  # the k-th mode is gap_low
        modes += [[x, k + 1, float(r["gap_high"])]]
    write_csv(os.path.join(d, "spectra.csv"), ["value", "k", "omega"], modes)
    fig = plot.sweep(d)
    assert not lines_within_one_band(fig, band_of)
    assert len([l for l in fig.axes[0].get_lines() if len(l.get_xdata()) > 1]) == 2


def bar_spans(container, axis):
    """(low, high) of each bar of an error-bar container along x or y."""
    segs = container.lines[2][0].get_segments()
    k = 0 if axis == "x" else 1
    return [tuple(sorted(p[k] for p in seg)) for seg in segs]


def test_switch_times_have_lower_and_upper_errors(tmp_path):
    d = str(tmp_path)
    make_switch(d)
    j = json.load(open(os.path.join(d, "summary.json")))
    j.update({"t_s1_error_lower_periods": 12.0, "t_s1_error_upper_periods": 75.0,
              "t_s2_error_lower_periods": 12.0, "t_s2_error_upper_periods": 30.0})
    write_json(os.path.join(d, "summary.json"), j)
    ax = plot.switch(d).axes[0]
    bars = [c for c in ax.containers if isinstance(c, ErrorbarContainer) and c.has_xerr]
    assert [bar_spans(c, "x")[0] for c in bars] == [(31.0 - 12.0, 31.0 + 75.0),
                                                   (21.0 - 12.0, 21.0 + 30.0)]
    assert "_{-12}^{+75}" in ax.get_title(), ax.get_title()
    assert not [t for t in ax.texts if t.get_gid() == "steady-failed"]


def test_switch_flags_a_failed_steady_state(tmp_path, capsys):
    d = str(tmp_path)
    make_switch(d)
    j = json.load(open(os.path.join(d, "summary.json")))
    j["steady_state"] = {"passed": False, "failed_because": "the off state's F1 drifts by 20%"}
    write_json(os.path.join(d, "summary.json"), j)
    ax = plot.switch(d).axes[0]
    flags = [t.get_text() for t in ax.texts if t.get_gid() == "steady-failed"]
    assert flags and "drifts by 20%" in flags[0], flags
    assert "steady-state check failed" in capsys.readouterr().err


def test_switch_marks_a_time_below_the_resolution(tmp_path):
    # W + h = 12 periods: t_s1 = 31 is resolved, t_s2 = 8 is not; only the latter is starred,
    # and the note says what the star means. With both above, no note.
    d = str(tmp_path)
    make_switch(d)
    j = json.load(open(os.path.join(d, "summary.json")))
    j.update({"hop_periods": 2.0, "t_s2_periods": 8.0})
    write_json(os.path.join(d, "summary.json"), j)
    ax = plot.switch(d).axes[0]
    title = ax.get_title()
    assert "* (off->on)" in title and "* (on->off)" not in title, title
    notes = [t.get_text() for t in ax.texts if t.get_gid() == "resolution-note"]
    assert notes and "W + h = 12 periods" in notes[0], notes
    j["t_s2_periods"] = 21.0
    write_json(os.path.join(d, "summary.json"), j)
    ax = plot.switch(d).axes[0]
    assert not [t for t in ax.texts if t.get_gid() == "resolution-note"]


def test_switch_without_damping_draws_no_switching_time(tmp_path):
    # b = 0: nothing decays, so a crossing of the threshold is no switching time: the title says
    # so, no t_s bar is drawn, and the failed check stands above the axes, off the data.
    d = str(tmp_path)
    make_switch(d)
    j = json.load(open(os.path.join(d, "summary.json")))
    j.update({"damping": 0.0, "switching_times_defined": False,
              "steady_state": {"passed": False,
                               "failed_because": "dynamics.damping = 0: nothing decays"}})
    write_json(os.path.join(d, "summary.json"), j)
    ax = plot.switch(d).axes[0]
    assert "not defined" in ax.get_title(), ax.get_title()
    assert not [c for c in ax.containers if isinstance(c, ErrorbarContainer)]
    flags = [t for t in ax.texts if t.get_gid() == "steady-failed"]
    assert flags and flags[0].get_position()[1] > 1.0, "the flag must sit above the axes"


def test_switch_sweep_draws_sided_errors_and_flags_unsteady_points(tmp_path):
    d = str(tmp_path)
    write_csv(os.path.join(d, "sweep.csv"),
              ["value", "F1_on", "F1_off", "t_s1_periods", "t_s1_error_periods",
               "t_s1_error_lower_periods", "t_s1_error_upper_periods", "t_s2_periods",
               "t_s2_error_periods", "t_s2_error_lower_periods", "t_s2_error_upper_periods",
               "steady_state_passed", "contacts_changed", "network", "status"],
              [[b, 2e-8, 2e-10, 0.05 / b, 30, 12, 20, 0.02 / b, 14, 12, 4,
                0 if b == 4e-3 else 1, 0, 0, "ok"] for b in (1e-3, 2e-3, 4e-3)])
    write_json(os.path.join(d, "summary.json"), {"over": "dynamics.damping", "x_axis": B_AXIS})
    ax = plot.switch_sweep(d).axes[0]
    bars = [c for c in ax.containers if isinstance(c, ErrorbarContainer) and c.has_yerr]
    assert len(bars) == 2
    for c, key, lo, up in ((bars[0], 0.05, 12, 20), (bars[1], 0.02, 12, 4)):
        for (a, b), v in zip(bar_spans(c, "y"), (1e-3, 2e-3, 4e-3)):
            assert abs(a - (key / v - lo)) < 1e-9 and abs(b - (key / v + up)) < 1e-9
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "steady-state check failed" in texts, texts
    flagged = [l for l in ax.get_lines() if l.get_label() == "steady-state check failed"]
    assert list(flagged[0].get_xdata()) == [4e-3]


def test_a_refined_maximum_shows_the_uncertainty_of_its_location(tmp_path):
    d = str(tmp_path)
    make_gain_sweep(d)
    j = json.load(open(os.path.join(d, "summary.json")))
    j["refine"] = {"column": "gain", "bracketed": True, "location": 14.5004, "value": 2.0,
                   "bracket": [14.5001, 14.5009], "width": 8e-4, "error": 1e-3}
    write_json(os.path.join(d, "summary.json"), j)
    ax = plot.gain_sweep(d).axes[0]
    star = [c for c in ax.containers if isinstance(c, ErrorbarContainer) and c.has_xerr]
    assert len(star) == 1
    lo, hi = bar_spans(star[0], "x")[0]
    assert abs(lo - (14.5004 - 5e-4)) < 1e-12 and abs(hi - (14.5004 + 5e-4)) < 1e-12
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("at 14.5004 $\\pm$ 0.0005" in t for t in texts), texts


def test_linear_response_is_drawn_without_error_bars_and_md_with_them(tmp_path):
    """Linear response is exact for the linearised model: no error bar, and the legend says so;
    MD keeps its error bars."""
    for method in ("linear", "md"):
        d = str(tmp_path / method)
        os.makedirs(d)
        make_gain_sweep(d)
        j = json.load(open(os.path.join(d, "summary.json")))
        j["method"] = method
        write_json(os.path.join(d, "summary.json"), j)
        fig = plot.gain_sweep(d)
        for ax in fig.axes:
            bars = [c for c in ax.containers if isinstance(c, ErrorbarContainer) and c.has_yerr]
            texts = [t.get_text() for t in ax.get_legend().get_texts()]
            if method == "linear":
                assert not bars, method
                assert any("exact" in t for t in texts), texts
            else:
                assert bars, method
                assert not any("exact" in t for t in texts), texts
    d = str(tmp_path / "curves")
    os.makedirs(d)
    make_gain_curves(d)
    for i in range(3):
        write_json(os.path.join(d, f"curve{i}", "summary.json"), {"method": "linear"})
    ax = plot.gain_curves(d).axes[0]
    assert not [c for c in ax.containers if isinstance(c, ErrorbarContainer)]
    assert "exact" in ax.get_ylabel()


def test_protocol_map_names_its_keys_and_draws_each_n_at_every_point(tmp_path):
    d = str(tmp_path)
    make_nkkvst_protocols(d)
    fig = plot.nkkvst_protocols(d)
    ax = fig.axes[0]
    assert "selection" in ax.get_xlabel() and "copies" in ax.get_xlabel(), ax.get_xlabel()
    ticks = [t.get_text() for t in ax.get_xticklabels()]
    assert ticks == ["instantaneous\n8", "inherent\n8"], ticks
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert {"n = 0", "n = 3", "n = 6"} <= set(texts), texts
    assert "paired" in ax.get_ylabel()
def test_convergence_has_a_title_one_axis_per_parameter_and_the_stated_error(tmp_path):
    """Each varied parameter on its own axis, labelled with its symbol and unit; legends name
    quantities, never the keys; the stated error is drawn beside the measured one."""
    d = str(tmp_path)
    make_convergence(d)
    fig = plot.convergence(d)
    title = fig._suptitle.get_text().replace("\n", " ")
    assert "Convergence" in title and "N = 30 device" in title and "p = 0.1" in title, title
    xlabels = [ax.get_xlabel() for ax in fig.axes]
    for sym in (r"window $\omega_0 T / 2\pi$ [drive periods]",
                r"sampling interval $\omega_0 \Delta / 2\pi$ [drive periods]",
                r"steps per period $2\pi / \omega_0 \delta t$"):
        assert xlabels.count(sym) == 2, (sym, xlabels)  # the gain's panel and the error's
    assert not any("own unit" in x for x in xlabels), xlabels
    texts = [t.get_text() for ax in fig.axes if ax.get_legend()
             for t in ax.get_legend().get_texts()]
    for key in CONVERGENCE_KEYS + ["gain.sample_every"]:
        assert not any(key in t for t in texts), (key, texts)
    assert any("stated" in t for t in texts) and any("measured" in t for t in texts), texts
    stated = [l for ax in fig.axes for l in ax.get_lines() if l.get_label() == plot.STATED_ERR]
    assert len(stated) == 3
    assert [float(v) for v in stated[0].get_ydata()] == [3 * 10 ** -k for k in range(1, 5)]
    # The gain's bars are the stated error, and G_linear is drawn for reference.
    bars = [c for c in fig.axes[1].containers if isinstance(c, ErrorbarContainer)]
    lo, hi = bar_spans(bars[0], "y")[0]
    assert abs((hi - lo) / 2 - 1.1 * 0.3) < 1e-9


def make_switch_square(d, f1_off=None):
    """A square wave of half period 7 periods after 34 half periods of steady on state."""
    rows_ = []
    for k in range(-34 * 7, 8 * 7 + 1):
        t = k / 7
        on = 1 if t < 0 or int(math.floor(t)) % 2 == 1 or t >= 8 else 0
        early = 9e-10 if t <= -9 else 7.5e-10  # a transient before the last quarter
        rows_.append([t, early if t <= 0 else (7.5e-10 if on else 2e-10), on])
    write_csv(os.path.join(d, "switch.csv"), ["t_over_dt", "F1", "on"], rows_)
    j = {"mode": "square", "damping": 1e-2, "p_on": 0.1, "p_off": 0.032, "omega0": 14.9,
         "amplitude": 1e-6, "window_periods": 10.0, "hop_periods": 2.0,
         "steady_state": {"passed": True, "before_periods_used": 238.0},
         "scene": {"switch": {"half_periods": 7, "cycles": 4, "mode": "square"}}}
    if f1_off:
        j["F1_off"] = f1_off
    write_json(os.path.join(d, "summary.json"), j)


def test_square_wave_switch_has_a_title_a_legend_levels_and_a_readable_time_axis(tmp_path):
    d = str(tmp_path)
    make_switch_square(d)
    fig = plot.switch(d)
    errors = check_figure("switch (square)", fig, d)
    assert not errors, "\n".join(errors)
    title = fig._suptitle.get_text().replace("\n", " ")
    for want in ("Square-wave", "p = 0.1", "0.032", "7 periods", "b = 0.01"):
        assert want in title, (want, title)
    ax_all, ax = fig.axes[0], fig.axes[1]
    leg = ax.get_legend()
    assert leg is not None
    texts = [t.get_text() for t in leg.get_texts()]
    assert any(t.startswith("$F_{1,on}$ = 7.5e-10") for t in texts), texts
    assert any("pressure" in t for t in texts), texts
    # The on/off pressure levels are named on the pressure's axis.
    ax2 = [a for a in fig.axes if a not in (ax_all, ax)][0]
    assert [t.get_text() for t in ax2.get_yticklabels()] == ["off: 0.032", "on: 0.1"]
    # The switching part fills the right panel: it starts 1.5 half periods before t*.
    lo, hi = ax.get_xlim()
    assert lo == -1.5 and hi > 8 and (8 - 0) / (hi - lo) > 0.8
    # The pressure changes at whole multiples of Delta t.
    p = [l for l in ax2.get_lines() if "pressure" in l.get_label()][0]
    xs = [float(x) for x in p.get_xdata()]
    assert 0.0 in xs and 1.0 in xs and 7.0 in xs
    # No off level in summary.json: no threshold, and the panel says why.
    assert not any("threshold" in t for t in texts), texts
    assert "no off level" in ax.get_title()
    # With one, both levels and the threshold are drawn and labelled.
    plt.close("all")
    make_switch_square(d, f1_off=2e-10)
    fig = plot.switch(d)
    texts = [t.get_text() for t in fig.axes[1].get_legend().get_texts()]
    assert any("$F_{1,off}$ = 2e-10" in t for t in texts), texts
    assert any("threshold" in t and "3.87e-10" in t for t in texts), texts


def test_step_switch_labels_both_levels_and_the_threshold(tmp_path):
    d = str(tmp_path)
    make_switch(d)
    fig = plot.switch(d)
    texts = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any("$F_{1,on}$ = 2e-08" in t for t in texts), texts
    assert any("$F_{1,off}$ = 2e-10" in t for t in texts), texts
    assert any("threshold" in t and "2e-09" in t for t in texts), texts
    assert "p = 0.1" in fig._suptitle.get_text()
    # The two times' bars on either side of the threshold (two bars that meet stay two), at
    # their times.
    ax = fig.axes[0]
    bars = {c.get_label(): c for c in ax.containers if isinstance(c, ErrorbarContainer)}
    on = [c for l, c in bars.items() if l.startswith("$t_s$ on -> off")][0].lines[0]
    off = [c for l, c in bars.items() if l.startswith("$t_s$ off -> on")][0].lines[0]
    assert list(on.get_xdata()) == [31.0] and list(off.get_xdata()) == [21.0]
    assert off.get_ydata()[0] < 2e-9 < on.get_ydata()[0]


def test_switch_sweep_dodges_the_two_series_marks_the_floor_and_names_the_conditions(tmp_path):
    d = str(tmp_path)
    make_switch_sweep(d)
    j = json.load(open(os.path.join(d, "summary.json")))
    j["points"] = [{"value": b, "status": "ok", "p_on": 0.1, "p_off": 0.032, "omega0": 14.9,
                    "amplitude": 1e-6, "damping": b, "window_periods": 10.0,
                    "hop_periods": 2.0} for b in (1e-3, 3e-3, 1e-2, 3e-2)]
    write_json(os.path.join(d, "summary.json"), j)
    fig = plot.switch_sweep(d)
    errors = check_figure("switch_sweep", fig, d)
    assert not errors, "\n".join(errors)
    ax = fig.axes[0]
    bars = [c for c in ax.containers if isinstance(c, ErrorbarContainer) and c.has_yerr]
    # Each series: its resolved run, then its times below the floor (faded, joined to nothing).
    def series(lab):
        cs = [c for c in bars if c.get_label() in (lab, lab + " (faded: not resolved)")]
        return cs, sorted(float(v) for c in cs for v in c.lines[0].get_xdata())
    (on, x1), (off, x2) = series("on -> off"), series("off -> on")
    assert len(x1) == len(x2) == 4, (x1, x2)
    low = [c for c in on if c.get_label().endswith("(faded: not resolved)")]
    assert [float(v) for v in low[0].lines[0].get_xdata()] == [1e-2, 3e-2]  # 10, 3.3 < 12
    assert low[0].lines[0].get_linestyle() == "None" and low[0].lines[0].get_alpha() < 1
    bars = [on[0], off[0]]
    for a, b, v in zip(x1, x2, (1e-3, 3e-3, 1e-2, 3e-2)):
        # apart, and only slightly; never left of the value (a run starts where it starts)
        assert a == v < b and b / a < 1.1, (a, b, v)
    # The two series' bars differ in their caps too.
    assert bars[0].lines[1][0].get_markersize() != bars[1].lines[1][0].get_markersize()
    floor = [l for l in ax.get_lines() if l.get_gid() == "resolution-floor"]
    assert floor and list(floor[0].get_ydata()) == [12.0, 12.0]
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("floor W + h = 12 periods" in t for t in texts), texts
    assert "off -> on drawn" in ax.get_legend().get_title().get_text()
    cond = ax.get_title()
    for want in ("p = 0.1", "0.032", r"$\omega_0$ = 14.9", "W = 10", "h = 2"):
        assert want in cond, (want, cond)
    assert "switching times vs b" in fig._suptitle.get_text()


def test_a_time_whose_lower_error_reaches_below_the_floor_is_faded_above_it(tmp_path):
    # grains' t_s*_resolved says whether the time less its lower error is at least W + h: a
    # time of 16.5 -12 (lower end 4.5) lies above the floor yet is not resolved, and is drawn
    # faded as the times below it are; without the column the value decides, as before.
    d = str(tmp_path)
    make_switch_sweep_with_floor(d)
    # t_s1 = 0.1 / b: 100, 33, 10, 3.3; the 33 (b = 3e-3) is called not resolved by grains.
    add_columns(os.path.join(d, "sweep.csv"), ["t_s1_resolved", "t_s2_resolved"],
                lambda k, r: [0 if k >= 1 else 1, 0 if k >= 2 else 1])
    ax = plot.switch_sweep(d).axes[0]
    low = [c for c in ax.containers if isinstance(c, ErrorbarContainer)
           and c.get_label() == "on -> off (faded: not resolved)"]
    assert low and [float(v) for v in low[0].lines[0].get_xdata()] == [3e-3, 1e-2, 3e-2]
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("lower error reaches below it" in t for t in texts), texts
    # A series with resolved and unresolved times names both in the legend.
    assert "on -> off" in texts and "on -> off (faded: not resolved)" in texts, texts


def test_a_bar_down_to_zero_on_the_log_axis_is_marked_at_its_edge(tmp_path):
    # A time of at most t_s (lower error = t_s) ran its bar off the log axis' bottom unsaid: a
    # caret at the edge marks each, with a legend entry; a bar ending above 0 gets none.
    d = str(tmp_path)
    make_switch_sweep_with_floor(d)
    add_columns(os.path.join(d, "sweep.csv"),
                ["t_s1_error_lower_periods", "t_s1_error_upper_periods",
                 "t_s2_error_lower_periods", "t_s2_error_upper_periods"],
                lambda k, r: [float(r[3]) if k >= 2 else 1.0, 2.0, 0.5 * float(r[5]), 2.0])
    ax = plot.switch_sweep(d).axes[0]
    carets = [l for l in ax.lines if l.get_gid() == "to-zero-t_s1"]
    assert len(carets) == 1 and [float(v) for v in carets[0].get_xdata()] == [1e-2, 3e-2], \
        [l.get_gid() for l in ax.lines]
    assert not [l for l in ax.lines if l.get_gid() == "to-zero-t_s2"]
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "bar down to 0 (lower error = $t_s$)" in texts, texts


def test_a_switch_sweep_without_a_resolved_time_still_names_its_series(tmp_path):
    # Over omega0 every time was unresolved: the faded points had no legend entry, the lowest
    # marker sat half cut at the axis' edge, the floor (12) had no tick and the swept values
    # none of their own.
    d = str(tmp_path)
    make_switch_sweep_with_floor(d)
    add_columns(os.path.join(d, "sweep.csv"), ["t_s1_resolved", "t_s2_resolved"],
                lambda k, r: [0, 0])
    ax = plot.switch_sweep(d).axes[0]
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    for lab in ("on -> off", "off -> on"):
        assert f"{lab} (faded: not resolved)" in texts, texts
    lowest = min(0.05 / b for b in (1e-3, 3e-3, 1e-2, 3e-2))
    assert ax.get_ylim()[0] <= lowest / 1.2, (ax.get_ylim(), lowest)
    assert [t.get_text() for t in ax.texts if t.get_gid() == "floor-value"] == ["12"]
    assert [float(v) for v in ax.get_xticks()] == [1e-3, 3e-3, 1e-2, 3e-2]


def test_a_switch_plot_shows_the_quarter_its_levels_are_the_mean_of(tmp_path):
    # The levels are means over the last quarter before t* (500 of 2000 periods); drawn from 100
    # periods before t* only, a far-drive level lay above every point shown.
    d = str(tmp_path)
    make_switch(d)
    j = json.load(open(os.path.join(d, "summary.json")))
    j["steady_state"] = {"extended": False, "before_periods_used": 2000,
                         "before_periods_requested": 2000}
    write_json(os.path.join(d, "summary.json"), j)
    ax = plot.switch(d).axes[0]
    assert ax.get_xlim()[0] <= -500, ax.get_xlim()
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("the mean of the last quarter before" in t for t in labels), labels
    note = [t.get_text() for t in ax.texts if t.get_gid() == "before-note"]
    assert note and "drawn from 500 periods before" in note[0], note


def test_a_switch_run_extended_to_a_steady_state_says_so_in_its_plot(tmp_path):
    d = str(tmp_path)
    make_switch(d)
    j = json.load(open(os.path.join(d, "summary.json")))
    j["steady_state"] = {"extended": True, "before_periods_used": 2372,
                         "before_periods_requested": 2000}
    write_json(os.path.join(d, "summary.json"), j)
    ax = plot.switch(d).axes[0]
    note = [t.get_text() for t in ax.texts if t.get_gid() == "extended-note"]
    assert note and "2372 periods before the switch, 2000 asked" in note[0], note
    make_switch(d)  # not extended: no note
    assert not [t for t in plot.switch(d).axes[0].texts if t.get_gid() == "extended-note"]


def test_a_step_switch_draws_the_end_of_the_run_before_it_with_plain_ticks(tmp_path):
    # The run-up to the steady level (thousands of periods) took half a symlog axis.
    d = str(tmp_path)
    make_switch(d)
    data = list(csv.reader(open(os.path.join(d, "switch.csv"))))
    i = data[0].index("t_minus_tstar_periods")
    data.insert(1, list(data[1]))
    data[1][i] = "-2362"
    write_csv(os.path.join(d, "switch.csv"), data[0], data[1:])
    ax = plot.switch(d).axes[0]
    assert ax.get_xlim()[0] == -100
    note = [t.get_text() for t in ax.texts if t.get_gid() == "before-note"]
    assert note and "drawn from 100 periods before" in note[0] and "2362" in note[0], note
    labels = [t.get_text() for t in ax.get_xticklabels() if t.get_text()]
    assert "-100" in labels and "100" in labels and not any("^" in t for t in labels), labels


def test_switch_sweep_rings_extended_runs_and_draws_idle_points_apart(tmp_path):
    # As the device gives it over b = 1e-3 .. 0.1: b = 1e-3 extended, 0.1 switches nothing.
    d = str(tmp_path)
    head = ["value", "F1_on", "F1_off", "t_s1_periods", "t_s1_error_lower_periods",
            "t_s1_error_upper_periods", "t_s2_periods", "t_s2_error_lower_periods",
            "t_s2_error_upper_periods", "steady_state_passed", "switches", "extended",
            "contacts_changed", "network", "status"]
    rows_ = [[1e-3, 2e-8, 2e-10, 51, 12, 75, 16.5, 12, 18, 1, 1, 1, 0, 0, "ok"],
             [3e-3, 5e-9, 2e-10, 16.3, 12, 28, 12.6, 12, 2, 1, 1, 0, 0, 0, "ok"],
             [1e-2, 7e-10, 1e-10, 8.9, 8.9, 2, 4.5, 4.5, 2, 1, 1, 0, 0, 0, "ok"],
             [0.1, 9e-12, 1e-11, -1, 0, 0, -1, 0, 0, 1, 0, 0, 0, 0, "ok"]]
    write_csv(os.path.join(d, "sweep.csv"), head, rows_)
    write_json(os.path.join(d, "summary.json"),
               {"over": "dynamics.damping", "x_axis": B_AXIS,
                "points": [{"value": r[0], "status": "ok", "window_periods": 10.0,
                            "hop_periods": 2.0} for r in rows_]})
    fig = plot.switch_sweep(d)
    errors = check_figure("switch_sweep", fig, d)
    assert not errors, "\n".join(errors)
    ax = fig.axes[0]
    ring = [l for l in ax.get_lines() if l.get_label().startswith("run extended")]
    assert ring and list(ring[0].get_xdata()) == [1e-3]
    idle = [l for l in ax.get_lines() if l.get_label().startswith("nothing switches")]
    assert idle and list(idle[0].get_xdata()) == [0.1, 0.1]
    drawn = [float(v) for c in ax.containers if isinstance(c, ErrorbarContainer)
             for v in c.lines[0].get_xdata()]
    assert 0.1 not in drawn  # no time is drawn where nothing switches


def test_switch_sweep_without_windows_in_the_summary_draws_no_floor(tmp_path):
    d = str(tmp_path)
    make_switch_sweep(d)
    ax = plot.switch_sweep(d).axes[0]
    assert not [l for l in ax.get_lines() if l.get_gid() == "resolution-floor"]


def legend_outside(ax):
    """Whether the axes' legend lies wholly outside its data area (below or beside it)."""
    fig = ax.figure
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    leg, box = ax.get_legend().get_window_extent(r), ax.get_window_extent(r)
    return leg.y1 <= box.y0 + 1 or leg.x0 >= box.x1 - 1 or leg.y0 >= box.y1 - 1


def faded_alphas(ax):
    return [c.lines[0].get_alpha() for c in ax.containers
            if isinstance(c, ErrorbarContainer) and c.get_label() == "_sparse"]


def test_crystallize_legends_outside_the_data_the_pressure_in_the_title_sparse_bins_faded(
        tmp_path):
    d = str(tmp_path)
    make_crystallize(d, ics=8)
    # Five of the eight initial conditions stop early: the coldest bins hold fewer than half.
    for name in ("crystallize.csv", "crystallize_ensemble.csv"):
        rows_ = list(csv.reader(open(os.path.join(d, name))))
        keep = [r for r in rows_[1:] if not (int(r[0]) >= 3 and int(r[1]) >= 500)]
        write_csv(os.path.join(d, name), rows_[0], keep)
    j = json.load(open(os.path.join(d, "summary.json")))
    j["pressure"] = 0.005
    write_json(os.path.join(d, "summary.json"), j)
    fig = plot.crystallize(d)
    errors = check_figure("crystallize", fig, d)
    assert not errors, "\n".join(errors)
    assert "constant pressure at p = 0.005" in fig._suptitle.get_text()
    for ax in fig.axes:
        assert legend_outside(ax)
        texts = [t.get_text() for t in ax.get_legend().get_texts()]
        assert any(t.startswith("faded") and "under 4 of 8" in t for t in texts), texts
        assert faded_alphas(ax) == [0.3]
        sparse = [c for c in ax.containers if c.get_label() == "_sparse"][0]
        assert all(float(t) < 1e-3 * 10 ** (-49 / 15) for t in sparse.lines[0].get_xdata())
    # A constant-volume run has no pressure to name.
    plt.close("all")
    j.pop("pressure")
    j["ensemble"] = "constant volume"
    write_json(os.path.join(d, "summary.json"), j)
    assert " at p = " not in plot.crystallize(d)._suptitle.get_text()


def test_nkkvst_fades_sparse_bins_and_names_the_random_lines_per_curve(tmp_path):
    d = str(tmp_path)
    make_nkkvst(d)
    data = list(csv.reader(open(os.path.join(d, "nkkvst.csv"))))
    for r in data[1:]:  # the coldest and hottest bins reached by 3 of the 10 ICs
        if r[1] in ("-4.875", "-2.125"):
            r[5] = "3"
    write_csv(os.path.join(d, "nkkvst.csv"), data[0], data[1:])
    j = json.load(open(os.path.join(d, "summary.json")))
    for k, c in enumerate(j["curves"]):
        c["initial_conditions"] = 10
        c["random_placement_final_nkk_over_n"] = {"mean": 0.2 + 0.001 * k, "stderr": 0.01}
    write_json(os.path.join(d, "summary.json"), j)
    fig = plot.nkkvst(d)
    errors = check_figure("nkkvst", fig, d)
    assert not errors, "\n".join(errors)
    ax, axp = fig.axes
    assert faded_alphas(ax) == [0.3] * 4 and faded_alphas(axp) == [0.3] * 4
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    rp = [t for t in texts if "random placement" in t]
    assert len(rp) == 1 and "per curve" in rp[0] and "colour" in rp[0] and "0.200 to 0.203" in rp[0]
    assert any(t.startswith("faded") and "under 5 of 10" in t for t in texts), texts
    # Each curve's random-placement line is drawn in the curve's colour.
    dotted = [l.get_color() for l in ax.get_lines() if l.get_linestyle() == ":"]
    p = plot.PAIRED  # the curves are n = 3 cooling, umbrella, n = 6 cooling, umbrella
    assert dotted == [p[1], p[0], p[3], p[2]], dotted
    assert legend_outside(ax) and legend_outside(axp)
    curves = [t.get_text() for t in axp.get_legend().get_texts()]
    assert curves == [c["label"] for c in j["curves"]], curves


def test_md_gain_sweep_draws_its_linear_response_on_top_where_it_coincides(tmp_path):
    d = str(tmp_path)
    make_gain_sweep(d, linear=True, off=False)  # gain_linear = gain: a line would be hidden
    ax = plot.gain_sweep(d).axes[0]
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    crosses = [l for l in ax.get_lines() if l.get_label().startswith("linear response")]
    # Crosses drawn over the MD points (every other line), listed as themselves.
    assert crosses and crosses[0].get_marker() == "+"
    assert all(crosses[0].get_zorder() > l.get_zorder() for l in ax.get_lines()
               if l is not crosses[0])
    assert any(t.startswith("linear response (+; MD differs from it by at most 0%)")
               for t in texts), texts
    assert not any("under it" in t for t in texts), texts
    plt.close("all")
    data = list(csv.reader(open(os.path.join(d, "sweep.csv"))))
    i = data[0].index("gain_linear")
    for r in data[1:]:
        r[i] = str(3 * float(r[i]))
    write_csv(os.path.join(d, "sweep.csv"), data[0], data[1:])
    texts = [t.get_text() for t in plot.gain_sweep(d).axes[0].get_legend().get_texts()]
    assert any(t.startswith("linear response (+; MD differs from it by at most 67%)")
               for t in texts), texts


def test_a_line_drawn_over_another_is_never_listed_as_under_it(tmp_path):
    # Which of two coinciding lines hides the other is their drawing order, not their listing.
    fig, ax = plt.subplots()
    ax.plot([0, 1, 2], [1, 2, 3], "o", label="on top", zorder=5)  # listed first, drawn over
    ax.plot([0, 1, 2], [1, 2, 3], "o", label="below", zorder=1)
    plot.legend(ax)
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert texts == ["on top\nunder it: below"], texts
    plt.close(fig)


def test_refinement_points_are_drawn_hollow_and_listed_once(tmp_path):
    d = str(tmp_path)
    make_gain_sweep(d, linear=False, off=True)
    data = list(csv.reader(open(os.path.join(d, "sweep.csv"))))
    data[0].append("refined")
    for k, r in enumerate(data[1:]):
        r.append("1" if k in (1, 2) else "0")
    write_csv(os.path.join(d, "sweep.csv"), data[0], data[1:])
    fig = plot.gain_sweep(d)
    for ax in fig.axes[:2]:
        hollow = [l for l in ax.get_lines() if l.get_markerfacecolor() == "white"]
        assert hollow and all(len(l.get_xdata()) == 2 for l in hollow)
        texts = [t.get_text() for t in ax.get_legend().get_texts()]
        assert sum("refinement points (hollow)" in t for t in texts) == 1, texts
    plt.close(fig)


def test_a_legend_that_would_cover_the_data_goes_below_the_axes(tmp_path):
    d = str(tmp_path)
    values = [14.0 + 0.025 * k for k in range(41)]
    write_csv(os.path.join(d, "sweep.csv"),
              ["value", "pressure", "gain", "error_estimate", "gain_linear", "off_gain",
               "off_error_estimate", "gain_ratio", "gain_ratio_error", "contacts_changed",
               "network", "status"],
              [[v, 0.1, 1.0 if k % 2 else 1e-3, 1e-4, 0.0, 1e-3 if k % 2 else 1.0, 1e-4,
                1e3 if k % 2 else 1e-3, 1e-4, 0, 0, "ok"] for k, v in enumerate(values)])
    write_json(os.path.join(d, "summary.json"), {"over": "drive.omega", "x_axis": OMEGA_AXIS,
                                                 "method": "md", "title": "zigzag"})
    fig = plot.gain_sweep(d)
    errors = check_figure("gain_sweep", fig, d)
    assert not errors, "\n".join(errors)
    for ax in fig.axes:
        assert ax.get_legend().get_gid() == "grains-moved"
        assert legend_outside(ax)
    # A legend with room beside the data stays inside its axes.
    plt.close("all")
    d2 = str(tmp_path / "room")
    os.makedirs(d2)
    make_gain_sweep(d2, linear=False, off=False)
    ax = plot.gain_sweep(d2).axes[0]
    assert ax.get_legend().get_gid() == "grains-movable"
    r = ax.figure.canvas.get_renderer()
    assert not plot._covers_data(ax.get_legend(), ax, r)


def test_drawings_have_a_legend_readable_port_labels_and_symbols(tmp_path):
    d = str(tmp_path / "tp")
    os.makedirs(d)
    make_three_port(d)
    j = json.load(open(os.path.join(d, "summary.json")))
    j["title"] = "N = 5 x 5 device, omega0 = 16, A0 = 1e-6 (paper Fig. ThreePort)"
    write_json(os.path.join(d, "summary.json"), j)
    fig = plot.three_port(d)
    assert fig._suptitle.get_text() == \
        r"N = 5 x 5 device, $\omega_0$ = 16, $A_0$ = 1e-6 (paper Fig. ThreePort)"
    texts = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    for want in ("heavy grain ($m_L$)", "light grain ($m_S$)", "port 1: output",
                 "port 2: control", "port 3: input", "contact"):
        assert want in texts, (want, texts)
    assert "broken contact" in [t.get_text() for t in fig.axes[1].get_legend().get_texts()]
    ports = [t for ax in fig.axes[:2] for t in ax.texts if t.get_gid() == "port"]
    assert sorted(t.get_text() for t in ports) == ["1", "1", "2", "2", "3", "3"]
    for t in ports:  # dark text on a white halo, not yellow on light blue
        assert matplotlib.colors.to_rgb(t.get_color()) == (
            matplotlib.colors.to_rgb(plot.PORT_TEXT))
        assert sum(matplotlib.colors.to_rgb(t.get_color())) < 0.5
        assert t.get_path_effects(), "no halo"
    # The drawing's legend lies below it, not over the grains.
    assert legend_outside(fig.axes[0])
    plt.close("all")
    d = str(tmp_path / "knobs")
    os.makedirs(d)
    make_knobs(d)
    fig = plot.knobs(d)
    texts = [t.get_text() for ax in fig.axes if ax.get_legend()
             for t in ax.get_legend().get_texts()]
    assert texts == ["knobbed grain (core and knobs)", "plain grain (no knobs)"], texts
    plt.close("all")
    d = str(tmp_path / "packings")
    os.makedirs(d)
    make_packings(d)
    fig = plot.packings(d)
    texts = [t.get_text() for ax in fig.axes if ax.get_legend()
             for t in ax.get_legend().get_texts()]
    assert texts == ["heavy grain ($m_L$)", "light grain ($m_S$)"], texts


def test_plain_quantities_become_symbols_outside_math_only():
    assert plot.symbols("omega0 = 16, A0 = 1e-6, p = 0.1 <-> 0.032") == \
        r"$\omega_0$ = 16, $A_0$ = 1e-6, p = 0.1 $\leftrightarrow$ 0.032"
    assert plot.symbols("G vs p for omega0 T/2pi = 1e4") == r"G vs p for $\omega_0 T / 2\pi$ = 1e4"
    assert plot.symbols("omega0 Delta/2pi = 4.7e-2") == r"$\omega_0 \Delta / 2\pi$ = 4.7e-2"
    assert plot.symbols("N_kk = 11, m_L/m_S = 10") == r"$N_{kk}$ = 11, $m_L/m_S$ = 10"
    # A figure scene's curve labels (3Part_GainA0_CB): Delta as a symbol, not the word.
    assert plot.symbols("Delta sigma/sigma = -5.4e-7") == r"$\Delta\sigma/\sigma$ = -5.4e-7"
    assert plot.symbols("Delta t = 56") == r"$\Delta t$ = 56"
    # Scene keys, math already written and words that merely contain a symbol's name stay.
    for same in ("--set gain.p_off=0.032", r"$\omega_0$ = 14.9", "drive.omega", "A0x", "bA0"):
        assert plot.symbols(same) == same, same


def test_knobs_config_shows_each_snapshots_temperature_and_flags_one_not_cold(tmp_path, capsys):
    d = str(tmp_path)
    make_knobs_config(d)
    snaps = json.load(open(os.path.join(d, "snapshots.json")))
    snaps[0]["temperature"], snaps[1]["temperature"] = 9.7e-7, 8.5e-4
    snaps[1].update({"nkk": 11, "wanted_nkk": 17})
    write_json(os.path.join(d, "snapshots.json"), snaps)
    j = json.load(open(os.path.join(d, "summary.json")))
    cooled = "temperature and pressure"
    j["initial_conditions"] = [{"final_temperature": 1e-6, "stopped_by": cooled},
                               {"final_temperature": 5e-7, "stopped_by": cooled},
                               {"final_temperature": 3e-3, "stopped_by": "max_time"}]
    write_json(os.path.join(d, "summary.json"), j)
    fig = plot.knobs_config(d)
    t0, t1 = fig.axes[0].get_title(), fig.axes[1].get_title().replace("\n", " ")
    assert t0 == "$N_{kk}$ = 1 (wanted 1), T = 9.7e-07", t0
    assert t1 == "$N_{kk}$ = 11 (wanted 17), T = 0.00085 (not cold)", t1
    assert "not cold" in capsys.readouterr().err
    notes = [t.get_text() for t in fig.axes[0].texts if t.get_gid() == "cold-note"]
    assert notes and "1e-06" in notes[0], notes
    texts = [t.get_text() for ax in fig.axes if ax.get_legend()
             for t in ax.get_legend().get_texts()]
    assert "knobbed grain (core and knobs)" in texts and "plain grain (no knobs)" in texts
    # An explicit stop temperature is the cold range.
    plt.close("all")
    j["stop_temperature"] = 1e-3
    write_json(os.path.join(d, "summary.json"), j)
    assert "not cold" not in plot.knobs_config(d).axes[1].get_title()


def test_a_filled_band_counts_as_data_a_shade_does_not():
    fig, ax = plt.subplots()
    band = ax.fill_between([0, 1], [0, 0], [1, 1], label="gap")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    plot.legend(ax, loc="upper right")
    r = fig.canvas.get_renderer()
    fig.canvas.draw()
    assert plot._covers_data(ax.get_legend(), ax, r)
    band.set_gid("shade")
    assert not plot._covers_data(ax.get_legend(), ax, r)
    assert plot.place_legends(fig) is False
    band.set_gid(None)
    assert plot.place_legends(fig) is True and ax.get_legend().get_gid() == "grains-moved"


def test_axis_labels_show_symbols_too(tmp_path):
    d = str(tmp_path)
    make_gain_ratio_pon(d)
    fig = plot.gain_ratio_pon(d)
    assert "omega0" not in fig.axes[1].get_ylabel() and r"$\omega_0$" in fig.axes[1].get_ylabel()


def test_a_tiny_square_wave_draws_without_a_crash(tmp_path, capsys):
    d = str(tmp_path)
    write_csv(os.path.join(d, "switch.csv"), ["t_over_dt", "F1", "on"], [[0.0, 0.0, 1]])
    write_json(os.path.join(d, "summary.json"),
               {"mode": "square", "damping": 0.0, "p_on": 0.1, "p_off": 0.032,
                "steady_state": {"passed": False,
                                 "failed_because": "dynamics.damping = 0: nothing decays"}})
    fig = plot.switch(d)
    assert [t for t in fig.axes[1].texts if t.get_gid() == "steady-failed"]
    assert "linear axis" in capsys.readouterr().err
    assert os.path.exists(os.path.join(d, "switch.png")) and \
        os.path.exists(os.path.join(d, "switch.svg"))


def test_a_refined_maximum_shows_the_location_error_its_value_implies():
    ref = {"location": 14.4478, "location_error": 4.5e-5, "bracket": [14.4477, 14.4479],
           "location_error_from_value": {"ok": True, "dx": 0.012, "sigma": 2.6}}
    assert plot.refined_location_error(ref) == 0.012
    ref["location_error_from_value"] = {"ok": False, "why": "too few points"}
    assert plot.refined_location_error(ref) == 4.5e-5


def test_tick_labels_that_collide_are_thinned(tmp_path):
    # 0.025 apart on a 2-inch panel the labels run into each other (the check sees it); the
    # declutter step leaves fewer ticks, apart.
    fig, ax = plt.subplots(figsize=(2, 2))
    ax.plot([14.35, 14.55], [1, 2])
    ax.xaxis.set_major_locator(matplotlib.ticker.MultipleLocator(0.025))
    assert tick_labels_apart(fig, "synthetic")
    plot.declutter_ticks(fig)
    assert not tick_labels_apart(fig, "synthetic")
    assert len(ax.get_xticks()) < 9


def test_band_gap_sweep_marks_both_edges_of_a_changed_network(tmp_path):
    # A slid point moves the gap's lower edge as well as its upper: both are ringed.
    d = str(tmp_path)
    make_sweep(d)
    path = os.path.join(d, "sweep.csv")
    rows_ = list(csv.reader(open(path)))
    at = rows_[0].index("contacts_changed")
    next(r for r in rows_[1:] if float(r[0]) == 300)[at] = "1"
    write_csv(path, rows_[0], rows_[1:])
    ax = plot.sweep(d).axes[1]
    ringed = sorted((float(x), float(y)) for l in ax.get_lines() if l.get_marker() == "s"
                    for x, y in zip(l.get_xdata(), l.get_ydata()))
    low, high = 2.0 * band_of(300) / 10, 2.0 * band_of(300) / 10 + math.log(300) + 0.5
    assert ringed == sorted([(300.0, low), (300.0, high)]), ringed


def test_a_refined_bar_wider_than_the_sweep_does_not_stretch_the_axis(tmp_path):
    d = str(tmp_path)
    make_gain_sweep(d)
    j = json.load(open(os.path.join(d, "summary.json")))
    j["refine"] = {"column": "gain", "bracketed": True, "location": 14.5, "value": 2.0,
                   "bracket": [14.0, 15.0], "location_error": 3.0}
    write_json(os.path.join(d, "summary.json"), j)
    ax = plot.gain_sweep(d).axes[0]
    lo, hi = ax.get_xlim()
    assert 13.9 < lo < 14.0 and 15.0 < hi < 15.1, (lo, hi)  # the data's, not 11.5 to 17.5
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("$\\pm$ 3" in t for t in texts), texts  # the label keeps the bar's width


def test_plain_log_ticks_are_written_alike():
    assert [plot.tick_text(v, True) for v in (0.02, 1, 100, 1000, 2000, 1e4)] == \
        ["0.02", "1", "100", "1000", "2000", "10000"]


def test_switch_sweep_draws_no_time_where_there_is_no_damping(tmp_path):
    # At b = 0 no level is steady: the row's times are crossings, drawn as no time at all.
    d = str(tmp_path)
    head = ["value", "F1_on", "F1_off", "t_s1_periods", "t_s1_error_periods",
            "t_s1_error_lower_periods", "t_s1_error_upper_periods", "t_s2_periods",
            "t_s2_error_periods", "t_s2_error_lower_periods", "t_s2_error_upper_periods",
            "steady_state_passed", "switches", "switching_times_defined", "extended",
            "contacts_changed", "network", "status"]
    rows_ = [[0.0, 2e-8, 2e-10, 3.1, 2, 2, 2, 2.5, 2, 2, 2, 0, 1, 0, 0, 0, 0, "ok"],
             [1e-3, 2e-8, 2e-10, 51, 40, 12, 75, 16.5, 15, 12, 18, 1, 1, 1, 0, 0, 0, "ok"],
             [2e-3, 1e-8, 2e-10, 30, 16, 12, 20, 12.6, 7, 12, 2, 1, 1, 1, 0, 0, 0, "ok"],
             [1e-5, 2e-8, 2e-10, 812, 600, 630, 2.8e4, 17.8, 15, 12, 18, 1, 1, 1, 0, 0, 0, "ok"],
             [3e-2, 1e-9, 2e-10, 7.1, 7, 7.1, 19, 2.9, 2, 2.9, 2, 1, 1, 1, 0, 0, 0, "ok"]]
    write_csv(os.path.join(d, "sweep.csv"), head, rows_)
    write_json(os.path.join(d, "summary.json"), {"over": "dynamics.damping", "x_axis": B_AXIS})
    fig = plot.switch_sweep(d)
    ax = fig.axes[0]
    drawn = [float(v) for c in ax.containers if isinstance(c, ErrorbarContainer)
             for v in c.lines[0].get_xdata()]
    assert 0.0 not in drawn and 1e-3 in drawn, drawn
    # b = 0 is not on the log axis: a note names it and what it gave, and no legend entry
    # stands for a line that cannot be drawn.
    notes = [t.get_text() for t in ax.texts if t.get_gid() == "off-axis-note"]
    assert notes and "0: no steady level" in notes[0], notes
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "steady-state check failed" not in texts, texts
    assert not any(t.startswith("no steady level") for t in texts), texts
    # The dodge is in decades of the positive values: off -> on stays beside its own value.
    xs = sorted(float(v) for c in ax.containers if isinstance(c, ErrorbarContainer)
                for v in c.lines[0].get_xdata())
    assert all(any(abs(x / v - 1) < 0.2 for v in (1e-5, 1e-3, 2e-3, 3e-2)) for x in xs), xs


def test_gain_curves_that_coincide_say_so_in_the_title(tmp_path):
    d = str(tmp_path)
    make_gain_curves(d)
    j = json.load(open(os.path.join(d, "summary.json")))
    assert "coincide" not in plot.gain_curves(d).axes[0].get_title()  # no difference given
    for rel, said in ((6.7e-6, True), (0.3, False)):
        j["largest_relative_difference"] = {"relative": rel, "value": 1e-7}
        write_json(os.path.join(d, "summary.json"), j)
        title = plot.gain_curves(d).axes[0].get_title().replace("\n", " ")
        assert ("the 3 curves coincide" in title) == said, title
        if said:
            assert "at most 6.7e-06" in title, title


def test_band_gap_edges_are_shaded_only_on_the_base_network(tmp_path):
    # Past a slide the networks may flip from point to point: shading the short runs between
    # flips would draw a patchy band, so there only the edges are drawn.
    d = str(tmp_path)
    make_sweep(d)
    path = os.path.join(d, "sweep.csv")
    rows_ = list(csv.reader(open(path)))
    net, changed = rows_[0].index("network"), rows_[0].index("contacts_changed")
    for r in rows_[1:]:
        if float(r[0]) in (300, 1000):
            r[net], r[changed] = "1", "1"
    write_csv(path, rows_[0], rows_[1:])
    ax = plot.sweep(d).axes[1]
    shaded = [c for c in ax.collections if c.get_paths() and c.get_alpha() == 0.2]
    spans = sorted((min(p.vertices[:, 0]), max(p.vertices[:, 0])) for c in shaded
                   for p in c.get_paths())
    assert spans and all(hi < 300 for _, hi in spans), spans
    assert "shaded: the base point's contact network" in " ".join(ax.get_title().split())


def test_spectra_of_a_slid_packing_say_so_in_the_label(tmp_path):
    d = str(tmp_path)
    make_spectra(d)
    j = json.load(open(os.path.join(d, "summary.json")))
    j["variants"] = [{"network_intact": True, "n_contacts": 300, "lattice_contacts": 300},
                     {"network_intact": False, "n_contacts": 390, "lattice_contacts": 300}, {}]
    write_json(os.path.join(d, "summary.json"), j)
    texts = [t.get_text() for t in plot.spectra(d).axes[0].get_legend().get_texts()]
    assert texts[:3] == ["p = 0.1", "p = 0.032 (slid: 390 contacts, the lattice 300)",
                         "p = 0.01"], texts


def test_fourier_axis_is_an_amplitude_and_an_older_raw_sum_says_so(tmp_path):
    d = str(tmp_path)
    make_fourier(d)  # F3 peaks at 1.0: with A0 = 1 an amplitude, with A0 = 1e-6 a raw DFT sum
    for a0, amplitude in ((1.0, True), (1e-6, False)):
        write_json(os.path.join(d, "summary.json"),
                   {"on": {"pressure": 0.1, "F3_amplitude": a0, "omega0": 14.9, "periods": 50},
                    "off": {"pressure": 0.032}, "png": "fourier.png"})
        ax = plot.fourier(d).axes[0]
        assert ("amplitude" in ax.get_ylabel()) == amplitude, ax.get_ylabel()
        assert ("older folder" in ax.get_ylabel()) == (not amplitude), ax.get_ylabel()
        assert "14.9" in ax.get_title() and "50 periods" in ax.get_title(), ax.get_title()
        plt.close("all")


def test_a_one_curve_gain_figure_with_the_off_state_draws_the_ratio(tmp_path):
    # AllPart_dGdt: one sweep with gain.p_off, so the figure is its G_on, G_off and their ratio.
    d = str(tmp_path)
    os.makedirs(os.path.join(d, "curve0"))
    make_gain_sweep(os.path.join(d, "curve0"))
    write_json(os.path.join(d, "summary.json"),
               {"curves": 1, "labels": [""], "over": "drive.omega", "x_axis": OMEGA_AXIS,
                "title": "the figure's own title", "png": "fig.png"})
    fig = plot.gain_curves(d)
    assert len(fig.axes) == 2, "G beside the on/off ratio"
    assert "ratio" in fig.axes[1].get_ylabel()
    assert "the figure's own title" in fig._suptitle.get_text()
    assert os.path.exists(os.path.join(d, "fig.png"))


def test_ticks_of_a_narrow_log_axis_all_read_differently():
    fig, ax = plt.subplots()
    ax.plot([1, 2, 3], [3.70e-4, 3.71e-4, 3.72e-4])
    ax.set_yscale("log")
    plot.readable_log_ticks(ax)
    fig.canvas.draw()
    labels = [t.get_text() for t in ax.get_yticklabels() if t.get_text()]
    assert len(labels) >= 2 and len(set(labels)) == len(labels), labels
    plt.close(fig)


def test_convergence_title_says_what_each_panel_holds_fixed(tmp_path):
    d = str(tmp_path)
    make_convergence(d)
    j = json.load(open(os.path.join(d, "summary.json")))
    j.pop("title", None)
    j["base"] = {"gain.periods": 1000.0, "omega0 Delta / 2 pi": 0.0039,
                 "dynamics.steps_per_period": 256.0}
    write_json(os.path.join(d, "summary.json"), j)
    title = plot.convergence(d)._suptitle.get_text().replace("\n", " ")
    assert "the others at" in title and "= 1000" in title and "= 256" in title, title


def test_vacf_of_one_kinetic_energy_has_a_title(tmp_path):
    d = str(tmp_path)
    write_csv(os.path.join(d, "vacf.csv"), ["k0_per_n", "omega", "D"],
              [[1e-8, w * 0.5, math.exp(-(w * 0.5 - 10) ** 2)] for w in range(60)])
    write_json(os.path.join(d, "summary.json"), {})
    title = plot.vacf(d).axes[0].get_title().replace("\n", " ")
    assert "1 kinetic energy" in title, title


def test_a_figure_drawn_by_hand_joins_the_folders_list_of_grains_files(tmp_path):
    # Redrawn with scripts/plot.py (as --no-plot says), a picture is grains': the next run in the
    # folder replaces it rather than keeping it as the user's. A folder without a list gets none.
    d = str(tmp_path / "listed")
    os.makedirs(d)
    write_json(os.path.join(d, ".grains-files"), {"format": "grains files 1", "files": {}})
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    plot.save(fig, d, "drawn.png")
    files = json.load(open(os.path.join(d, ".grains-files")))["files"]
    for name in ("drawn.png", "drawn.svg"):
        st = os.stat(os.path.join(d, name))
        assert files[name] == [st.st_size, st.st_mtime_ns], files
    bare = str(tmp_path / "bare")
    os.makedirs(bare)
    plot.save(fig, bare, "drawn.png")
    assert not os.path.exists(os.path.join(bare, ".grains-files"))
    plt.close(fig)


def test_nkkvst_with_too_few_initial_conditions_says_why_it_draws_nothing(tmp_path):
    # Two initial conditions: no bin reaches the 3 an error bar needs; the axes stood empty.
    d = str(tmp_path)
    make_nkkvst(d)
    data = list(csv.reader(open(os.path.join(d, "nkkvst.csv"))))
    i = data[0].index("ics")
    for r in data[1:]:
        r[i] = "2"
    write_csv(os.path.join(d, "nkkvst.csv"), data[0], data[1:])
    fig = plot.nkkvst(d)
    for ax in fig.axes[:2]:
        note = [t.get_text() for t in ax.texts if t.get_gid() == "too-few-ics"]
        assert note and "at most 2 here" in note[0] and "initial_conditions=3" in note[0], note
    plt.close(fig)
    make_nkkvst(d)  # 10 per bin: no such note
    fig = plot.nkkvst(d)
    assert not [t for a in fig.axes for t in a.texts if t.get_gid() == "too-few-ics"]
    plt.close(fig)


def test_fourier_leaves_the_drives_rounding_floor_below_the_axis(tmp_path):
    # The drive's spectrum is a peak at omega0 over a rounding floor ~1e-15 of it: the axis
    # shows the output's curves whole and says what it leaves out.
    d = str(tmp_path)
    for name, scale in (("fourier_on.csv", 1e-3), ("fourier_off.csv", 1e-5)):
        write_csv(os.path.join(d, name), ["omega", "F1", "F3"],
                  [[0.1 * k, scale / (1 + (0.1 * k - 14.9) ** 2),
                    1e-6 if k == 149 else 1e-21 * (1 + 0.5 * math.sin(k))] for k in range(1, 300)])
    write_json(os.path.join(d, "summary.json"),
               {"on": {"pressure": 0.1, "F3_amplitude": 1e-6, "omega0": 14.9, "periods": 50},
                "off": {"pressure": 0.032}, "png": "fourier.png"})
    ax = plot.fourier(d).axes[0]
    f1_min = min(min(ln.get_ydata()) for ln in ax.lines[:2])
    lo = ax.get_ylim()[0]
    assert 1e-21 < lo <= f1_min, (lo, f1_min)
    notes = [t.get_text() for t in ax.texts if t.get_gid() == "floor-note"]
    assert len(notes) == 1 and "1e-15 of its peak" in notes[0], notes
    # Without such a floor nothing is cut and nothing is said.
    make_fourier(d)
    ax = plot.fourier(d).axes[0]
    assert not [t for t in ax.texts if t.get_gid() == "floor-note"]


def test_md_gain_sweep_draws_each_states_linear_response(tmp_path):
    # The off state's reference too: one legend entry for both, each state's largest difference.
    d = str(tmp_path)
    make_gain_sweep(d, linear=True, off=True)
    data = list(csv.reader(open(os.path.join(d, "sweep.csv"))))
    i = data[0].index("off_gain")
    data[0].insert(i + 1, "off_gain_linear")
    for r in data[1:]:
        r.insert(i + 1, str(float(r[i]) / 1.1))  # MD 10% above it
    write_csv(os.path.join(d, "sweep.csv"), data[0], data[1:])
    ax = plot.gain_sweep(d).axes[0]
    crosses = [l for l in ax.get_lines() if l.get_marker() == "+"]
    assert len(crosses) == 2, [l.get_label() for l in crosses]
    off_y = sorted(crosses, key=lambda l: max(l.get_ydata()))[0].get_ydata()
    assert all(abs(y - 1e-2 / 1.1) < 1e-12 for y in off_y), off_y
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    entry = [t for t in texts if t.startswith("linear response")]
    assert len(entry) == 1 and "both states" in entry[0] and "10% off" in entry[0], texts


@pytest.mark.parametrize("mode", ["step", "square"])
def test_a_long_failed_steady_state_is_wrapped_above_the_data_and_leaves_the_legend_whole(
        tmp_path, mode):
    # The contact-breaking switch's reason runs to ~200 characters: on one line it ran off both
    # edges (and the step plot's legend fell off the figure); wrapped, every text stays inside.
    d = str(tmp_path)
    if mode == "step":
        make_switch(d)
    else:
        make_switch_square(d)
    j = json.load(open(os.path.join(d, "summary.json")))
    why = ("the on state's F1 scatters by a factor 3 from window to window (sd of ln F1 1.1 > "
           "0.25): it jumps about rather than settles; the off state's F1 scatters by a factor "
           "2.8 from window to window (sd of ln F1 1 > 0.25): it jumps about rather than settles")
    j["steady_state"] = {"passed": False, "failed_because": why}
    write_json(os.path.join(d, "summary.json"), j)
    fig = plot.switch(d)
    r = fig.canvas.get_renderer()
    box = fig.bbox
    flags = [t for ax in fig.axes for t in ax.texts if t.get_gid() == "steady-failed"]
    # The first reason in full and the rest counted (four reasons took half the canvas).
    assert len(flags) == 1 and flags[0].get_text().count("\n") >= 1
    assert "(and 1 more: summary.json's steady_state)" in flags[0].get_text().replace("\n", " ")
    assert flags[0].get_position()[1] > 1.0, "above the axes, off the data"
    for t in flags + [ax.title for ax in fig.axes] + [a.get_legend() for a in fig.axes
                                                      if a.get_legend()]:
        e = t.get_window_extent(r)
        assert e.x0 >= box.x0 - 1 and e.x1 <= box.x1 + 1 and e.y0 >= box.y0 - 1, (t, e, box)
    # The flag and the axes' title do not overlap.
    for ax in fig.axes:
        if ax.get_title():
            for f in flags:
                if f.axes is ax:
                    assert not ax.title.get_window_extent(r).overlaps(f.get_window_extent(r))


def test_md_gain_curves_over_the_same_values_are_dodged_and_say_so(tmp_path):
    # Two MD curves with error bars at the same A0 (3Part_GainA0_CB): the second is drawn a
    # little to the right so that its bars do not cover the first's; the legend says by how much.
    d = str(tmp_path)
    gain_curve_folders(d, [1e-9, 1e-8, 1e-7, 1e-6, 1e-5], n=2)
    for i in range(2):
        write_json(os.path.join(d, f"curve{i}", "summary.json"), {"method": "md"})
    write_json(os.path.join(d, "summary.json"),
               {"curves": 2, "labels": ["a", "b"], "over": "drive.amplitude", "x_axis": A_AXIS,
                "title": "G vs A0", "png": "gain_curves.png"})
    ax = plot.gain_curves(d).axes[0]
    xs = [list(c.lines[0].get_xdata()) for c in ax.containers]
    assert len(xs) == 2 and xs[0] == [1e-9, 1e-8, 1e-7, 1e-6, 1e-5], xs
    ratios = [b / a for a, b in zip(xs[0], xs[1])]
    assert all(abs(r - ratios[0]) < 1e-9 and 1.01 < r < 1.5 for r in ratios), ratios
    title = ax.get_legend().get_title().get_text()
    assert "to keep the bars apart" in title and "to the right" in title, title


def test_md_gain_curves_draw_each_curves_linear_response(tmp_path):
    # AllPart_Gain_CB promises linear response for reference: crosses at each MD curve's own
    # gain_linear, under one legend entry.
    d = str(tmp_path)
    md_gain_curves_with(d, [1e-9, 1e-8, 1e-7], "gain_linear", [0.5, 1.0])
    write_json(os.path.join(d, "summary.json"),
               {"curves": 2, "labels": ["a", "b"], "over": "drive.amplitude", "x_axis": A_AXIS,
                "title": "G vs A0", "png": "gain_curves.png"})
    ax = plot.gain_curves(d).axes[0]
    crosses = [l for l in ax.get_lines() if l.get_marker() == "+"]
    assert sorted(set(y for l in crosses for y in l.get_ydata())) == [0.5, 1.0], crosses
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert sum(t.startswith("linear response") for t in texts) == 1, texts


def test_switch_sweep_marks_a_loose_time_as_a_lower_bound(tmp_path):
    # A time with an upper error over five times itself (the printed line's "^") is drawn with
    # an arrow up above it and a legend entry; the others are not.
    d = str(tmp_path)
    make_switch_sweep(d)
    add_columns(os.path.join(d, "sweep.csv"), ["t_s1_loose", "t_s2_loose"],
                lambda k, r: [1 if k == 0 else 0, 1 if k == 1 else 0])
    ax = plot.switch_sweep(d).axes[0]
    marks = [l for l in ax.get_lines() if l.get_gid() == "loose-t_s1"]
    assert len(marks) == 1 and list(marks[0].get_xdata()) == [1e-3], marks
    assert 0.1 / 1e-3 < marks[0].get_ydata()[0] < 1.5 * 0.1 / 1e-3
    # The off -> on one sits over its own (dodged) point, in its colour, not the on -> off one's.
    off = [c for c in ax.containers if isinstance(c, ErrorbarContainer)
           and c.get_label().startswith("off -> on")]
    x_off = sorted(float(v) for c in off for v in c.lines[0].get_xdata())
    marks = [l for l in ax.get_lines() if l.get_gid() == "loose-t_s2"]
    assert len(marks) == 1 and float(marks[0].get_xdata()[0]) == x_off[1] != 3e-3, (marks, x_off)
    assert marks[0].get_markeredgecolor() == "C1"
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(t.startswith("loose") and "lower bound" in t for t in texts), texts


def test_gain_curves_that_coincide_are_not_dodged_and_keep_the_linear_entry(tmp_path):
    # FFT_DeltaDepend: four MD curves that differ by 6.7e-6 were fanned out by 4.9% per curve
    # (the fourth 15% off its value) while the title said they coincide, and the linear-response
    # entry was dropped (each curve's crosses lay under the next curve's).
    d = str(tmp_path)
    md_gain_curves_with(d, [0.05, 0.1, 0.2, 0.29], "gain_linear", [0.5] * 4)
    j = {"curves": 4, "labels": ["a", "b", "c", "d"], "over": "pressure.target",
         "x_axis": P_AXIS, "title": "G vs p", "png": "gain_curves.png",
         "largest_relative_difference": {"relative": 6.7e-6, "value": 0.1}}
    write_json(os.path.join(d, "summary.json"), j)
    ax = plot.gain_curves(d).axes[0]
    xs = [list(c.lines[0].get_xdata()) for c in ax.containers]
    assert all(x == [0.05, 0.1, 0.2, 0.29] for x in xs), xs
    assert ax.get_legend().get_title().get_text() == "", ax.get_legend().get_title().get_text()
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert sum(t.startswith("linear response") for t in texts) == 1, texts
    # Curves that differ are dodged, and the legend gives the k-th curve's own shift.
    j["largest_relative_difference"] = {"relative": 0.3, "value": 0.1}
    write_json(os.path.join(d, "summary.json"), j)
    ax = plot.gain_curves(d).axes[0]
    xs = [list(c.lines[0].get_xdata()) for c in ax.containers]
    steps = [xs[k][0] / xs[0][0] for k in range(4)]
    assert steps[1] > 1 and abs(steps[3] - steps[1] ** 3) < 1e-9, steps
    title = ax.get_legend().get_title().get_text()
    assert "k-th curve" in title and "k = 1 to 3" in title, title


def test_a_switch_without_times_draws_no_time_marks_and_says_why(tmp_path):
    # Levels not told apart within their errors (a drive far above the band): no switching
    # times, the title says why, and the threshold's entry promises no t_s marks.
    d = str(tmp_path)
    make_switch(d)
    j = json.load(open(os.path.join(d, "summary.json")))
    j.update({"switching_times_defined": False, "levels_resolved": False,
              "t_s1_periods": None, "t_s2_periods": None, "switches": True})
    write_json(os.path.join(d, "summary.json"), j)
    ax = plot.switch(d).axes[-1]
    assert "not told apart" in ax.get_title().replace("\n", " "), ax.get_title()
    texts = [t.get_text() for a in plot.switch(d).axes if a.get_legend()
             for t in a.get_legend().get_texts()]
    assert not any("t_s$ marks" in t for t in texts), texts


def test_one_initial_condition_draws_no_error_band_and_says_so(tmp_path):
    # With one initial condition grains writes the standard errors as null (not 0).
    d = str(tmp_path)
    make_crystallize(d, ics=1)
    j = json.load(open(os.path.join(d, "summary.json")))
    j["random_placement_final_nkk_over_n"] = {"mean": 0.22, "stderr": None}
    write_json(os.path.join(d, "summary.json"), j)
    fig = plot.crystallize(d)
    texts = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert any("random placement" in t and "no error" in t for t in texts), texts


def test_switch_sweep_marks_levels_not_told_apart_apart_from_b_0(tmp_path):
    # A point whose on and off levels are within their errors has no switching times: a dashed
    # line and its own legend entry, not the b = 0 line's "no steady level".
    d = str(tmp_path)
    make_switch_sweep(d)
    def undefined_at_the_second(k, r):
        if k == 1:
            r[3] = r[5] = "nan"  # t_s1, t_s2: none
        return [0, 0] if k == 1 else [1, 1]
    add_columns(os.path.join(d, "sweep.csv"), ["switching_times_defined", "levels_resolved"],
                undefined_at_the_second)
    ax = plot.switch_sweep(d).axes[0]
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(t.startswith("on and off levels not told apart") for t in texts), texts
    assert not any(t.startswith("no steady level") for t in texts), texts


def test_a_crystallize_sweep_is_drawn_with_its_errors(tmp_path):
    # A crystallize sweep drew nothing and said nothing: N_kk/N (liquid and final, with their
    # standard errors) and phi against the key; with one initial condition the errors are nan.
    d = str(tmp_path)
    header = ["value", "liquid_nkk_over_n", "liquid_stderr", "final_nkk_over_n", "final_stderr",
              "final_packing_fraction", "status"]
    write_csv(os.path.join(d, "sweep.csv"), header,
              [[b, 0.25, 0.01, 0.2 + b, 0.02, 0.9 - b, "ok"] for b in (0.03, 0.05, 0.1)])
    write_json(os.path.join(d, "summary.json"), {"over": "crystallize.damping", "measure":
                                                 "crystallize"})
    fig = plot.crystallize_sweep(d)
    ax = fig.axes[0]
    assert len([c for c in ax.containers if isinstance(c, ErrorbarContainer)]) == 2
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert texts == ["final (cooled)", "liquid"], texts
    assert "N_{kk}/N" in ax.get_ylabel() and r"\phi" in fig.axes[1].get_ylabel()
    assert "no standard errors" not in ax.get_title()
    write_csv(os.path.join(d, "sweep.csv"), header,
              [[b, 0.25, "nan", 0.2 + b, "nan", 0.9 - b, "ok"] for b in (0.03, 0.05, 0.1)])
    ax = plot.crystallize_sweep(d).axes[0]
    assert not [c for c in ax.containers if isinstance(c, ErrorbarContainer)]
    assert "no standard errors" in ax.get_title()


def test_gain_curves_whose_bars_cannot_meet_are_not_dodged(tmp_path):
    # AllPart_Gain (b): the on and off states 100 times apart were dodged by a factor 1.28 in
    # A0, which only drew the off points at another amplitude. Curves whose bars overlap still
    # are. And where every curve's linear response is the same, one set of crosses is drawn.
    d = str(tmp_path)
    values = [1e-9, 1e-8, 1e-7]
    md_gain_curves_with(d, values, "gain_linear", [0.02, 0.02])
    for i, scale in enumerate((1.0, 100.0)):
        add_columns(os.path.join(d, f"curve{i}", "sweep.csv"), [],
                    lambda k, r, q=scale: (r.__setitem__(2, str(0.02 / q)), [])[1])
    write_json(os.path.join(d, "summary.json"),
               {"curves": 2, "labels": ["on", "off"], "over": "drive.amplitude",
                "x_axis": A_AXIS, "title": "on and off", "png": "gain_curves.png"})
    ax = plot.gain_curves(d).axes[0]
    xs = sorted({float(v) for c in ax.containers if isinstance(c, ErrorbarContainer)
                 for v in c.lines[0].get_xdata()})
    assert xs == values, xs
    crosses = [l for l in ax.lines if l.get_marker() == "+"]
    assert len(crosses) == 1 and sorted(float(v) for v in crosses[0].get_xdata()) == values
    # Bars that meet (the same gains): dodged, as before.
    for i in range(2):
        add_columns(os.path.join(d, f"curve{i}", "sweep.csv"), [],
                    lambda k, r: (r.__setitem__(2, "0.02"), [])[1])
    ax = plot.gain_curves(d).axes[0]
    xs = sorted({float(v) for c in ax.containers if isinstance(c, ErrorbarContainer)
                 for v in c.lines[0].get_xdata()})
    assert len(xs) == 2 * len(values), xs


def test_a_gain_curve_of_undetermined_points_alone_keeps_its_name_and_the_axis(tmp_path):
    # Every point of one curve undetermined: its legend entry vanished with its line, and with
    # nothing to scale by a gain of 3e200 stretched the axis; the linear response scales it.
    d = str(tmp_path)
    md_gain_curves_with(d, [1e-9, 1e-8], "gain_linear", [0.02])
    add_columns(os.path.join(d, "curve0", "sweep.csv"), ["determined"],
                lambda k, r: (r.__setitem__(2, "3e200" if k == 0 else "0.01"), [0])[1])
    write_json(os.path.join(d, "summary.json"),
               {"curves": 1, "labels": ["p = 0.1"], "over": "drive.amplitude", "x_axis": A_AXIS,
                "title": "one curve", "png": "gain_curves.png"})
    ax = plot.gain_curves(d).axes[0]
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(t.startswith("p = 0.1 (every point not determined") for t in texts), texts
    assert ax.get_ylim()[1] < 1e3, ax.get_ylim()


def test_a_crystallize_sweep_draws_phis_error_and_the_lag_of_compaction(tmp_path):
    # The phi panel had no bars: the initial conditions' scatter (s.e. ~0.01) read as a V-shaped
    # dependence on the damping. cold/final, what a damping sweep is run for (the lag against
    # the cooling rate), was not drawn; it is, with its error and "within/of" beside each point.
    d = str(tmp_path)
    header = ["value", "liquid_nkk_over_n", "liquid_stderr", "final_nkk_over_n", "final_stderr",
              "final_packing_fraction", "final_packing_fraction_stderr",
              "cold_over_final_packing_fraction", "cold_over_final_stderr",
              "cold_within_10_percent", "cold_of", "random_final_nkk_over_n", "status"]
    write_csv(os.path.join(d, "sweep.csv"), header,
              [[b, 0.25, 0.01, 0.2 + b, 0.02, 0.9 - b, 0.01, 0.9 + b, 0.02, k, 3, 0.248, "ok"]
               for b, k in ((0.002, 3), (0.01, 3), (0.05, 1))])
    write_json(os.path.join(d, "summary.json"), {"over": "crystallize.damping", "measure":
                                                 "crystallize"})
    fig = plot.crystallize_sweep(d)
    assert len(fig.axes) == 3
    phi = [c for c in fig.axes[1].containers if isinstance(c, ErrorbarContainer)]
    assert phi and phi[0].has_yerr
    lag = fig.axes[2]
    assert [c for c in lag.containers if isinstance(c, ErrorbarContainer)]
    counts = sorted(t.get_text() for t in lag.texts if t.get_gid() == "within-count")
    assert counts == ["1/3", "3/3", "3/3"], counts
    assert "cold / final" in lag.get_ylabel()
    # The random placement N_kk/N is read against, as crystallize.png draws it.
    texts = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "random placement (final graphs)" in texts, texts
    # Without a cold packing fraction (nan everywhere) the third panel is not drawn.
    write_csv(os.path.join(d, "sweep.csv"), header,
              [[b, 0.25, 0.01, 0.2, 0.02, 0.9, 0.01, "nan", "nan", 0, 0, "nan", "ok"]
               for b in (0.002, 0.01)])
    assert len(plot.crystallize_sweep(d).axes) == 2


def test_gain_curves_over_the_amplitude_mark_each_curves_a0_star(tmp_path):
    # AllPart_Gain_CB: the drop of G reads against A0*, where linear response opens the first
    # contact (the table printed it, the plot did not mark it): a dotted line per curve.
    d = str(tmp_path)
    md_gain_curves_with(d, [1e-9, 1e-8, 1e-7], "a0_break", [3e-8, 3e-9])
    write_json(os.path.join(d, "summary.json"),
               {"curves": 2, "labels": ["a", "b"], "over": "drive.amplitude", "x_axis": A_AXIS,
                "title": "G vs A0", "png": "gain_curves.png"})
    ax = plot.gain_curves(d).axes[0]
    lines = [l for l in ax.get_lines() if l.get_gid() == "a0-break"]
    assert sorted(l.get_xdata()[0] for l in lines) == [3e-9, 3e-8], lines
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert sum(t.startswith("$A_0^*$ of each curve") for t in texts) == 1, texts


def test_the_x_axis_follows_the_grid(tmp_path):
    # A log axis for a geometric grid, a linear one for an even grid: 1:20:401 was drawn on a
    # log axis (its ratios are all near 1) while 3:19 was not; an even grid over more than 50
    # times stays linear too, and values spread over decades unevenly go on a log axis.
    even = lambda a, b, n: [a + (b - a) * k / (n - 1) for k in range(n)]  # noqa: E731
    assert not plot.wide_positive(even(1, 20, 401))
    assert not plot.wide_positive(even(3, 19, 33))
    assert not plot.wide_positive(even(0.005, 0.4, 80))
    assert plot.wide_positive([1e-3 * 10 ** (k / 4) for k in range(13)])
    assert plot.wide_positive([1e-6, 1e-5, 3e-3, 0.2, 1.0])
    assert not plot.wide_positive([0.0, 1.0, 2.0])


def test_a_dense_gain_sweep_draws_lines_without_markers(tmp_path):
    # 2000 points drew a band of markers that hid the narrow peaks: past 200 points the curves
    # are lines and the linear reference a dotted line, named so.
    d = str(tmp_path)
    xs = [14.0 + k * 1e-3 for k in range(400)]
    write_csv(os.path.join(d, "sweep.csv"),
              ["value", "pressure", "gain", "error_estimate", "gain_linear", "contacts_changed",
               "network", "status"],
              sweep_rows(xs, [lambda x: 0.1, lambda x: 2.0 / (1 + (x - 14.2) ** 2),
                              lambda x: 1e-3, lambda x: 2.0 / (1 + (x - 14.2) ** 2)]))
    write_json(os.path.join(d, "summary.json"),
               {"over": "drive.omega", "x_axis": OMEGA_AXIS, "method": "md"})
    fig = plot.gain_sweep(d)
    errors = check_figure("gain_sweep", fig, d)
    assert not errors, "\n".join(errors)
    ax = fig.axes[0]
    long = [l for l in ax.get_lines() if len(l.get_xdata()) >= 400]
    assert long and all(l.get_marker() in (None, "None", "") for l in long), \
        [l.get_marker() for l in long]
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(t.startswith("linear response (dotted") for t in texts), texts
