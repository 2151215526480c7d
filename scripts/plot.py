#!/usr/bin/env python3
"""Draws a grains output folder as PNG (200 dpi) and SVG: python3 scripts/plot.py KIND DIR.

KIND is spectrum, sweep, spectra (several labelled spectra), vacf, or a figure name; each reads
the CSV and summary.json the matching grains command wrote into DIR. Each KIND is a function of
DIR that returns the matplotlib Figure it drew (tests/plot_test.py reads its labels and legends).
The swept key's axis label and unit come from summary.json ("x_axis", written by grains from the
scene schema), titles from summary.json (grains fills them from the resolved scene): no axis is
labelled with a scene key's name.
"""
import csv
import json
import math
import os
import re
import signal
import sys
import textwrap

if __name__ == "__main__":
    # Ctrl-C reaches this script with grains, which says what was interrupted and how to draw
    # it again: end quietly (a file half written is removed by _write), no traceback beside it.
    signal.signal(signal.SIGINT, lambda *_: sys.exit(130))

try:
    import matplotlib
except ImportError:  # grains runs this script under /usr/bin/python3, which has Debian's
    sys.exit(f"plot.py needs matplotlib, which {sys.executable} lacks: run it as "
             f"/usr/bin/python3 {' '.join(sys.argv)} (scripts/setup installs python3-matplotlib)")

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib import ticker  # noqa: E402
from matplotlib.collections import PathCollection  # noqa: E402
from matplotlib.container import ErrorbarContainer  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

DPI = 200  # every PNG; every figure is also written as SVG
# The same data draws the same bytes (runs are compared file by file): SVG ids from a fixed
# salt, and no date in the metadata.
matplotlib.rcParams["svg.hashsalt"] = "grains"

# Units of the quantities the plots draw (docs/model.md: lengths in sigma, energies in eps,
# masses in m, time in sqrt(m sigma^2 / eps)).
FREQ = r"$\sqrt{\epsilon/m\sigma^2}$"
LENGTH = r"$\sigma$"
PRESSURE = r"$\epsilon/\sigma^2$"  # after a pressure's value in titles and legends
ENERGY = r"$\epsilon$"
OMEGA = r"frequency $\omega$ [" + FREQ + "]"
GAIN = r"gain $G(\omega_0) = |F_1|/|F_3|$"
PERIODS = "drive periods"

# One colour and one marker per curve, in this order.
MARKERS = "os^vDxP*<>"


def style(i):
    """The colour and marker of curve i: no two curves of a figure share either (up to 10)."""
    return {"color": f"C{i % 10}", "marker": MARKERS[i % len(MARKERS)]}


# matplotlib's tab20: each hue dark then light, so two curves of one group share a hue.
PAIRED = ["#1f77b4", "#aec7e8", "#ff7f0e", "#ffbb78", "#2ca02c", "#98df8a", "#d62728",
          "#ff9896", "#9467bd", "#c5b0d5"]


def paired_style(group, second):
    """The colour and marker of a curve that pairs with another (umbrella sampling and cooling
    of one n): the pair shares a hue, dark for the first and light for the second; no two
    curves share a colour or a marker (up to 5 groups)."""
    k = 2 * (group % 5) + (1 if second else 0)
    return {"color": PAIRED[k], "marker": MARKERS[k % len(MARKERS)]}


def x_label(s, fallback=""):
    """The swept key's axis label with its unit, as grains wrote it into summary.json."""
    a = s.get("x_axis")
    if isinstance(a, dict) and a.get("label"):
        return a["label"]
    return s.get("over", fallback)  # a folder from a grains before x_axis


def _data_values(ax, which):
    """The finite numbers the axes draw on its x or y axis (lines, error bars, markers): a
    reference line's other coordinate (axhline's x) is in axes units and is not counted."""
    out = []
    for line in ax.lines:
        tr = line.get_transform()
        if which == "x" and tr == ax.get_yaxis_transform():
            continue
        if which == "y" and tr == ax.get_xaxis_transform():
            continue
        for v in (line.get_xdata() if which == "x" else line.get_ydata()):
            try:
                v = float(v)
            except (TypeError, ValueError):
                continue
            if math.isfinite(v):
                out.append(v)
    for c in ax.collections:  # markers drawn by scatter (error bars' lines are in ax.lines)
        offsets = c.get_offsets() if isinstance(c, PathCollection) else []
        for xy in offsets:
            try:
                v = float(xy[0] if which == "x" else xy[1])
            except (TypeError, ValueError, IndexError):
                continue
            if math.isfinite(v):
                out.append(v)
    return out


def log_scale(ax, which, **kw):
    """A log scale on ax's x or y axis when what it draws there has a positive value; otherwise
    (a tiny run: no point, or only zeros or negatives) the axis stays linear, the axes say so in
    a note and stderr says so too. Returns whether the axis is logarithmic."""
    values = _data_values(ax, which)
    if any(v > 0 for v in values):
        (ax.set_xscale if which == "x" else ax.set_yscale)("log", **kw)
        return True
    why = "no points to draw" if not values else "no positive values"
    label = (ax.get_xlabel() if which == "x" else ax.get_ylabel()) or which
    print(f"plot: {which} axis ({label}): {why}, drawn on a linear axis instead of a log one",
          file=sys.stderr)
    notes = [t for t in ax.texts if t.get_gid() == "linear-note"]
    text = f"{which}: {why}, linear axis"
    if notes:
        notes[0].set_text(notes[0].get_text() + "; " + text)
    else:
        ax.text(0.01, 0.99, text, transform=ax.transAxes, ha="left", va="top", fontsize=6,
                color="0.35", gid="linear-note")
    return False


def wide_positive(values, decades=50):
    """The sweeps' rule for a log x axis, the axis following the grid: values (finite numbers)
    all positive, at least 10 times apart and spaced about evenly in log (1e-3, 1e-2, 1e-1 or
    0.01, 0.02, 0.05, 0.1: bunched at one end of a linear axis), or spanning more than `decades`
    times unless evenly spaced (a grid a:b:n is drawn evenly: 0.005:0.4:80 on a log axis crowded
    its points at the top). False for none."""
    v = sorted({x for x in values if isinstance(x, (int, float)) and math.isfinite(x)})
    if not v or v[0] <= 0:
        return False
    # Even in log: each step's log within 1.5 times of the others' (a fine linear grid's ratios,
    # 1.0475 down to 1.0024 over 1:20:401, are all near 1, but their logs differ 19 times).
    logs = [math.log(b / a) for a, b in zip(v, v[1:])]
    if len(v) >= 3 and v[-1] / v[0] >= 10 and max(logs) <= 1.5 * min(logs):
        return True
    return v[-1] / v[0] > decades and not evenly_spaced(v)


def evenly_spaced(values):
    """Whether the distinct finite values, three or more, lie at one spacing (within 1%): a
    linear grid a:b:n."""
    v = sorted({x for x in values if isinstance(x, (int, float)) and math.isfinite(x)})
    steps = [b - a for a, b in zip(v, v[1:])]
    return len(v) >= 3 and min(steps) > 0 and max(steps) <= 1.01 * min(steps)


def ratio(a, b):
    """a / b, or nan where b is zero or either is not a number (a tiny run's zero gain)."""
    try:
        return a / b if b != 0 else float("nan")
    except TypeError:
        return float("nan")


def _shown(artist, ax):
    """Whether a legend entry's artist draws anything: a line with a finite point (positive on
    a log axis), an error bar's line, a patch or collection."""
    if isinstance(artist, ErrorbarContainer):
        artist = artist.lines[0]
    if not isinstance(artist, Line2D):
        return True
    if artist.get_linestyle() in ("None", "", " ") and artist.get_marker() in ("None", "", " ", None):
        return False
    return bool(_drawable_points(artist, ax))


def _drawable_points(line, ax):
    """A line's points in data coordinates that the axes can draw: numbers, finite, and
    positive on a log axis (y is a fraction of the axes' height for marks at the frame's edge,
    drawn with the x axis' transform)."""
    at_edge = line.get_transform() is ax.get_xaxis_transform()
    out = []
    for x, y in zip(line.get_xdata(), line.get_ydata()):
        try:
            x, y = float(x), float(y)
        except (TypeError, ValueError):
            continue
        if not (math.isfinite(x) and math.isfinite(y)):
            continue
        if ax.get_xscale() == "log" and x <= 0 or \
                ax.get_yscale() == "log" and y <= 0 and not at_edge:
            continue
        out.append((x, y))
    return out


def _line_of(artist):
    return artist.lines[0] if isinstance(artist, ErrorbarContainer) else artist


def _display_points(line, ax):
    """A line's drawable points in display coordinates."""
    out = _drawable_points(line, ax)
    return [tuple(p) for p in line.get_transform().transform(out)] if out else []


def _hidden_under(line, others, ax):
    """The first of `others` (Line2D) that covers every point of `line` on the screen, within
    their line widths and half the cover's marker, between its own points; None if none."""
    ax.get_xlim(), ax.get_ylim()  # the limits autoscaling gives: the screen coordinates' basis
    pts = _display_points(line, ax)
    if not pts:
        return None
    px = ax.figure.dpi / 72.0
    no_marker = ("None", "", " ", None)
    marked = line.get_marker() not in no_marker
    order = {id(a): i for i, a in enumerate(ax.lines)}
    for other in others:
        if other is line or not other.get_visible():
            continue
        # The same thing drawn again (each curve's linear-response crosses) does not hide it:
        # the entry stands for both.
        if (other.get_marker(), other.get_color(), other.get_linestyle()) == \
                (line.get_marker(), line.get_color(), line.get_linestyle()):
            continue
        # Only what is drawn over it hides it: a higher zorder, or the same one and later.
        if (other.get_zorder(), order.get(id(other), -1)) < (line.get_zorder(),
                                                             order.get(id(line), -1)):
            continue
        if marked:  # markers are hidden only under markers as large, at the same places
            if other.get_marker() in no_marker or other.get_markersize() < line.get_markersize():
                continue
            q = _display_points(other, ax)
            tol = px * 0.25 * other.get_markersize()
            if q and all(any(abs(x - a) <= tol and abs(y - b) <= tol for a, b in q)
                         for x, y in pts):
                return other
            continue
        if other.get_linestyle() in ("None", "", " "):
            continue  # markers alone do not hide a line between them
        q = sorted(_display_points(other, ax))
        if len(q) < 2:
            continue
        tol = px * (max(line.get_linewidth(), other.get_linewidth()) +
                    0.5 * (other.get_markersize() if other.get_marker() not in
                           ("None", "", " ", None) else 0.0))
        ok = True
        for x, y in pts:
            if not (q[0][0] - 1e-6 <= x <= q[-1][0] + 1e-6):
                ok = False
                break
            for (x0, y0), (x1, y1) in zip(q, q[1:]):
                if x0 - 1e-6 <= x <= x1 + 1e-6:
                    yy = y0 if x1 == x0 else y0 + (y1 - y0) * (x - x0) / (x1 - x0)
                    if abs(yy - y) > tol:
                        ok = False
                    break
            if not ok:
                break
        if ok:
            return other
    return None


def legend(ax, order=None, **kw):
    """A legend of the labelled artists that draw something (no empty or invisible entries,
    none for a line hidden under another one: the entry of the line that hides it says what
    lies under it); none when there are none. order(handle, label), where given, sorts the
    entries. Unless placed outside (bbox_to_anchor), save() moves it below the axes when where
    it is placed it covers data."""
    handles, labels = ax.get_legend_handles_labels()
    keep = [(h, l) for h, l in zip(handles, labels)
            if l and not l.startswith("_") and _shown(h, ax)]
    # A labelled line drawn exactly under another (linear response under MD) is not listed.
    lines = [a for a in ax.lines if a.get_visible()]
    owner = {}
    for h, l in keep:
        owner.setdefault(_line_of(h).get_color() if isinstance(_line_of(h), Line2D) else None, l)
    hidden = []
    for h, l in keep:
        if isinstance(h, Line2D):
            cover = _hidden_under(h, [o for o in lines if o is not h], ax)
            if cover is not None:
                by = next((l2 for h2, l2 in keep if _line_of(h2) is cover), None) or \
                    owner.get(cover.get_color())
                hidden.append((l, by))
    if hidden:
        drop = {l for l, _ in hidden}
        notes = {}
        for l, by in hidden:
            if by is not None and by not in drop:
                notes.setdefault(by, []).append(l)
        # What lies under an entry goes on lines of its own (one line of three labels ran a
        # legend off both edges of the figure).
        keep = [(h, l + ("\nunder it: " + ",\n".join(notes[l]) if l in notes else ""))
                for h, l in keep if l not in drop]
    if order is not None:
        keep.sort(key=lambda hl: order(*hl))
    if ax.get_legend() is not None:
        ax.get_legend().remove()
    if keep:
        kw.setdefault("fontsize", 8)
        ax.legend([h for h, _ in keep], [l for _, l in keep], **kw)
        if "bbox_to_anchor" not in kw:
            ax.get_legend().set_gid("grains-movable")
            ax.get_legend()._grains_handles = [h for h, _ in keep]  # to draw it again below


def _covers_data(leg, ax, renderer):
    """Whether a legend's box overlaps what the axes draw: a line's path, an error bar, a
    marker, a filled band (not the spans of a reference, nor a band with gid "shade")."""
    box = leg.get_window_extent(renderer)
    for line in ax.lines:
        if not line.get_visible():
            continue
        path = line.get_transform().transform_path(line.get_path())
        if line.get_linestyle() not in ("None", "", " ") and \
                path.intersects_bbox(box, filled=False):
            return True
        if any(box.contains(x, y) for x, y in path.vertices):
            return True
    for c in ax.collections:
        if isinstance(c, PathCollection):
            pts = c.get_offset_transform().transform(c.get_offsets())
            if any(box.contains(x, y) for x, y in pts):
                return True
        elif type(c).__name__ == "LineCollection":
            tr = c.get_transform()
            if any(tr.transform_path(pth).intersects_bbox(box, filled=False)
                   for pth in c.get_paths()):
                return True
        elif type(c).__name__ == "PolyCollection" and c.get_gid() != "shade":
            tr = c.get_transform()  # a band that is data (a gap between its edges)
            if any(tr.transform_path(pth).intersects_bbox(box, filled=True)
                   for pth in c.get_paths()):
                return True
    return False


def place_legends(fig):
    """Every legend legend() placed inside its axes that covers data there, or is wider than the
    axes, is moved below the axes, under its tick labels and axis label, in as many columns as
    fit."""
    from matplotlib.transforms import offset_copy
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    moved = False
    for ax in fig.axes:
        leg = ax.get_legend()
        if leg is None or leg.get_gid() != "grains-movable":
            continue
        # Over the data, or wider than the axes (it would cover the tick labels beside them).
        wide = leg.get_window_extent(r).width > ax.get_window_extent(r).width
        if not wide and not _covers_data(leg, ax, r):
            continue
        handles, texts = leg._grains_handles, [t.get_text() for t in leg.get_texts()]
        size = leg.get_texts()[0].get_fontsize() if leg.get_texts() else 8
        below = ax.get_window_extent(r).y0 - ax.xaxis.get_tightbbox(r).y0
        shift = offset_copy(ax.transAxes, fig=fig, y=-(below * 72.0 / fig.dpi + 3),
                            units="points")
        widest = max(len(t) for t in texts)
        ncol = 2 if widest < 40 and len(texts) > 1 else 1
        title = leg.get_title().get_text() or None  # a dodge's note, kept with its legend
        ax.legend(handles, texts, fontsize=size, loc="upper center", bbox_to_anchor=(0.5, 0.0),
                  bbox_transform=shift, ncol=ncol, title=title,
                  title_fontsize=leg.get_title().get_fontsize()).set_gid("grains-moved")
        moved = True
    return moved


def tick_text(v, plain, digits=2):
    """A log axis' tick: as written (0.02, 200) on an axis within [1e-3, 1e4], else 10^e on a
    decade and 2x10^-5 between; digits: the significant digits between decades (more on an
    axis too narrow for two to tell its ticks apart)."""
    if not (v > 0 and math.isfinite(v)):
        return ""
    if plain:  # 100 and 1000 alike, not 100 and 1e+03
        return str(int(round(v))) if v >= 1 and abs(v - round(v)) < 1e-9 * v else \
            f"{v:.{max(3, digits)}g}"
    e = math.floor(math.log10(v) + 1e-9)
    m = v / 10.0 ** e
    if abs(m - 1.0) < 1e-6:
        return f"$10^{{{e}}}$"
    return f"${m:.{digits}g}\\times10^{{{e}}}$"


def readable_log_ticks(ax):
    """A log axis that spans under 2.5 decades may show one or two decade labels: where the
    decades alone do not label three ticks, label 1, 2 and 5 of each decade (or 1, 2, 3, 5, or
    every tick, whichever first labels three; evenly spaced ticks on a span too short for that)."""
    for axis, lim, scale in ((ax.xaxis, ax.get_xlim(), ax.get_xscale()),
                             (ax.yaxis, ax.get_ylim(), ax.get_yscale())):
        lo, hi = sorted(lim)
        if scale != "log" or not (lo > 0 and math.isfinite(hi)):
            continue
        if getattr(axis, "grains_fixed_ticks", False):  # ticks at the values a plot chose
            continue
        decades = math.log10(hi) - math.log10(lo)  # hi / lo overflows for lo ~ 1e-300
        if decades >= 2.5:
            continue
        loc = ticker.MaxNLocator(nbins=4)  # under about a third of a decade: evenly spaced
        for subs in ((1.0,), (1.0, 2.0, 5.0), (1.0, 2.0, 3.0, 5.0),
                     tuple(float(k) for k in range(1, 10))):
            log_loc = ticker.LogLocator(base=10.0, subs=subs, numticks=30)
            if sum(lo <= t <= hi for t in log_loc.tick_values(lo, hi)) >= 3:
                loc = log_loc  # the fewest ticks per decade that label three
                break
        axis.set_major_locator(loc)
        plain = lo >= 1e-3 and hi <= 1e4
        # Evenly spaced ticks on a narrow span differ in the digits the span leaves: enough of
        # them that no two ticks read the same (3.70, 3.72, not 3.7 and 3.7).
        # (A LogLocator on a span under a decade places linear ticks too.)
        digits = 2
        ticks = [t for t in loc.tick_values(lo, hi) if lo <= t <= hi and t > 0]
        while digits < 8 and len({tick_text(t, plain, digits) for t in ticks}) < len(ticks):
            digits += 1
        axis.set_major_formatter(ticker.FuncFormatter(
            lambda v, _p, q=plain, n=digits: tick_text(v, q, n)))
        axis.set_minor_formatter(ticker.NullFormatter())


def _cell(v):
    try:
        return float(v)
    except ValueError:
        return v


def rows(path, failed=False):
    """A CSV's rows as dicts of numbers (text cells, such as a sweep's status, stay text). A sweep's
    failed points (status other than "ok") are left out unless failed=True."""
    with open(path) as f:
        r = [{k: _cell(v) for k, v in row.items()} for row in csv.DictReader(f)]
    return r if failed else [x for x in r if x.get("status", "ok") == "ok"]


def _ok(r):
    return r.get("status", "ok") == "ok"


def _changed(r):
    return _ok(r) and r.get("contacts_changed", 0) == 1


def _network(r):
    return r.get("network", r.get("contacts_changed", 0))


def sweep_segments(data, split=None, skip=None):
    """A sweep's rows (in order of value) as runs to join by lines: a failed point ends a run, and
    so does a change of contact network from one point to the next (the network column: the
    index of the point's network among the sweep's, 0 the base point's), so no line is drawn
    across either; with split, so does a change of split(row) (the bands a gap lies between);
    with skip, a row for which skip(row) holds is left out and ends a run, as a failed one."""
    runs, run = [], []
    for r in sorted(data, key=lambda r: r["value"]):
        if not _ok(r) or skip is not None and skip(r):
            if run:
                runs.append(run)
            run = []
            continue
        if run and (_network(run[-1]) != _network(r) or
                    split is not None and split(run[-1]) != split(r)):
            runs.append(run)
            run = []
        run.append(r)
    if run:
        runs.append(run)
    return runs


def mark_sweep_points(ax, data, y=None):
    """Marks a sweep's failed points (a red dotted line at the value, status in summary.json and
    sweep.csv) and the points whose contact network differs from the base point's (a red open
    square around the point, at y(r))."""
    failed = [r["value"] for r in data if not _ok(r)]
    for i, x in enumerate(failed):
        ax.axvline(x, ls=":", c="red", lw=1, label="failed point" if i == 0 else None)
    changed = [r for r in data if _changed(r)]
    if changed and y is not None:
        ax.plot([r["value"] for r in changed], [y(r) for r in changed], "s", ms=9, mfc="none",
                mec="red", label="contact network changed")


def mark_refined_points(ax, data, y, color=None):
    """The points --refine added (sweep.csv's refined = 1) drawn hollow over the grid's filled
    ones, so that a cluster of them near a maximum is not read as a finer grid."""
    extra = [r for r in data if r.get("refined") == 1 and _ok(r) and isinstance(y(r), float)]
    if extra:
        # One legend entry per panel, for the on and off states' alike.
        said = any(str(l.get_label()).endswith("refinement points (hollow)") for l in ax.lines)
        ax.plot([r["value"] for r in extra], [y(r) for r in extra], "o", ms=4, mfc="white",
                mec=color or "C0", mew=1, zorder=6,
                label=None if said else f"{len(extra)} refinement points (hollow)")


def undetermined(r, key="determined"):
    """A sweep row whose value's error is not below it (sweep.csv's determined column 0): not
    measured, whatever its digits say; folders from before the column read as determined."""
    return _ok(r) and r.get(key, 1) == 0


def mark_undetermined(ax, data, y, key="determined", color="0.5", alone_label=None):
    """The rows whose error is not below their value, drawn faded and hollow as diamonds (the
    measured points are circles or squares), unjoined and without their (meaningless) bars.
    Those more than a decade beyond what the panel has drawn (a gain of 1e281 from a drive
    below the output's floor would flatten every other point) are drawn at the axis' edge, a
    triangle pointing the way they lie, without stretching the axis."""
    pts = [r for r in data if undetermined(r, key) and isinstance(y(r), float)
           and math.isfinite(y(r)) and y(r) > 0]
    if not pts:
        return
    known = [y(r) for r in data if _ok(r) and not undetermined(r, key)
             and isinstance(y(r), float) and math.isfinite(y(r)) and y(r) > 0]
    # Nothing determined to scale by: the linear response, where the rows have it (a curve of
    # undetermined gains alone stretched its axis to 1e210).
    if not known:
        known = [r["gain_linear"] for r in data if isinstance(r.get("gain_linear"), float)
                 and math.isfinite(r["gain_linear"]) and r["gain_linear"] > 0]
    drawn = ax.dataLim
    if ax.has_data() and drawn.y0 > 0 and math.isfinite(drawn.y1):
        lo, hi = drawn.y0, drawn.y1
        if known:
            lo, hi = min(lo, min(known)), max(hi, max(known))
    else:
        lo, hi = (min(known), max(known)) if known else (0.0, math.inf)
    near = [r for r in pts if lo / 10 <= y(r) <= 10 * hi]
    said = {str(l.get_label()) for l in ax.lines}
    if near:
        text = "not determined (error $\\geq$ value):\nfaded $\\diamond$, no bar"
        # A series with nothing determined names itself here (its own entry had no points).
        ax.plot([r["value"] for r in near], [y(r) for r in near], "d", ms=6, mfc="none",
                mec=color, alpha=0.6, gid="undetermined", zorder=4,
                label=f"{alone_label} (every point not determined: faded $\\diamond$)"
                if alone_label else "_undetermined" if text in said else text)
    for side, at, mark in (("above", 0.97, "^"), ("below", 0.03, "v")):
        # One grey triangle per value and side, whichever series it is (the on and off
        # states' at one A0 coincide: the second hid the first's legend entry).
        edge = getattr(ax, "grains_edge", set())
        far = [r for r in pts if (y(r) > 10 * hi if side == "above" else y(r) < lo / 10)
               and (side, r["value"]) not in edge]
        ax.grains_edge = edge | {(side, r["value"]) for r in far}
        if not far:
            continue
        # x in data, y in the axes' own units: at the edge, whatever the limits become.
        text = "not determined, beyond the axis\n(drawn at its edge)"
        ax.plot([r["value"] for r in far], [at] * len(far), mark, ms=5, mfc="none", mec="0.4",
                transform=ax.get_xaxis_transform(), gid="undetermined-off-axis",
                zorder=4, label="_undetermined-off" if text in said else text)
        # The x axis still spans them (an artist in axes units does not move the limits): an
        # empty point at their values, at a height the axis already has.
        mid = math.sqrt(lo * hi) if lo > 0 and math.isfinite(hi) else (known or [1.0])[0]
        ax.plot([r["value"] for r in far], [mid] * len(far), ls="none", marker="",
                gid="undetermined-x-span")
        said.add(text)


def no_zero_bars(e):
    """Error bars without the zero ones (NaN: matplotlib draws neither bar nor caps there), or
    None when none is left; e is one list, or [below, above]."""
    def clean(v):
        return [x if isinstance(x, (int, float)) and math.isfinite(x) and x > 0 else math.nan
                for x in v]
    two = bool(e) and isinstance(e[0], list)
    out = [clean(e[0]), clean(e[1])] if two else clean(e)
    flat = out[0] + out[1] if two else out
    return None if all(math.isnan(x) for x in flat) else out


def draw_runs(ax, data, y, yerr=None, fmt="o-", label=None, shift=None, skip=None, **kw):
    """Draws y against the swept value, joined only within sweep_segments' runs (skip: rows left
    out, as there); shift(x), where given, is where a value is drawn (a dodge that keeps two
    series' error bars apart)."""
    first = True
    line = None
    for run in sweep_segments(data, skip=skip):
        x = [shift(r["value"]) if shift else r["value"] for r in run]
        kws = dict(kw)
        if line is not None and "color" not in kws:
            kws["color"] = line
        if yerr is None:
            h = ax.plot(x, [y(r) for r in run], fmt, label=label if first else None, **kws)[0]
        else:
            e = [yerr(r) for r in run]  # one number per point, or (below, above)
            if e and isinstance(e[0], tuple):
                e = [[lo for lo, _ in e], [up for _, up in e]]
            e = no_zero_bars(e)
            if e is None:  # no bar to draw: a cap at the point would read as a bar of zero
                kws = {k: v for k, v in kws.items()
                       if k not in ("capsize", "capthick", "elinewidth", "ecolor", "barsabove",
                                    "errorevery", "lolims", "uplims", "xlolims", "xuplims")}
                h = ax.plot(x, [y(r) for r in run], fmt, label=label if first else None,
                            **kws)[0]
            else:
                h = ax.errorbar(x, [y(r) for r in run], yerr=e, fmt=fmt,
                                label=label if first else None, **kws).lines[0]
        line = h.get_color()
        first = False


MEASURED = {"spectrum": "widest band gap $w$", "gain": r"gain $G = |F_1|/|F_3|$",
            "switch": r"switching times $t_s$", "vacf": r"$D(\omega)$",
            "band_knobs": r"widest gap $\langle w \rangle$", "crystallize": r"$N_{kk}/N$"}


def _number(v):
    return f"{v:.4g}" if isinstance(v, (int, float)) else str(v)


def sweep_title(s, data, measured=None, over=None, value=None):
    """A sweep plot's title: the figure's own (filled by grains from the resolved scene) when it
    has one, else what `grains sweep` ran: what is measured against what is swept, over which
    values, of which scene, with which --set. `over` and `value` (a map of the swept values)
    say it as the plot's x axis does where that is not the key itself."""
    if s.get("title"):
        return s["title"]
    what = measured or MEASURED.get(s.get("measure", ""), s.get("measure", "the measurement"))
    if s.get("method") and s.get("measure") == "gain":
        what += f" ({s['method']})"
    axis = s.get("x_axis") if isinstance(s.get("x_axis"), dict) else {}
    over = over or axis.get("symbol") or s.get("over", "the swept key")
    def span_of(vs):
        if len(vs) > 1:
            return f"{len(vs)} points from {_number(vs[0])} to {_number(vs[-1])}"
        return f"one point at {_number(vs[0])}" if vs else "no points"
    raw = sorted(r["value"] for r in data if isinstance(r.get("value"), (int, float)))
    values = sorted((value or (lambda v: v))(v) for v in raw)
    span = span_of(values)
    # A mapped axis (sigma_on - sigma_off = -control_delta) also says the values as typed: the
    # sign flip read as a mistake.
    if value is not None and values != raw and raw:
        key = s.get("over", "the swept key")
        span += (f" ({key} = {_number(raw[0])})" if len(raw) == 1 else
                 f" ({key} from {_number(raw[0])} to {_number(raw[-1])})")
    scene = s.get("scene_source") or ""
    scene = os.path.basename(scene) if scene and not scene.startswith("<") else scene
    sets = [x for x in s.get("sets", []) if isinstance(x, str)]
    tail = ", ".join(x for x in [scene] + [f"--set {x}" for x in sets] if x)
    return f"{what} against {over}: {span}" + (f" ({tail})" if tail else "")


def summary(d):
    with open(os.path.join(d, "summary.json")) as f:
        return json.load(f)


def _write(fig, d, name, fmt):
    """Writes one file all or nothing: to a temporary beside it, renamed into place when whole."""
    out = os.path.join(d, name)
    tmp = os.path.join(d, f".grains-tmp-{os.getpid()}-{name}")
    try:
        with open(tmp, "wb") as f:
            fig.savefig(f, dpi=DPI, format=fmt, metadata={"Date": None} if fmt == "svg" else None)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, out)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    _list_as_grains(d, name)
    if not os.environ.get("GRAINS_QUIET"):  # grains --quiet: progress left out, notes kept
        print(f"plot: wrote {out}")


def _list_as_grains(d, name):
    """Adds the picture to the folder's list of grains' files (.grains-files, where the folder has
    one), with its size and modification time, so that the next grains run in the folder takes
    it for grains' (a figure redrawn by hand is not the user's). A folder without a list is left
    without one: a list naming only the pictures would make its data files the user's."""
    listed = os.path.join(d, ".grains-files")
    try:
        with open(listed) as f:
            j = json.load(f)
    except (OSError, ValueError):
        return
    if not isinstance(j, dict) or j.get("format") != "grains files 1" or \
            not isinstance(j.get("files"), dict):
        return
    st = os.stat(os.path.join(d, name))
    j["files"][name] = [st.st_size, st.st_mtime_ns]
    tmp = os.path.join(d, f".grains-tmp-{os.getpid()}-list-.grains-files")
    try:
        with open(tmp, "w") as f:
            json.dump(j, f, indent=1)
            f.write("\n")
        os.replace(tmp, listed)
    except OSError:
        if os.path.exists(tmp):
            os.remove(tmp)


def _words(text):
    """The text's words: split at spaces outside $...$ (a mathtext run is never broken)."""
    words, cur, math_on = [], "", False
    for ch in text:
        if ch == "$":
            math_on = not math_on
        if ch == " " and not math_on:
            if cur:
                words.append(cur)
            cur = ""
        else:
            cur += ch
    if cur:
        words.append(cur)
    # "W = 10", "p = 0.1 <-> 0.032", "5 +- 2" stay on one line: a binding token joins the words
    # either side of it.
    glued = []
    for w in words:
        if glued and (w in _BINDING or glued[-1].endswith(_BINDING_ENDS)):
            glued[-1] += " " + w
        else:
            glued.append(w)
    return glued


_BINDING = ("=", "<->", "\u2194", r"$\leftrightarrow$", "+-", r"$\pm$", "~", "<", ">", "<=", ">=")
_BINDING_ENDS = tuple(" " + b for b in _BINDING)


def _wrapped(words, width):
    lines, cur = [], ""
    for w in words:
        if cur and len(cur) + 1 + len(w) > width:
            lines.append(cur)
            cur = w
        else:
            cur = f"{cur} {w}" if cur else w
    if cur:
        lines.append(cur)
    return "\n".join(lines)


def _room(fig, t, renderer):
    """The width in pixels a title may take: its axes' width (a panel's title never runs over
    the next panel), the figure's for the figure's own title."""
    ax = t.axes
    fw = fig.bbox.width
    if ax is None:
        return 0.96 * fw
    return min(max(ax.get_window_extent(renderer).width, 0.5 * fw / len(fig.axes)) * 1.05,
               0.96 * fw)


def fit_titles(fig):
    """Wraps every title (the axes' and the figure's) at spaces between words until it is no
    wider than its room, and shrinks its font (to 5 pt at least) if three lines are not enough:
    no title is cut off at the figure's edge."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    texts = [ax.title for ax in fig.axes]
    if fig._suptitle is not None:
        texts.append(fig._suptitle)
    for t in texts:
        text = t.get_text()
        if not text.strip():
            continue
        words = _words(text.replace("\n", " "))
        room = _room(fig, t, renderer)
        while True:
            best = None
            for width in range(len(text), 9, -2):
                t.set_text(_wrapped(words, width))
                if t.get_window_extent(renderer).width <= room:
                    best = t.get_text()
                    break
            if best is not None and best.count("\n") < 3 or t.get_fontsize() <= 5:
                t.set_text(best if best is not None else _wrapped(words, 10))
                break
            t.set_fontsize(t.get_fontsize() - 1)


# Plain-text quantities as scene titles and labels write them, and their symbols: every title,
# legend entry and label shows the symbol (omega0 T/2pi -> $\omega_0 T/2\pi$), never a mix.
_B, _E = r"(?<![\w.{$\\])", r"(?![\w}])"
SYMBOLS = [(re.compile(_B + a + _E), b) for a, b in (
    (r"omega0\s*(T|Delta|t)\s*/\s*2\s*pi",
     lambda m: "$\\omega_0 " + {"Delta": "\\Delta"}.get(m.group(1), m.group(1)) + " / 2\\pi$"),
    (r"omega0", r"$\\omega_0$"), (r"omega_0", r"$\\omega_0$"), (r"A0", r"$A_0$"),
    (r"m_L\s*/\s*m_S", r"$m_L/m_S$"), (r"p_on", r"$p_{on}$"), (r"p_off", r"$p_{off}$"),
    (r"G_on", r"$G_{on}$"), (r"G_off", r"$G_{off}$"), (r"N_kk", r"$N_{kk}$"),
    (r"N_L", r"$N_L$"), (r"N_S", r"$N_S$"), (r"sigma_k", r"$\\sigma_k$"),
    (r"eps\s*/\s*sigma\^2", r"$\\epsilon/\\sigma^2$"),
    (r"Delta\s*sigma\s*/\s*sigma", r"$\\Delta\\sigma/\\sigma$"), (r"Delta\s*t", r"$\\Delta t$"),
    (r"sigma", r"$\\sigma$"), (r"2\s*sqrt\(3\)", r"$2\\sqrt{3}$"))] + [
    (re.compile(r"(?<![$\\])<->(?![$])"), r"$\\leftrightarrow$")]


def symbols(text):
    """text with its plain-text quantities (omega0, A0, m_L/m_S, N_kk, p_on ...) as mathtext
    symbols, outside $...$ only; scene keys (gain.p_off) stay as they are."""
    if not text or "$" not in text and not any(c in text for c in "0_<saeD"):
        return text
    parts = text.split("$")
    if len(parts) % 2 == 0:  # an unpaired $: leave the text alone
        return text
    for k in range(0, len(parts), 2):
        for pat, rep in SYMBOLS:
            parts[k] = pat.sub(rep, parts[k])
    return "$".join(parts).replace("$$", "")


def symbolise(fig):
    """Every title, axis label, legend entry and labelled artist of the figure in symbols."""
    texts = [ax.title for ax in fig.axes] + ([fig._suptitle] if fig._suptitle else [])
    for ax in fig.axes:
        texts += [ax.xaxis.label, ax.yaxis.label]
        if ax.get_legend() is not None:
            texts += list(ax.get_legend().get_texts())
            if ax.get_legend().get_title() is not None:
                texts.append(ax.get_legend().get_title())
        for a in ax.lines + ax.containers + ax.collections + ax.patches:
            lab = a.get_label()
            if lab and not lab.startswith("_"):
                a.set_label(symbols(lab))
    for t in texts:
        t.set_text(symbols(t.get_text()))


def declutter_ticks(fig):
    """A linear axis (or a log one within a decade) whose tick labels run into each other
    (14.35014.375... on a narrow panel) gets fewer ticks, until its labels stand apart."""
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    for ax in fig.axes:
        for axis, scale, lim in ((ax.xaxis, ax.get_xscale(), ax.get_xlim),
                                 (ax.yaxis, ax.get_yscale(), ax.get_ylim)):
            # A log axis within a decade has evenly spaced ticks (readable_log_ticks): the same.
            lo, hi = sorted(lim())
            short_log = scale == "log" and lo > 0 and math.log10(hi) - math.log10(lo) < 1
            if not (scale == "linear" or short_log) or not axis.get_visible():
                continue
            for nbins in (6, 4, 3, 2):
                boxes = labels_in_view(axis, lim(), r)
                if not overlapping(boxes, axis is ax.xaxis):
                    break
                axis.set_major_locator(ticker.MaxNLocator(nbins=nbins))
                fig.canvas.draw()


def labels_in_view(axis, lim, r):
    lo, hi = sorted(lim)
    return [t.label1.get_window_extent(r) for t in axis.get_major_ticks()
            if t.label1.get_visible() and t.label1.get_text() and lo <= t.get_loc() <= hi]


def overlapping(boxes, horizontal):
    """Whether two neighbouring tick labels overlap or nearly touch (under 2 px apart)."""
    key = (lambda b: b.x0) if horizontal else (lambda b: b.y0)
    b = sorted(boxes, key=key)
    return any((b[i + 1].x0 - b[i].x1 if horizontal else b[i + 1].y0 - b[i].y1) < 2
               for i in range(len(b) - 1))


def save(fig, d, name, fmt=None):
    """Writes the figure as NAME (PNG, 200 dpi) and as the same stem in SVG; returns it."""
    for ax in fig.axes:
        readable_log_ticks(ax)
    symbolise(fig)
    fit_titles(fig)
    fig.tight_layout()
    if place_legends(fig):  # a legend over the data goes below its axes
        fig.tight_layout()
    fit_titles(fig)  # the panels tight_layout left may be narrower than before
    fig.tight_layout()
    declutter_ticks(fig)
    stem = name.rsplit(".", 1)[0]
    _write(fig, d, stem + ".png", "png")
    _write(fig, d, stem + ".svg", "svg")
    return fig


def spectrum(d):
    s = summary(d)
    data = rows(os.path.join(d, "spectrum.csv"))
    fig, ax = plt.subplots(figsize=(5, 3.6))
    ax.plot([r["k"] for r in data], [r["omega"] for r in data], "o", ms=3)
    if s.get("target_omega"):
        ax.axhline(s["target_omega"], ls="--", c="gray", lw=1,
                   label=f"target $\\omega$ = {s['target_omega']:.4g}")
    if s.get("gap_width"):
        ax.axhspan(s["gap_low"], s["gap_high"], color="C1", alpha=0.15, label=f"widest gap w = {s['gap_width']:.3g}")
    legend(ax, loc="upper left")
    ax.set_xlabel("mode index $k$ (ascending)")
    ax.set_ylabel(r"eigenfrequency $\omega_k$ [" + FREQ + "]")
    ax.set_title(f"N = {s['n_grains']}, p = {s['pressure']:.3g} {PRESSURE}", fontsize=9)
    return save(fig, d, "spectrum.png")


def spectra(d):
    s = summary(d)
    data = rows(os.path.join(d, "spectra.csv"))
    fig, ax = plt.subplots(figsize=(5.2, 3.8))
    variants = s.get("variants", [])
    for i, lab in enumerate(s["labels"]):
        pts = [r for r in data if int(r["variant"]) == i]
        # A packing whose contacts are not the lattice's (the rows slid) says so in its label.
        v = variants[i] if i < len(variants) and isinstance(variants[i], dict) else {}
        if v.get("network_intact") is False and "n_contacts" in v:
            lab += f" (slid: {v['n_contacts']} contacts, the lattice {v.get('lattice_contacts')})"
        ax.plot([r["k"] for r in pts], [r["omega"] for r in pts], ls="none", ms=3.5, mfc="none",
                label=lab, **style(i))
    for k, w in enumerate(s.get("lines", [])):
        ax.axhline(w, ls="--", c="gray", lw=1, label=r"$\omega_0$ = " + f"{w:g}" if k == 0 else None)
    ax.set_xlabel("mode index $k$ (ascending)")
    ax.set_ylabel(r"eigenfrequency $\omega_k$ [" + FREQ + "]")
    legend(ax)
    ax.set_title(s.get("title", ""), fontsize=9)
    return save(fig, d, s.get("png", "spectra.png"))


def dpdr(d, s, data):
    fig, ax = plt.subplots(figsize=(5, 3.6))
    x = [-r["value"] for r in data]
    y = [ratio(r["pressure_before_control"] - r["pressure"], r["pressure_before_control"])
         for r in data]
    ax.plot(x, y, "o-", ms=4)
    full = max((r["control_grain_contacts"] for r in data), default=0)
    lost = [-r["value"] for r in data if r["control_grain_contacts"] < full]
    if lost:
        ax.axvline(min(lost), ls="--", c="gray", label="control grain loses a contact")
    elif data:  # the scene's description promises the line: say why there is none
        # Two short lines, top left: the curve rises to the right, so the corner is free.
        ax.text(0.02, 0.98, f"the control grain keeps its {full:g} contacts\nover the whole "
                "range (no dashed line)", transform=ax.transAxes, ha="left", va="top", fontsize=7,
                color="0.3", gid="no-contact-lost")
    ax.set_xlabel(r"$(\sigma_{on} - \sigma_{off}) / \sigma_{on}$ of the control grain")
    ax.set_ylabel(r"$(p_{on} - p_{off}) / p_{on}$")
    log_scale(ax, "x")
    log_scale(ax, "y")
    legend(ax)
    ax.set_title(sweep_title(s, data, r"$(p_{on} - p_{off}) / p_{on}$",
                             over=r"$(\sigma_{on} - \sigma_{off}) / \sigma_{on}$",
                             value=lambda v: -v), fontsize=9)
    return save(fig, d, s.get("png", "dpdr.png"))


def fourier(d):
    s = summary(d)
    fig, ax = plt.subplots(figsize=(5.2, 3.6))
    for name, lab, st in (("fourier_on.csv", "p = %g %s" % (s["on"]["pressure"], PRESSURE), "-"),
                          ("fourier_off.csv",
                           "p = %g %s" % (s.get("off", {}).get("pressure", 0), PRESSURE), "--")):
        path = os.path.join(d, name)
        if not os.path.exists(path):
            continue
        data = [r for r in rows(path) if r["omega"] <= 30]
        ax.plot([r["omega"] for r in data], [r["F1"] for r in data], st, lw=0.8,
                label=r"$F_1$ (output), " + lab)
    data = [r for r in rows(os.path.join(d, "fourier_on.csv")) if r["omega"] <= 30]
    ax.plot([r["omega"] for r in data], [r["F3"] for r in data], ":", lw=0.8,
            label=r"$F_3$ (input)")
    ax.set_xlabel(OMEGA)
    # grains writes amplitudes 2|F|/M (the drive's bin reads A0); a folder from a grains before
    # that holds the raw sums, M/2 times more: its axis says so rather than claim a length.
    on = s.get("on", {})
    peak = max((r["F3"] for r in data), default=0.0)
    a0 = on.get("F3_amplitude") or on.get("amplitude")
    raw = isinstance(a0, (int, float)) and a0 > 0 and peak > 10 * a0
    ax.set_ylabel(r"$|F(\omega)|$, the DFT's sum (older folder)" if raw else
                  r"amplitude $2|F(\omega)|/M$ [" + LENGTH + "]" +
                  "\n(M: the window's samples; a sine of amplitude A reads A)")
    log_scale(ax, "y")
    # Away from omega0 the drive's spectrum is rounding (about 1e-15 of its peak): the axis
    # stops a decade below the output's smallest value rather than give half its range to it.
    f1 = [v for ln in ax.lines[:-1] for v in ln.get_ydata() if v > 0]
    f3 = [r["F3"] for r in data if r["F3"] > 0]
    if ax.get_yscale() == "log" and f1 and f3 and min(f3) < 0.1 * min(f1):
        floor = 0.1 * min(f1)
        ax.set_ylim(bottom=floor)
        rest = sorted(v for v in f3 if v < floor)
        ax.text(0.01, 0.01, "$F_3$ away from $\\omega_0$ is rounding (typically %.0e of its "
                "peak), below the axis" % (rest[len(rest) // 2] / peak), transform=ax.transAxes,
                ha="left", va="bottom", fontsize=6, color="0.3", gid="floor-note")
    legend(ax)
    w0, periods = on.get("omega0"), on.get("periods")
    title = s.get("title") or (
        "spectra of the drive (port 3) and the output (port 1)" +
        (f", $\\omega_0$ = {w0:g}" if isinstance(w0, (int, float)) else "") +
        (f", window {periods:g} periods" if isinstance(periods, (int, float)) else ""))
    ax.set_title(title, fontsize=9)
    return save(fig, d, s.get("png", "fourier.png"))


def gap_bands(d, data):
    """{value: the number of modes below the point's widest gap} (which two bands it lies
    between): the sweep's gap_modes_below column, or for a folder from a grains before it the
    modes of spectra.csv at or below gap_low. A point without it maps to None."""
    out = {}
    for r in data:
        k = r.get("gap_modes_below")
        if isinstance(k, float) and math.isfinite(k) and k >= 0:
            out[r["value"]] = int(k)
    path = os.path.join(d, "spectra.csv")
    if len(out) < len(data) and os.path.exists(path):
        modes = {}
        for m in rows(path):
            modes.setdefault(m["value"], []).append(m["omega"])
        for r in data:
            low, om = r.get("gap_low"), modes.get(r["value"])
            if r["value"] not in out and om and isinstance(low, float) and r.get("gap_width", 0) > 0:
                out[r["value"]] = sum(w <= low * (1 + 1e-12) for w in om)
    return out


def crystallize_sweep(d):
    """A crystallisation swept over one key: the liquid's and the cooled packing's N_kk/N, the
    final packing fraction, and how far compaction lags the cooling (the packing fraction when
    T first fell below 1e-4 over the final one, with how many initial conditions were then
    within 10% of it), each with its standard error over the initial conditions (none with
    one); failed points marked, runs never joined across them."""
    s = summary(d)
    data = rows(os.path.join(d, "sweep.csv"), failed=True)
    cold = any(_ok(r) and isinstance(r.get("cold_over_final_packing_fraction"), float)
               and math.isfinite(r["cold_over_final_packing_fraction"]) for r in data)
    fig, axs = plt.subplots(1, 3 if cold else 2, figsize=(13.5 if cold else 9.5, 3.8))
    # The liquid's bars beside the final ones, not on them (their caps interleaved).
    shifts, dodge_text = dodges([r["value"] for r in data if _ok(r)], 2)
    for i, (key, err, lab) in enumerate((("final_nkk_over_n", "final_stderr", "final (cooled)"),
                                         ("liquid_nkk_over_n", "liquid_stderr", "liquid"))):
        draw_runs(axs[0], data, lambda r, k=key: r[k], yerr=lambda r, e=err: r.get(e),
                  fmt="-", label=lab, ms=4, capsize=2, mfc="none", shift=shifts[i], **style(i))
    # The random placement's N_kk/N, which the others are read against (as in crystallize.png).
    if any(_ok(r) and isinstance(r.get("random_final_nkk_over_n"), float)
           and math.isfinite(r["random_final_nkk_over_n"]) for r in data):
        draw_runs(axs[0], data, lambda r: r["random_final_nkk_over_n"], fmt="--", color="0.4",
                  lw=1, label="random placement (final graphs)",
                  skip=lambda r: not math.isfinite(r.get("random_final_nkk_over_n", math.nan)))
    # The packing fraction's error: the initial conditions scatter by about as much as phi
    # moves with the key, and a panel without bars reads that scatter as a trend.
    draw_runs(axs[1], data, lambda r: r["final_packing_fraction"],
              yerr=lambda r: r.get("final_packing_fraction_stderr"), fmt="-", label="final",
              ms=4, capsize=2, **style(0))
    panels = [(axs[0], NKK), (axs[1], PHI)]
    if cold:
        ax = axs[2]
        draw_runs(ax, data, lambda r: r["cold_over_final_packing_fraction"],
                  yerr=lambda r: r.get("cold_over_final_stderr"), fmt="-",
                  label="at T = 1e-4 over final (1: compacted by then);\nk/n beside a point: "
                  "k of the n that got that cold\nwere within 10% of their final phi", ms=4,
                  capsize=2, **style(2))
        right = max((r["value"] for r in data if _ok(r)), default=None)
        for r in data:
            if _ok(r) and isinstance(r.get("cold_within_10_percent"), float) and \
                    math.isfinite(r.get("cold_over_final_packing_fraction", math.nan)):
                of = r.get("cold_of")
                last = r["value"] == right  # written to its left, inside the axes
                ax.annotate(f"{r['cold_within_10_percent']:.0f}" +
                            (f"/{of:.0f}" if isinstance(of, float) and math.isfinite(of) else ""),
                            (r["value"], r["cold_over_final_packing_fraction"]),
                            textcoords="offset points", xytext=(-7, 5) if last else (7, 5),
                            ha="right" if last else "left", fontsize=7, color="0.3",
                            gid="within-count")
        panels.append((ax, PHI + " cold / final"))
    for ax, lab in panels:
        mark_sweep_points(ax, data)
        ax.set_xlabel(x_label(s))
        ax.set_ylabel(lab)
        if wide_positive([r["value"] for r in data]):
            ax.set_xscale("log")
        legend(ax, title=f"liquid {dodge_text}, to keep the bars apart"
               if ax is axs[0] and dodge_text else None, title_fontsize=6)
    errs = [r.get("final_stderr") for r in data if _ok(r)]
    if errs and all(not isinstance(e, float) or math.isnan(e) for e in errs):
        axs[0].set_title("one initial condition per point: no standard errors", fontsize=8)
    fig.suptitle(sweep_title(s, data, MEASURED["crystallize"]), fontsize=9)
    return save(fig, d, "sweep.png")


def sweep(d):
    """The widest band gap against the swept key: one line per pair of bands the gap lies
    between (a new line, colour and marker where the widest gap moves to other bands: no line
    joins two gaps), and beside it the gap's edges, shaded between them, the same way."""
    s = summary(d)
    if s.get("over") == "pressure.control_delta":  # the control grain's size: its own plot
        return dpdr(d, s, rows(os.path.join(d, "sweep.csv")))
    data = rows(os.path.join(d, "sweep.csv"), failed=True)
    x = [r["value"] for r in data]
    ok = [r for r in data if _ok(r)]
    edges = bool(ok) and all(isinstance(r.get("gap_low"), float) and
                             isinstance(r.get("gap_high"), float) for r in ok)
    fig, axs = plt.subplots(1, 2 if edges else 1, figsize=(9.5 if edges else 5, 3.6),
                            squeeze=False)
    ax = axs[0][0]
    bands = gap_bands(d, data)
    band = lambda r: bands.get(r["value"])  # noqa: E731
    groups = sorted({band(r) for r in ok}, key=lambda k: (k is None, k or 0))
    named = len(groups) > 1 or groups and groups[0] is not None
    labelled = set()
    for run in sweep_segments(data, band):
        k = band(run[0])
        st = style(groups.index(k))
        lab = None
        if named and k not in labelled:
            lab = (f"widest gap, above the {k} lowest modes" if k is not None
                   else "widest gap")
            labelled.add(k)
        xs = [r["value"] for r in run]
        ax.plot(xs, [r["gap_width"] for r in run], "-", ms=4, label=lab, **st)
        # The gap is shaded where the packing keeps the base point's contact network; beyond a
        # slide the networks may flip from point to point, and shading the short runs between
        # flips would draw a patchy band that reads as physics: there only the edges are drawn.
        shaded = edges and _network(run[0]) == 0
        if shaded:
            axs[0][1].fill_between(xs, [r["gap_low"] for r in run], [r["gap_high"] for r in run],
                                   color=st["color"], alpha=0.2, lw=0, label=lab)
        if edges:
            # Each edge's points marked where they are few; 80 marks drew a staircase.
            mark = "_" if len(ok) <= 30 else None
            for key, ls in (("gap_low", "--"), ("gap_high", "-")):
                axs[0][1].plot(xs, [r[key] for r in run], ls=ls, marker=mark, ms=6, lw=1,
                               color=st["color"],
                               label=lab if key == "gap_high" and not shaded else None)
    mark_sweep_points(ax, data, lambda r: r["gap_width"])
    ax.set_ylabel("widest band gap $w$ [" + FREQ + "]")
    if edges:
        # A changed network moves both edges: each is marked (the label once).
        mark_sweep_points(axs[0][1], data, lambda r: r["gap_high"])
        low = [r for r in data if _changed(r)]
        if low:
            axs[0][1].plot([r["value"] for r in low], [r["gap_low"] for r in low], "s", ms=9,
                           mfc="none", mec="red")
        axs[0][1].set_ylabel(r"gap edges $\omega$ [" + FREQ + "]")
        axs[0][1].set_title("lower edge dashed, upper solid"
                            + ("; shaded: the base point's contact network"
                               if any(_changed(r) for r in data) else ""), fontsize=8)
    logx = wide_positive(x)
    for a in axs[0]:
        if logx:
            a.set_xscale("log")
        a.set_xlabel(x_label(s))
        legend(a)
    title = sweep_title(s, data)
    if edges:
        fig.suptitle(title, fontsize=9)
    else:
        ax.set_title(title, fontsize=9)
    return save(fig, d, s.get("png", "sweep.png"))


def vacf(d):
    s = summary(d)
    data = rows(os.path.join(d, "vacf.csv"))
    ks = sorted({r["k0_per_n"] for r in data})
    fig, ax = plt.subplots(figsize=(5.4, 4))
    for i, k in enumerate(ks):
        pts = [r for r in data if r["k0_per_n"] == k]
        w = [r["omega"] for r in pts]
        dd = [r["D"] for r in pts]
        m = max(max(dd), 1e-300)
        ax.plot(w, [i + 0.9 * v / m for v in dd], lw=0.8)
    ax.set_yticks(range(len(ks)))
    ax.set_yticklabels([f"{k:.0e}" for k in ks], fontsize=7)
    ax.set_xlabel(OMEGA)
    ax.set_ylabel(r"kinetic energy per grain $K_0/N$ [" + ENERGY + "]" + "\n" +
                  r"(each curve: $D(\omega)$ / its maximum)")
    # Every run has a title: what is drawn, and where contacts start to change if they do.
    title = s.get("title") or (r"density of states $D(\omega)$ from the velocity "
                               f"autocorrelation, {len(ks)} kinetic energ"
                               + ("y" if len(ks) == 1 else "ies"))
    if s.get("onset_k0_per_n"):
        title += f"; contacts start to change at K0/N = {s['onset_k0_per_n']:.1e}"
    ax.set_title(title, fontsize=9)
    # Each curve is drawn from its level up to 0.9 above it; a finite run's estimate may dip a
    # little below its level (noise around zero), which the dotted baseline shows.
    for i in range(len(ks)):
        ax.axhline(i, ls=":", c="0.7", lw=0.6, zorder=0)
    ax.set_xlim(0, s.get("omega_plot_max", 30))
    return save(fig, d, "vacf.png")


EXACT = "linear response: exact, no error bar"


def exact(s):
    """Whether a gain sweep's numbers are linear response: exact for the linearised model, their
    error 0 by construction (no error is drawn or written beside them)."""
    return s.get("method") == "linear"


def _gain_axes(ax, data, label, i, linear=False, n=1, shift=None):
    """Curve i of n: the earlier a curve is drawn, the larger and hollower its markers, so that
    curves that coincide (FFT_TimeDepend's windows agree to 0.5%) show as rings around the
    later ones rather than one hiding the others; shift(x), where given, moves the curve's
    points (a dodge that keeps error bars at the same values apart). Points whose error is not
    below their value are drawn apart, faded (mark_undetermined)."""
    every = data
    data = [r for r in data if not undetermined(r)]
    ring = {"ms": 4 + 3 * (n - 1 - i), "mfc": "none"} if i < n - 1 else {"ms": 4}
    # No line across an undetermined point: it drew a smooth descent the data do not show.
    runs, run = [], []
    for r in sorted(every, key=lambda r: r["value"]):
        if undetermined(r):
            runs, run = runs + [run] if run else runs, []
        else:
            run.append(r)
    runs += [run] if run else []
    for k, part in enumerate(runs):
        x = [shift(r["value"]) if shift else r["value"] for r in part]
        lab = label if k == 0 else "_" + str(label)
        if linear:
            ax.plot(x, [r["gain"] for r in part], ls="-", label=lab, **ring, **style(i))
        else:
            ax.errorbar(x, [r["gain"] for r in part], yerr=[r["error_estimate"] for r in part],
                        ls="-", capsize=2, label=lab, **ring, **style(i))
    if len(data) < len(every):
        mark_undetermined(ax, [dict(r, value=shift(r["value"])) if shift else r for r in every],
                          lambda r: r["gain"], color=style(i)["color"],
                          alone_label=label if not data and label else None)


def curve_is_linear(d, i, s):
    """Curve i of a gain figure is linear response (its own sweep's summary, else the figure's)."""
    path = os.path.join(d, f"curve{i}", "summary.json")
    if os.path.exists(path):
        with open(path) as f:
            return exact(json.load(f))
    return exact(s)


def refined_location_error(ref):
    """The uncertainty of a refined maximum's location: the one its value's error implies
    (location_error_from_value, where grains could estimate it), else the bracket's
    (location_error, or the distance to the bracket's farther edge)."""
    fv = ref.get("location_error_from_value", {})
    if fv.get("ok") and "dx" in fv:
        return max(fv["dx"], ref.get("location_error", 0.0))
    if "location_error" in ref:
        return ref["location_error"]
    a, b = ref.get("bracket", [ref["location"], ref["location"]])
    return max(ref["location"] - a, b - ref["location"])


def _mark_refined(ax, s, key, xs=None):
    """The refined maximum as a star with its location's uncertainty as a horizontal bar (and
    the value's error where the column has one: MD, not linear response)."""
    ref = s.get("refine", {})
    if ref.get("bracketed") and ref.get("column") == key:
        e = refined_location_error(ref)
        value = f"{ref['value']:.5g}" + (f" $\\pm$ {ref['error']:.2g}" if ref.get("error") else "")
        # Without an error of the value (linear response) the bar is the search's bracket only.
        fv = ref.get("location_error_from_value", {})
        which = " (from the value's error)" if fv.get("ok") and fv.get("dx", 0.0) > \
            ref.get("location_error", 0.0) else (" (bracket)" if fv.get("ok") else
                                                 " (bracket only)")
        # On top of every point (the refinement points crowd it) and below the axis' top: the
        # maximum is the highest point, and the top spine cut the star in half.
        ax.errorbar([ref["location"]], [ref["value"]], xerr=[e], fmt="*", ms=13, c="k",
                    mfc="gold", mec="k", capsize=3, zorder=12, gid="refined-maximum",
                    label=f"max {value} at {ref['location']:.6g} $\\pm$ {e:.2g}{which}")
        # Room above it, whatever scale the axis gets later: an empty point the limits include.
        top = ref["value"] + (ref.get("error") or 0.0)
        if top > 0:
            ax.plot([ref["location"]], [top * 1.15], ls="none", marker="", gid="headroom")
        # A bar wider than the sweep is cut at the axis (the label gives its width) rather than
        # stretching the axis past the data (with the margins the data alone would have).
        if xs and (ref["location"] - e < min(xs) or ref["location"] + e > max(xs)):
            lo, hi = min(xs), max(xs)
            if wide_positive(xs):
                f = (hi / lo) ** 0.05
                ax.set_xlim(lo / f, hi * f)
            elif hi > lo:
                ax.set_xlim(lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo))


# Linear response beside MD: black crosses drawn over the points (a line under them would be
# hidden where the two agree).
LINEAR_CROSSES = {"fmt": "+", "color": "k", "ms": 7, "mew": 1, "zorder": 5}


def gain_sweep(d, figure=None):
    """A gain sweep's G (on, and off with their ratio beside it where the sweep has the off
    state). figure: the summary of the figure whose one curve this is (its title, its PNG in
    its own folder)."""
    s = summary(d)
    if figure is not None:
        s = dict(s, title=figure.get("title", s.get("title")))
        s.pop("label", None)
    data = rows(os.path.join(d, "sweep.csv"), failed=True)
    ok = [r for r in data if _ok(r)]
    off = bool(ok) and "off_gain" in ok[0]
    fig, axs = plt.subplots(1, 2 if off else 1, figsize=(9.5 if off else 5, 3.6), squeeze=False)
    ax = axs[0][0]
    linear = exact(s)
    # What the markers are, not the key's value: "md" alone read as a curve's name.
    label = EXACT if linear else "MD, with its error bound"
    bars = {} if linear else {"capsize": 2}
    def at_pressure(key):
        # Each state's pressure: one value for the whole sweep, or the swept one.
        v = {float(f"{r[key]:.6g}") for r in ok if isinstance(r.get(key), float)}
        return f" (p = {v.pop():.3g} {PRESSURE})" if len(v) == 1 else (" (p swept)" if v else "")
    # A marker per point where they can be told apart; past 200 (a 2000-point scan drew bands
    # of markers that hid its narrow peaks) lines alone, and the reference a dotted line.
    dense = len(ok) > 200
    if dense and bars:
        bars = {"capsize": 0, "elinewidth": 0.6}
    draw_runs(ax, data, lambda r: r["gain"], None if linear else lambda r: r["error_estimate"],
              "-" if dense else "o-", ms=4,
              label=("on" + at_pressure("pressure") + ", " + label) if off else label,
              color="C0", skip=undetermined, **bars)
    if off:
        draw_runs(ax, data, lambda r: r["off_gain"],
                  None if linear else lambda r: r["off_error_estimate"], "-" if dense else "s-",
                  ms=4, label="off" + at_pressure("off_pressure") + ", " + label, color="C1",
                  skip=lambda r: undetermined(r, "off_determined"), **bars)
    reference = {"fmt": ":", "color": "k", "lw": 0.9, "zorder": 5} if dense else LINEAR_CROSSES
    # The linear-response reference only where the sweep has it (a positive number).
    if s.get("method", "md") != "linear" and any(
            isinstance(r.get("gain_linear"), float) and r["gain_linear"] > 0 for r in ok):
        def apart(md, lin, det):
            # Of the determined points only: an undetermined G's digits are not a difference.
            return [abs(r[md] - r[lin]) / r[lin] for r in ok
                    if isinstance(r.get(lin), float) and r[lin] > 0 and isinstance(r.get(md), float)
                    and not undetermined(r, det)]
        on_apart = apart("gain", "gain_linear", "determined")
        off_apart = apart("off_gain", "off_gain_linear", "off_determined") if off else []
        # Crosses on top, not a line under the MD curve: on a log axis the two coincide to
        # within a line's width, and a reference the reader cannot see is no reference. Each
        # state has its own, under one legend entry.
        # Of the determined points only, and said so where some are not.
        some = " where determined" if any(undetermined(r) or undetermined(r, "off_determined")
                                           for r in ok) else ""
        mark = "dotted" if dense else "+"  # how the reference is drawn, as the legend says
        if off_apart:
            differs = (f" ({mark}, both states; MD differs from it by at most "
                       f"{100 * max(on_apart):.2g}% on, {100 * max(off_apart):.2g}% off{some})")
        else:
            differs = (f" ({mark}; MD differs from it by at most {100 * max(on_apart):.2g}%{some})"
                       if on_apart else f" ({mark})")
        draw_runs(ax, data, lambda r: r["gain_linear"], label="linear response" + differs,
                  **reference)
        if off_apart:
            draw_runs(ax, data, lambda r: r["off_gain_linear"], label="_linear response, off",
                      **reference)
    mark_undetermined(ax, data, lambda r: r["gain"], color="C0")
    if off:
        mark_undetermined(ax, data, lambda r: r["off_gain"], "off_determined", "C1")
    # A changed network is marked at the determined points (at an undetermined one its square
    # would stretch the axis as the point itself does not).
    mark_sweep_points(ax, [r for r in data if not undetermined(r)], lambda r: r["gain"])
    mark_refined_points(ax, data, lambda r: r["gain"])
    if off:
        mark_refined_points(ax, data, lambda r: r["off_gain"], "C1")
    _mark_refined(ax, s, "gain", [r["value"] for r in data])
    x = [r["value"] for r in data]
    logx = wide_positive(x)
    if logx:
        ax.set_xscale("log")
    ax.set_xlabel(x_label(s))
    ax.set_ylabel(GAIN)
    log_scale(ax, "y")
    legend(ax)
    title = sweep_title(s, data, MEASURED["gain"] + (" and the on/off ratio" if off else ""))
    if off:
        fig.suptitle(title, fontsize=9)
    else:
        ax.set_title(title, fontsize=9)
    if off:
        ax = axs[0][1]
        draw_runs(ax, data, lambda r: r["gain_ratio"],
                  None if linear else lambda r: r["gain_ratio_error"], "o-", ms=3,
                  label=r"$G_{on} / G_{off}$" + (" (" + EXACT + ")" if linear else ""),
                  skip=lambda r: undetermined(r, "ratio_determined"), **bars)
        mark_undetermined(ax, data, lambda r: r["gain_ratio"], "ratio_determined")
        mark_sweep_points(ax, [r for r in data if not undetermined(r, "ratio_determined")],
                          lambda r: r["gain_ratio"])
        mark_refined_points(ax, data, lambda r: r["gain_ratio"])
        _mark_refined(ax, s, "gain_ratio", [r["value"] for r in data])
        if logx:
            ax.set_xscale("log")
        # The same swept range as the gains' panel, whatever points this one leaves out.
        ax.set_xlim(axs[0][0].get_xlim())
        ax.set_xlabel(x_label(s))
        ax.set_ylabel(r"on/off ratio $G_{on} / G_{off}$")
        log_scale(ax, "y")
        legend(ax)
    if figure is not None:
        return save(fig, os.path.dirname(os.path.abspath(d)), figure.get("png", "gain_sweep.png"))
    return save(fig, d, s.get("png", "gain_sweep.png") if "label" not in s else "gain_sweep.png")


def gain_curves(d):
    s = summary(d)
    # One curve that carries the off state (a scene with gain.p_off): the curve's own two
    # panels, G_on and G_off and their ratio, are the figure.
    first = rows(os.path.join(d, "curve0", "sweep.csv"))
    if s.get("curves") == 1 and first and "off_gain" in first[0]:
        return gain_sweep(os.path.join(d, "curve0"), figure=s)
    # Tall enough for a legend below the axes (it took half of 3.8 inches and squeezed them).
    fig, ax = plt.subplots(figsize=(5.6, 5.2))
    # MD curves over the same values carry error bars at the same x: dodged, so that one
    # curve's bars do not hide another's (the legend's title says by how much).
    n = s["curves"]
    md = [not curve_is_linear(d, i, s) for i in range(n)]
    x = [r["value"] for r in rows(os.path.join(d, "curve0", "sweep.csv"))]
    # Curves that coincide (below 1% apart: the title says so) are drawn as rings on top of
    # each other, not dodged: fanned out, they would read as different.
    far = s.get("largest_relative_difference", {})
    coincide = (n > 1 and isinstance(far.get("relative"), (int, float))
                and far["relative"] < 0.01)
    # Curves whose bars cannot meet (AllPart_Gain's on and off states, 100 times apart) are
    # not dodged either: the shift would only put a point at another A0.
    def bars_meet():
        spans = []
        for i in range(n):
            if not md[i]:
                continue
            spans.append({r["value"]: (r["gain"] - r["error_estimate"], r["gain"] + r["error_estimate"])
                          for r in rows(os.path.join(d, f"curve{i}", "sweep.csv"))
                          if isinstance(r.get("gain"), float) and not undetermined(r)})
        for a in range(len(spans)):
            for b in range(a + 1, len(spans)):
                for v in spans[a].keys() & spans[b].keys():
                    (lo1, hi1), (lo2, hi2) = spans[a][v], spans[b][v]
                    # within a factor 1.5 on the log axis: the bars' caps and markers touch
                    if lo1 <= hi2 * 1.5 and lo2 <= hi1 * 1.5:
                        return True
        return False
    shifts, dodge_text = (dodges(x, n) if sum(md) > 1 and not coincide and bars_meet()
                          else ([None] * n, ""))
    reference = False
    a0_lines = []
    # The MD curves' linear responses: where every curve's is the same at the same values (G
    # of a linearised model does not depend on A0, and AllPart_Gain_CB's two pressures give one
    # G), one set of crosses at the values, not one per dodged curve (which read as doubled).
    def linear_of(i):
        return {r["value"]: r["gain_linear"] for r in rows(os.path.join(d, f"curve{i}",
                                                                        "sweep.csv"))
                if isinstance(r.get("gain_linear"), float) and r["gain_linear"] > 0}
    lins = [linear_of(i) for i in range(n) if md[i]]
    one_reference = len(lins) > 1 and all(
        q.keys() == lins[0].keys() and all(abs(q[v] - lins[0][v]) <= 1e-3 * lins[0][v] for v in q)
        for q in lins[1:])
    for i in range(n):
        data = rows(os.path.join(d, f"curve{i}", "sweep.csv"))
        lab = s["labels"][i] if i < len(s["labels"]) else ""
        _gain_axes(ax, data, lab, i, not md[i], n, shifts[i] if md[i] else None)
        # An MD curve's linear response, as the one-curve plot draws it: black crosses on top,
        # at the curve's own (dodged) values; one legend entry for all.
        lin = [r for r in data if isinstance(r.get("gain_linear"), float) and r["gain_linear"] > 0]
        if md[i] and lin and not (one_reference and reference):
            draw_runs(ax, lin, lambda r: r["gain_linear"],
                      shift=None if one_reference else shifts[i],
                      label="_linear" if reference else
                      "linear response (+), the same for every curve" if one_reference else
                      "linear response of each curve (+)", **LINEAR_CROSSES)
            reference = True
        # Over the drive's amplitude: where linear response opens the first contact (A0*, the
        # same at every point of a curve), so the drop reads against it.
        a0 = {r["a0_break"] for r in data if _ok(r) and isinstance(r.get("a0_break"), float)
              and math.isfinite(r["a0_break"]) and r["a0_break"] > 0}
        if s.get("over") == "drive.amplitude" and len(a0) == 1:
            a0_lines.append(ax.axvline(a0.pop(), ls=":", lw=1, color=style(i)["color"],
                                       gid="a0-break", label="_a0"))
    # One entry, with each curve's value (two lines 3% apart lie on top of each other).
    if a0_lines:
        a0_lines[0].set_label(r"$A_0^*$ of each curve (dotted, its colour): a contact opens"
                              "\n(linear response): " +
                              ", ".join(f"{l.get_xdata()[0]:.3g}" for l in a0_lines))
    if wide_positive(x):
        ax.set_xscale("log")
    ax.set_xlabel(x_label(s))
    ax.set_ylabel(GAIN + ("\n(" + EXACT + ")" if all(curve_is_linear(d, i, s)
                                                      for i in range(s["curves"])) else ""))
    log_scale(ax, "y")
    legend(ax, title=("the k-th curve after the first " + dodge_text + ", to keep the bars apart"
                      if n > 2 else
                      "each curve after the first " + dodge_text + ", to keep the bars apart")
           if dodge_text else None, title_fontsize=6)
    title = sweep_title(s, rows(os.path.join(d, "curve0", "sweep.csv")), MEASURED["gain"])
    # Curves closer than a marker's size lie on top of each other: the title says so, and by
    # how much they differ, so that one visible curve is not read as one run.
    if coincide:
        title += (f"; the {s['curves']} curves coincide: they differ by at most "
                  f"{far['relative']:.2g} (relative)")
    ax.set_title(title, fontsize=9)
    return save(fig, d, s.get("png", "gain_curves.png"))


def ts_errors(s, key):
    """A switching time's error below and above it: the lower and upper errors grains writes,
    or, from a grains before them, the symmetric bound on both sides."""
    both = s.get(f"{key}_error_periods", 0) or 0
    return s.get(f"{key}_error_lower_periods", both), s.get(f"{key}_error_upper_periods", both)


def switch(d):
    s = summary(d)
    data = rows(os.path.join(d, "switch.csv"))
    fig, ax = plt.subplots(figsize=(5.6, 4.6) if s["mode"] == "step" else (5.2, 3.6))
    if s["mode"] == "step":
        t = [r["t_minus_tstar_periods"] for r in data]
        ax.plot(t, [r["F1_on_to_off"] for r in data], "o", ms=2, mfc="none", label="on -> off")
        ax.plot(t, [r["F1_off_to_on"] for r in data], "x", ms=2, label="off -> on")
        if s.get("F1_on") and s.get("F1_off"):
            thr = s.get("threshold") or math.sqrt(s["F1_on"] * s["F1_off"])
            for key, c, lab in (("F1_on", "C2", "on"), ("F1_off", "C4", "off")):
                ax.axhline(s[key], ls="-.", c=c, lw=0.8,
                           label=f"$F_{{1,{lab}}}$ = {s[key]:.3g} ({lab} level,\nthe mean of "
                           "the last quarter before $t^*$)")
            marks = s.get("switching_times_defined") is not False and any(
                (s.get(f"{k}_periods") or -1) > 0 for k in ("t_s1", "t_s2"))
            # No threshold where nothing switches or the levels are not told apart: a line
            # between two levels at the noise floor would read as one.
            if s.get("switches") is not False and s.get("levels_resolved") is not False:
                ax.axhline(thr, ls=":", c="gray",
                           label=r"threshold $\sqrt{F_{1,on} F_{1,off}}$" + f" = {thr:.3g}" +
                           ("\n(the $t_s$ marks drawn just above and below it)" if marks
                            else ""))
            # Each switching time on the threshold, with its error: below t_s (window, hop,
            # threshold) and above it (hop, threshold, band), or +- their sum in older folders.
            # The two bars are drawn just above and below the threshold (a factor 1.25 on the
            # log axis), so that two bars that meet do not read as one.
            for key, mark, lab, at in (("t_s1", "o", "on -> off", 1.25),
                                       ("t_s2", "x", "off -> on", 1 / 1.25)):
                ts = s.get(f"{key}_periods", -1)
                if ts is not None and ts > 0 and s.get("switching_times_defined") is not False:
                    lo, up = ts_errors(s, key)
                    sided = f"{key}_error_lower_periods" in s
                    ax.errorbar([ts], [thr * at], xerr=[[lo], [up]], fmt=mark, c="k", ms=6,
                                capsize=3, gid=f"ts-{key}", label=f"$t_s$ {lab}, " +
                                ("error below / above" if sided else "$\\pm$ error"))
        # A log time axis on either side of t* (linear within one window of it), so that the
        # transient of the first tens of periods after the switch is as wide as the thousands.
        # Before t* only the last ten windows (at least 100 periods) are drawn: the steady level
        # the switch starts from, not the run-up to it; ticks are plain numbers (-100, 1000).
        win = max(float(s.get("window_periods", 10)), 1.0)
        ax.set_xscale("symlog", linthresh=win)
        ax.xaxis.set_major_formatter(ticker.FuncFormatter(lambda v, _: f"{v:g}"))
        # ... and never less than the last quarter before t*, over which each level is the
        # mean: drawn over the last 100 periods alone, a level could lie off every point shown.
        used = (s.get("steady_state") or {}).get("before_periods_used") \
            if isinstance(s.get("steady_state"), dict) else None
        quarter = used / 4 if isinstance(used, (int, float)) and used > 0 else 0.0
        before = max(10 * win, 100.0, quarter)
        if t and min(t) < -before:
            ax.set_xlim(-before, max(t) * 1.2 if max(t) > 0 else None)
            clipped_before = -min(t)
        else:
            clipped_before = None
        ax.set_xlabel(r"time since the switch $\omega_0 (t - t^*) / 2\pi$ [" + PERIODS + "]")

        w, h = s.get("window_periods"), s.get("hop_periods", 0.0)
        floor = w + h if isinstance(w, (int, float)) and isinstance(h, (int, float)) else None

        def unresolved(key):  # grains' t_s*_resolved (its lower end below W + h), as the
            # sweep plot fades it; a folder from before it: the value below W + h
            ts = s.get(f"{key}_periods", -1)
            if isinstance(s.get(f"{key}_resolved"), bool) and ts is not None and ts > 0:
                return not s[f"{key}_resolved"]
            return floor is not None and ts is not None and 0 < ts < floor

        def loose(key):  # the printed line's "^": F1 crossed the threshold again long after
            ts = s.get(f"{key}_periods", -1)
            up = s.get(f"{key}_error_upper_periods")
            return (ts is not None and ts > 0 and isinstance(up, (int, float)) and up > 5 * ts)

        def ts_text(key):
            ts = s.get(f"{key}_periods", -1)
            if s.get("switches") is False:
                return "none"
            if ts is None or ts <= 0:
                return "not crossed"
            mark = ("*" if unresolved(key) else "") + ("^" if loose(key) else "")
            if f"{key}_error_lower_periods" not in s:  # a folder from a grains before them
                return f"{ts:.3g} $\\pm$ {s.get(f'{key}_error_periods', 0):.2g}{mark}"
            lo, up = ts_errors(s, key)
            return f"${ts:.3g}_{{-{lo:.2g}}}^{{+{up:.2g}}}$" + mark

        idle = s.get("switches") is False
        # b = 0: nothing decays; or the two levels are not told apart within their errors.
        undefined = s.get("switching_times_defined") is False
        ax.set_title(f"b = {s['damping']:g}: " + (
            "nothing switches: F1 on <= off, no switching times" if idle else
            "switching times not defined (the on and off levels are not told apart within "
            "their errors)" if undefined and s.get("levels_resolved") is False else
            "switching times not defined (nothing decays: no steady state before $t^*$)"
            if undefined else
            f"$\\omega_0 t_s/2\\pi$ = {ts_text('t_s1')} (on->off), {ts_text('t_s2')} (off->on)"),
            fontsize=9, color="red" if idle or undefined else "black")
        if not idle and not undefined and (unresolved("t_s1") or unresolved("t_s2")):
            # Top right: the extended-run note takes the bottom left, the transient the middle.
            ax.text(0.99, 0.985, f"* not resolved: its lower error reaches below W + h = "
                    f"{floor:g} periods", transform=ax.transAxes, ha="right", va="top", fontsize=6,
                    color="0.3", gid="resolution-note")
        if not idle and not undefined and (loose("t_s1") or loose("t_s2")):
            ax.text(0.99, 0.94, "^ an upper error over 5 times the time: F1 crossed the "
                    "threshold again long after", transform=ax.transAxes, ha="right", va="top",
                    fontsize=6, color="0.3", gid="loose-note")
    else:
        return switch_square(d, s, data)
    # Half the output's amplitude |u1| that `grains gain` reports: said where it is read.
    ax.set_ylabel(r"$|F_1(\omega_0)|$ per window [" + LENGTH + "]\n" +
                  r"(half the amplitude $|u_1|$ that gain reports)", fontsize=9)
    log_scale(ax, "y")
    steady = s.get("steady_state", {}) if isinstance(s.get("steady_state"), dict) else {}
    if steady.get("passed") is False:
        steady_failed_note(ax, steady.get("failed_because", ""))
    if steady.get("extended"):  # it ran longer than asked: said where the run is drawn
        used, asked = steady.get("before_periods_used"), steady.get("before_periods_requested")
        text = "run extended to 10 $m_{max}/b$"
        if isinstance(used, (int, float)) and isinstance(asked, (int, float)) and used > asked:
            text += f": {used:g} periods before the switch, {asked:g} asked"
        ax.text(0.01, 0.01, text, transform=ax.transAxes, ha="left", va="bottom", fontsize=6,
                color="0.3", gid="extended-note")
    if s["mode"] == "step" and clipped_before is not None:
        used = steady.get("before_periods_used")
        run = used if isinstance(used, (int, float)) else clipped_before
        ax.text(0.01, 0.055 if steady.get("extended") else 0.01,
                f"drawn from {-ax.get_xlim()[0]:g} periods before $t^*$, of the {run:.0f} "
                "run before it", transform=ax.transAxes, ha="left", va="bottom", fontsize=6,
                color="0.3", gid="before-note")
    if s["mode"] == "step":  # below the axes: inside, it hides the transient it is about
        legend(ax, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.24), ncol=2)
        fig.suptitle(switch_title(s), fontsize=9)
    return save(fig, d, s.get("png", "switch.png"))


def _geomean(values):
    v = [x for x in values if isinstance(x, float) and x > 0 and math.isfinite(x)]
    return math.exp(sum(math.log(x) for x in v) / len(v)) if v else None


def square_levels(s, data):
    """The square wave's F1 levels: on and off from summary.json where grains gives them, else
    the on level as grains' steady_level takes it (the geometric mean of the windows ending in
    the last quarter of the run before the first switch); the off state is never held to a
    steady state by a square wave, so without F1_off there is no off level and no threshold.
    Returns (on, off, threshold, how the on level was found)."""
    on, off = s.get("F1_on"), s.get("F1_off")
    how = "held before $t^*$"
    if not (isinstance(on, (int, float)) and on > 0):
        steady = s.get("steady_state", {}) if isinstance(s.get("steady_state"), dict) else {}
        half = (s.get("scene", {}).get("switch", {}) or {}).get("half_periods") \
            if isinstance(s.get("scene"), dict) else None
        before = steady.get("before_periods_used")
        start = (-before / half) if isinstance(before, (int, float)) and half else \
            min((r["t_over_dt"] for r in data), default=0.0)
        on = _geomean([r["F1"] for r in data if 0.25 * start < r["t_over_dt"] <= 0.0])
        how = "last quarter before the first switch"
    if not (isinstance(off, (int, float)) and off > 0):
        off = None
    thr = s.get("threshold")
    if not (isinstance(thr, (int, float)) and thr > 0):
        thr = math.sqrt(on * off) if on and off else None
    return on, off, thr, how


def square_wave(data):
    """The pressure's square wave as a line (x, on?) from the windows' on column: the state
    changes at whole multiples of Delta t after t* (the column is the state at each window's
    end), so a change between two windows is drawn at the multiple between them."""
    xs, ys = [], []
    for r in sorted(data, key=lambda r: r["t_over_dt"]):
        t, on = r["t_over_dt"], r["on"] > 0.5
        if ys and on != ys[-1]:
            k = math.ceil(xs[-1] - 1e-9)
            at = float(k) if xs[-1] < k <= t + 1e-9 else t
            xs += [at, at]
            ys += [ys[-1], on]
        xs.append(t)
        ys.append(on)
    return xs, ys


def switch_title(s):
    """A switch plot's title: the figure's own, else what the run was, from
    summary.json (pressures, half period, cycles, damping, drive, windows)."""
    if s.get("title"):
        return s["title"]
    sw = (s.get("scene", {}) or {}).get("switch", {}) if isinstance(s.get("scene"), dict) else {}
    parts = []
    if "p_on" in s and "p_off" in s:
        parts.append(f"p = {s['p_on']:g} $\\leftrightarrow$ {s['p_off']:g} {PRESSURE}")
    if sw.get("half_periods") and s.get("mode") == "square":
        parts.append(f"$\\Delta t$ = {sw['half_periods']:g} periods" +
                     (f", {sw['cycles']} cycles" if sw.get("cycles") else ""))
    if "damping" in s:
        parts.append(f"b = {s['damping']:g}")
    if "omega0" in s:
        parts.append(f"$\\omega_0$ = {s['omega0']:g}")
    if "amplitude" in s:
        parts.append(f"$A_0$ = {s['amplitude']:g}")
    if "window_periods" in s:
        parts.append(f"window W = {s['window_periods']:g}, hop h = {s.get('hop_periods', 0):g} "
                     "periods")
    desc = (s.get("scene", {}) or {}).get("description") if isinstance(s.get("scene"), dict) \
        else None
    head = ("Square-wave switching" if s.get("mode") == "square" else "Step switching at $t^*$") \
        + (f" of the {desc}" if desc else "")
    return head + ": " + ", ".join(parts)


def steady_failed_note(ax, why):
    """A failed steady-state check, in red between the axes' title and its top edge (it hides
    no data), wrapped to the axes' width; the title is lifted above it."""
    fs = 6.5
    width_pt = ax.get_position().width * ax.figure.get_size_inches()[0] * 72
    # The first reason in full, the others counted (all of them are in summary.json and on
    # stderr): four reasons took half the canvas and squeezed the axes to a sliver.
    reasons = [r for r in (why or "").split("; ") if r]
    shown = reasons[0] + (f" (and {len(reasons) - 1} more: summary.json's steady_state)"
                          if len(reasons) > 1 else "") if reasons else ""
    text = textwrap.fill("steady-state check failed" + (f": {shown}" if shown else ""),
                         width=max(30, int(width_pt / (0.52 * fs))))
    ax.text(0.5, 1.01, text, transform=ax.transAxes, ha="center", va="bottom", fontsize=fs,
            color="red", gid="steady-failed")
    ax.set_title(ax.get_title(), fontsize=ax.title.get_fontsize(), color=ax.title.get_color(),
                 pad=6 + 1.25 * fs * (text.count("\n") + 1))
    print(f"plot: switch: the steady-state check failed ({why}): marked in the plot",
          file=sys.stderr)


def switch_square(d, s, data):
    """A square wave of half period Delta t: the whole run on the left (most of it the steady
    state before the first switch), the switching part on the right on its own time axis, the
    pressure's square wave on a second axis with its two levels named, the on level of F1 (and
    the off level and threshold where summary.json gives them), one legend below the axes."""
    fig = plt.figure(figsize=(9.6, 4.8))
    grid = fig.add_gridspec(1, 2, width_ratios=[1, 2.3])
    ax_all = fig.add_subplot(grid[0, 0])
    ax = fig.add_subplot(grid[0, 1])
    t = [r["t_over_dt"] for r in data]
    f1 = [r["F1"] for r in data]
    sw = (s.get("scene", {}) or {}).get("switch", {}) if isinstance(s.get("scene"), dict) else {}
    half = sw.get("half_periods")
    lead = 1.5  # half periods before the first switch shown on the right
    for a, ms in ((ax_all, 1.5), (ax, 2.5)):
        a.plot(t, f1, "o", ms=ms, mfc="none", color="C0", label=r"$|F_1(\omega_0)|$ per window")
        a.axvline(0.0, ls="-", c="0.6", lw=0.8, label="first switch $t^*$")
    on, off, thr, how = square_levels(s, data)
    for a in (ax_all, ax):
        if on:
            a.axhline(on, ls="-.", c="C2", lw=1,
                      label=f"$F_{{1,on}}$ = {on:.3g} (on level, {how})")
        if off:
            a.axhline(off, ls="-.", c="C4", lw=1,
                      label=f"$F_{{1,off}}$ = {off:.3g} (off level, held before $t^*$)")
        if thr:
            a.axhline(thr, ls=":", c="gray", lw=1,
                      label=r"threshold $\sqrt{F_{1,on} F_{1,off}}$" + f" = {thr:.3g}")
    if t:
        ax.set_xlim(-lead, max(t) + 0.2)
        ax_all.axvspan(-lead, max(t) + 0.2, color="C1", alpha=0.12, lw=0,
                       label="the part drawn on the right")
    ax2 = ax.twinx()
    if "p_on" in s and "p_off" in s:
        px, py = square_wave(data)
        ax2.plot(px, [s["p_on"] if v else s["p_off"] for v in py], "--", c="C1",
                 label="pressure $p$ (right axis)")
        ax2.set_yticks([s["p_off"], s["p_on"]])
        ax2.set_yticklabels([f"off: {s['p_off']:g}", f"on: {s['p_on']:g}"])
        pad = 0.08 * (s["p_on"] - s["p_off"])
        ax2.set_ylim(min(s["p_on"], s["p_off"]) - pad, max(s["p_on"], s["p_off"]) + pad)
    ax2.set_ylabel(r"pressure $p$ [$\epsilon/\sigma^2$] (dashed)")
    unit = r"$(t - t^*) / \Delta t$ [half periods of the square wave]"
    ax_all.set_xlabel(r"time " + unit.split(" [")[0] + "\n(the whole run)")
    ax.set_xlabel(r"time " + unit)
    for a in (ax_all, ax):
        a.set_ylabel(r"$|F_1(\omega_0)|$ per window [" + LENGTH + "]")
        log_scale(a, "y")
    ax.set_ylim(ax_all.get_ylim())
    ax_all.set_title("(a) the whole run", fontsize=9)
    ax.set_title("(b) the switching" + (f": $\\Delta t$ = {half:g} drive periods" if half else "") +
                 ("" if thr else "; no off level nor threshold: summary.json has no $F_{1,off}$ "
                  "(a square wave never holds the off state to a steady state)"), fontsize=8)
    w = s.get("window_periods")
    if isinstance(w, (int, float)) and half and w > half:
        ax.text(0.01, 0.02, f"the window W = {w:g} periods is longer than $\\Delta t$: each F1 "
                "mixes both states", transform=ax.transAxes, fontsize=6, color="0.3",
                gid="window-note")
    steady = s.get("steady_state", {}) if isinstance(s.get("steady_state"), dict) else {}
    if steady.get("passed") is False:
        steady_failed_note(ax, steady.get("failed_because", ""))
    # One legend for both panels (and the pressure's axis), below them: none inside the data.
    seen, handles, labels = set(), [], []
    for a in (ax, ax2, ax_all):
        for h, l in zip(*a.get_legend_handles_labels()):
            if l and not l.startswith("_") and l not in seen and _shown(h, a):
                seen.add(l)
                handles.append(h)
                labels.append(l)
    if handles:
        ax.legend(handles, labels, fontsize=7, loc="upper center", bbox_to_anchor=(0.3, -0.2),
                  ncol=2)
    fig.suptitle(switch_title(s), fontsize=9)
    return save(fig, d, s.get("png", "switch.png"))


# The parameters grains convergence varies, by the name summary.json's "axes" gives them: the
# quantity (its symbol) and its unit, and what "converged" means for it (the reference G_linear
# is for an infinite window, a vanishing sampling interval and time step).
CONVERGENCE_AXES = {
    "gain.periods": (r"window $\omega_0 T / 2\pi$", PERIODS),
    "omega0 Delta / 2 pi": (r"sampling interval $\omega_0 \Delta / 2\pi$", PERIODS),
    "gain.sample_every": (r"sampling interval $\omega_0 \Delta / 2\pi$", PERIODS),
    "dynamics.steps_per_period": (r"steps per period $2\pi / \omega_0 \delta t$", ""),
}


def convergence_axis(name, fallback=None):
    """(symbol, unit) of a varied parameter of grains convergence: never the scene key's name; a
    parameter this script does not know is named by the point's axis_label, else by its index."""
    if name in CONVERGENCE_AXES:
        return CONVERGENCE_AXES[name]
    return (fallback or "varied parameter", "")


def _with_unit(symbol, unit):
    return f"{symbol} [{unit}]" if unit else symbol


MEASURED_ERR = r"measured $|G - G_{lin}| / G_{lin}$"
STATED_ERR = r"stated (grains' own estimate) $\delta G / G$"


def convergence(d):
    """grains convergence: the gain's relative error against linear response (measured) beside
    the error grains states for the point (own_error_estimate), against wall time (all three
    parameters) and against each parameter on its own axis, the gain itself above each."""
    s = summary(d)
    data = rows(os.path.join(d, "convergence.csv"))
    names = list(s.get("axes", []))
    points = s.get("points", []) if isinstance(s.get("points"), list) else []
    n = max([len(names)] + [int(r["axis"]) + 1 for r in data])
    fig = plt.figure(figsize=(4.0 + 3.3 * n, 6.0))
    grid = fig.add_gridspec(2, n + 1, width_ratios=[1.25] + [1] * n)
    ax_t = fig.add_subplot(grid[:, 0])
    g_lin = [p["gain_linear"] for p in points
             if isinstance(p.get("gain_linear"), (int, float)) and p["gain_linear"] > 0]
    for a in range(n):
        name = names[a] if a < len(names) else ""
        fallback = next((p.get("axis_label") for p in points if p.get("axis") == name), None)
        sym, unit = convergence_axis(name, fallback)
        st = style(a)
        pts = sorted((r for r in data if int(r["axis"]) == a), key=lambda r: r["value"])
        own = [r.get("own_error_estimate") for r in pts]
        has_own = bool(pts) and all(isinstance(v, float) for v in own)
        meas = [r["rel_error_vs_linear"] for r in pts]
        # Against wall time: every parameter in its colour, measured solid, stated dashed.
        ax_t.plot([r["wall_seconds"] for r in pts], meas, ls="-", label=sym, **st)
        if has_own:
            ax_t.plot([r["wall_seconds"] for r in pts], own, ls="--", color=st["color"],
                      marker=st["marker"], mfc="none", label="_stated " + sym)
        # The gain against the parameter, the stated error as its bar, G_linear dotted.
        ag = fig.add_subplot(grid[0, a + 1])
        ae = fig.add_subplot(grid[1, a + 1])
        x = [r["value"] for r in pts]
        ag.errorbar(x, [r["gain"] for r in pts],
                    yerr=[r["gain"] * v for r, v in zip(pts, own)] if has_own else None,
                    ls="-", ms=4,
                    capsize=2, color=st["color"], marker=st["marker"],
                    label=r"$G$ $\pm$ stated error" if has_own else r"$G$")
        if g_lin:
            ag.axhline(g_lin[0], ls=":", c="k", lw=1, label=r"$G_{lin}$ (linear response)")
        ag.set_ylabel(GAIN)
        ag.set_xlabel(_with_unit(sym, unit))
        ag.set_title(f"({'bcdefgh'[a % 7]}) {sym}", fontsize=9)
        ae.plot(x, meas, ls="-", color=st["color"], marker=st["marker"], label=MEASURED_ERR)
        if has_own:
            ae.plot(x, own, ls="--", color="0.3", label=STATED_ERR)
        ae.set_xlabel(_with_unit(sym, unit))
        ae.set_ylabel("relative error of $G$")
        for ax in (ag, ae):
            if wide_positive(x, decades=5):
                ax.set_xscale("log")
        log_scale(ae, "y")
        legend(ag, fontsize=6, loc="best")
        legend(ae, fontsize=6, loc="best")
    ax_t.set_xlabel("wall time [s]")
    ax_t.set_ylabel("relative error of $G$")
    log_scale(ax_t, "x")
    log_scale(ax_t, "y")
    ax_t.set_title("(a) error against run time", fontsize=9)
    # One legend: the parameters by colour, then what solid and dashed stand for.
    handles, labels = ax_t.get_legend_handles_labels()
    keep = [(h, l) for h, l in zip(handles, labels) if not l.startswith("_") and _shown(h, ax_t)]
    if keep:
        keep += [(Line2D([], [], c="k", ls="-"), MEASURED_ERR),
                 (Line2D([], [], c="k", ls="--", marker="o", mfc="none"), STATED_ERR)]
        leg = ax_t.legend([h for h, _ in keep], [l for _, l in keep], fontsize=6, loc="best")
        leg.set_gid("grains-movable")  # save() moves it below the axes if it covers data
        leg._grains_handles = [h for h, _ in keep]
    fig.suptitle(convergence_title(s), fontsize=9)
    return save(fig, d, s.get("png", "convergence.png"))


def convergence_title(s):
    """The figure's title: its own, else what grains convergence ran, on which scene."""
    if s.get("title"):
        return s["title"]
    sc = s.get("scene", {}) if isinstance(s.get("scene"), dict) else {}
    what = [sc.get("description") or sc.get("name") or ""]
    p = sc.get("pressure", {}).get("target") if isinstance(sc.get("pressure"), dict) else None
    w = sc.get("drive", {}).get("omega") if isinstance(sc.get("drive"), dict) else None
    if isinstance(p, (int, float)):
        what.append(f"p = {p:.3g} {PRESSURE}")
    if isinstance(w, (int, float)):
        what.append(rf"$\omega_0$ = {w:g}")
    tail = ", ".join(x for x in what if x)
    # What each panel holds fixed: the scene's values of the other two parameters.
    b = s.get("base", {}) if isinstance(s.get("base"), dict) else {}
    fixed = []
    if isinstance(b.get("gain.periods"), (int, float)):
        fixed.append(rf"$\omega_0 T/2\pi$ = {b['gain.periods']:g}")
    if isinstance(b.get("omega0 Delta / 2 pi"), (int, float)):
        fixed.append(rf"$\omega_0\Delta/2\pi$ = {b['omega0 Delta / 2 pi']:.2g}")
    if isinstance(b.get("dynamics.steps_per_period"), (int, float)):
        fixed.append(rf"$2\pi/\omega_0\delta t$ = {b['dynamics.steps_per_period']:.4g}")
    held = f"; each panel varies one, the others at {', '.join(fixed)}" if fixed else ""
    return (r"Convergence of the MD gain $G(\omega_0)$ to linear response: measured error "
            "(solid) beside the stated error estimate (dashed)" + (f"; {tail}" if tail else "") +
            held)


def gain_ratio(d):
    """On/off gain ratio G(p_on)/G(p_off) vs (p_on - p_off)/p_on, p_on the largest swept pressure."""
    s = summary(d)
    fig, ax = plt.subplots(figsize=(5.2, 3.8))
    for i in range(s["curves"]):
        data = sorted(rows(os.path.join(d, f"curve{i}", "sweep.csv")), key=lambda r: r["pressure"])
        if not data:
            continue
        on = data[-1]
        x = [ratio(on["pressure"] - r["pressure"], on["pressure"]) for r in data[:-1]]
        y = [ratio(on["gain"], r["gain"]) for r in data[:-1]]
        ax.plot(x, y, ls="-", ms=4, label=s["labels"][i] if i < len(s["labels"]) else "",
                **style(i))
    ax.set_xlabel(r"$(p_{on} - p_{off}) / p_{on}$, $p_{on}$ the largest swept pressure")
    ax.set_ylabel(r"on/off ratio $G_{on} / G_{off}$")
    log_scale(ax, "y")
    legend(ax)
    ax.set_title(sweep_title(s, rows(os.path.join(d, "curve0", "sweep.csv")),
                             r"on/off ratio $G_{on} / G_{off}$"), fontsize=9)
    return save(fig, d, s.get("png", "gain_ratio.png"))


def dodges(values, n, width=0.018):
    """n functions that move a swept value slightly to the right (the k-th series by k times
    width of the axis' span, in decades when the values are all positive, so the same on a log
    axis at every value; the first series stays where it is; the text says the k-th's shift): each series drawn beside the
    others instead of on top of them, never to the left of its value, so a run that starts at
    a value (a new contact network) still starts there. Returns (shifts, what the legend says)."""
    v = sorted({x for x in values if isinstance(x, (int, float)) and math.isfinite(x)})
    if n < 2 or len(v) < 1:
        return [None] * n, ""
    if v[0] > 0:
        span = max(math.log10(v[-1] / v[0]), 0.5)
        f = [10.0 ** (k * width * span) for k in range(n)]
        step = f"{width:.1%} of the axis' width (a factor {f[1]:.3g})"
        return ([None] + [lambda x, q=q: x * q for q in f[1:]],
                f"drawn {step} to the right of its value" if n == 2 else
                f"drawn a factor {f[1]:.3g}$^k$ to the right of its value, k = 1 to {n - 1}")
    span = (v[-1] - v[0]) or abs(v[0]) or 1.0
    step = f"{width:.1%} of the span"
    return ([None] + [lambda x, o=k * width * span: x + o for k in range(1, n)],
            f"drawn {step} to the right of its value" if n == 2 else
            f"drawn k x {step} to the right of its value, k = 1 to {n - 1}")


def _common(s, data, key):
    """A number every point of a sweep has the same value of (summary's points, else sweep.csv's
    column, else summary.json itself), or None."""
    pts = s.get("points") if isinstance(s.get("points"), list) else []
    got = [p.get(key) for p in pts if isinstance(p, dict) and p.get("status", "ok") == "ok"]
    if not got:
        got = [r.get(key) for r in data if _ok(r)]
    if not any(isinstance(v, (int, float)) for v in got):
        got = [s.get(key)]
    got = [v for v in got if isinstance(v, (int, float))]
    return got[0] if got and all(abs(v - got[0]) <= 1e-12 * abs(got[0]) for v in got) else None


def resolution_floor(s, data):
    """The smallest switching time the windows resolve: the window W plus the hop h (every t_s
    carries at least that below it, docs/model.md), per point where they vary. Returns
    [(value, floor)] or [] where the sweep does not say."""
    pts = s.get("points") if isinstance(s.get("points"), list) else []
    out = []
    for p in pts if pts else data:
        w, h = p.get("window_periods"), p.get("hop_periods", 0.0)
        if _ok(p) and isinstance(w, (int, float)) and isinstance(h, (int, float)) and w > 0:
            out.append((p["value"], w + h))
    if not out and isinstance(s.get("window_periods"), (int, float)):
        out = [(r["value"], s["window_periods"] + s.get("hop_periods", 0.0)) for r in data
               if _ok(r)]
    return sorted(out)


def switch_conditions(s, data):
    """What every point of a switch sweep shares, from summary.json: the pressures switched
    between, the drive and the windows (the swept key's own value is on the x axis)."""
    over = s.get("over", "")
    parts = []
    p_on, p_off = _common(s, data, "p_on"), _common(s, data, "p_off")
    if p_on is not None and p_off is not None and over not in ("pressure.target", "gain.p_off"):
        parts.append(f"p = {p_on:g} $\\leftrightarrow$ {p_off:g} {PRESSURE}")
    for key, name, skip in (("omega0", r"$\omega_0$", "drive.omega"),
                            ("amplitude", "$A_0$", "drive.amplitude"),
                            ("damping", "b", "dynamics.damping")):
        v = _common(s, data, key)
        if v is not None and over != skip:
            parts.append(f"{name} = {v:g}")
    w, h = _common(s, data, "window_periods"), _common(s, data, "hop_periods")
    if w is not None:
        parts.append(f"window W = {w:g}" + (f", hop h = {h:g}" if h is not None else "") +
                     " periods")
    return ", ".join(parts)


def no_switch(r):
    """A switch sweep's row where the on state is not above the off state (switches = 0)."""
    return r.get("switches", 1) == 0


def below_floor(r, key, floor_at):
    """A switch sweep row whose time `key` is not resolved: its t_s*_resolved column 0 (the
    time less its lower error below the floor W + h), or, in a sweep from before that rule was
    the column's, the time itself below the floor."""
    t = r.get(f"{key}_periods")
    if not isinstance(t, float) or not t > 0:
        return False
    if isinstance(r.get(f"{key}_resolved"), float) and math.isfinite(r[f"{key}_resolved"]):
        return r[f"{key}_resolved"] == 0
    f = floor_at.get(r["value"])
    return f is not None and t < f


def undefined_times(r):
    """A switch sweep row at b = 0: its times are crossings, not switching times."""
    return r.get("switching_times_defined", 1) == 0


def mark_no_times(ax, drawn, named, ls, colour, label, why):
    """Rows of a switch sweep without switching times: a vertical line at each drawn value (one
    legend entry), and one stderr line naming every such value (`why` formats them)."""
    for i, r in enumerate(drawn):
        ax.axvline(r["value"], ls=ls, c=colour, lw=1.2, label=None if i else label)
    if named:
        at = ", ".join(f"{r['value']:g}" for r in named)
        print(f"plot: switch_sweep: {why.format(at)}: no time drawn", file=sys.stderr)


def switch_sweep(d):
    s = summary(d)
    data = rows(os.path.join(d, "sweep.csv"), failed=True)
    fig, ax = plt.subplots(figsize=(6.0, 4.4))
    has_err = bool(data) and "t_s1_error_periods" in data[0]  # older sweeps have no errors
    # The time axis is logarithmic, and so is the dodge: a value <= 0 (b = 0) is not on it.
    shifts, dodge_text = dodges([r["value"] for r in data if _ok(r) and r["value"] > 0], 2)
    floor = resolution_floor(s, data)
    floor_at = dict(floor)
    for (key, fmt, lab, kw), shift in zip(
            (("t_s1", "o-", "on -> off", {"mfc": "none", "color": "C0", "capsize": 3.5,
                                         "capthick": 1.4}),
             ("t_s2", "s-", "off -> on", {"color": "C1", "capsize": 2, "elinewidth": 0.9})),
            shifts):
        if not has_err:
            kw = {"mfc": kw.get("mfc", None), "color": kw["color"]} if "mfc" in kw else \
                {"color": kw["color"]}
        draw_runs(ax, data, lambda r, k=key: r[f"{k}_periods"],
                  yerr=(lambda r, k=key: ts_errors(r, k)) if has_err else None, fmt=fmt,
                  label=lab, shift=shift,
                  skip=lambda r, k=key: no_switch(r) or undefined_times(r) or
                  below_floor(r, k, floor_at), **kw)
        # A time below the floor is not resolved: drawn faded in the shaded band (the floor's
        # legend entry says what the shade means), joined to nothing.
        low = [r for r in data if _ok(r) and not no_switch(r) and not undefined_times(r) and
               below_floor(r, key, floor_at)]
        # The faded points have an entry of their own, beside the resolved run's (a series
        # with no resolved time had none: over omega0 both series were unnamed).
        if low:
            e = [ts_errors(r, key) for r in low] if has_err else None
            ax.errorbar([shift(r["value"]) if shift else r["value"] for r in low],
                        [r[f"{key}_periods"] for r in low],
                        yerr=no_zero_bars([[lo for lo, _ in e], [up for _, up in e]])
                        if e else None, fmt=fmt[0], alpha=0.4, ls="none",
                        label=f"{lab} (faded: not resolved)", gid=f"unresolved-{key}", **kw)
        # A lower error as large as the time (at most t_s) runs a log axis' bar off its bottom:
        # a caret at the edge says the bar's lower end is 0, not beyond the frame.
        zero = [r for r in data if has_err and _ok(r) and not no_switch(r)
                and not undefined_times(r) and isinstance(r.get(f"{key}_periods"), float)
                and r[f"{key}_periods"] > 0 and ts_errors(r, key)[0] >= r[f"{key}_periods"]]
        if zero:
            ax.plot([shift(r["value"]) if shift else r["value"] for r in zero],
                    [0.0] * len(zero), "v", ms=4.5, color=kw["color"], alpha=0.7, ls="none",
                    transform=ax.get_xaxis_transform(), clip_on=False, gid=f"to-zero-{key}",
                    label="_to zero" if any(l.get_gid() == "to-zero-t_s1" for l in ax.lines)
                    else "bar down to 0 (lower error = $t_s$)")
    mark_sweep_points(ax, data, lambda r: r["t_s1_periods"])
    # A run extended to a steady state (10 m_max / b) is ringed: it ran longer than asked.
    longer = [r for r in data if _ok(r) and r.get("extended", 0) == 1 and not no_switch(r)]
    if longer:
        ax.plot([r["value"] for r in longer], [max(r["t_s1_periods"], 1e-300) for r in longer],
                "o", ms=13, mfc="none", mec="0.3", mew=0.9, ls="none",
                label="run extended to 10 $m_{max}/b$")
        at = ", ".join(f"{r['value']:g}" for r in longer)
        print(f"plot: switch_sweep: runs extended to a steady state at {at}: ringed",
              file=sys.stderr)
    # Where the on state's F1 is not above the off state's nothing switches: its "times" are
    # crossings between two near-equal levels, drawn apart, never joined to the others.
    idle = [r for r in data if _ok(r) and no_switch(r)]
    if idle:  # no time to draw: a grey dotted line at the value says why there is none
        for i, r in enumerate(idle):
            ax.axvline(r["value"], ls=":", c="0.45", lw=1.2,
                       label=None if i else "nothing switches (F1 on <= off): no $t_s$")
        at = ", ".join(f"{r['value']:g}" for r in idle)
        print(f"plot: switch_sweep: nothing switches at {at} (F1 on <= off): drawn apart",
              file=sys.stderr)
    # b = 0: no steady level before the switch, so the crossings are not switching times.
    # (On a log axis, where b = 0 cannot be drawn, the off-axis note below names it.)
    # Levels not told apart within their errors (a drive far from the band): no threshold.
    nodef = [r for r in data if _ok(r) and not no_switch(r) and undefined_times(r)]
    apart = [r for r in nodef if r.get("levels_resolved", 1) == 0]
    nodef = [r for r in nodef if r.get("levels_resolved", 1) != 0]
    on_axis = [r for r in nodef if r["value"] > 0 or not any(
        _ok(q) and q["value"] > 0 for q in data)]
    mark_no_times(ax, on_axis, nodef, "-.", "0.45", "no steady level (b = 0): no $t_s$",
                  "switching times not defined at {} (no damping)")
    mark_no_times(ax, apart, apart, "--", "0.6", "on and off levels not told apart: no $t_s$",
                  "the on and off levels are not told apart at {}")
    # A point whose steady-state check failed (a level still drifting before the switch).
    unsteady = [r for r in data if _ok(r) and r.get("steady_state_passed", 1) == 0 and
                not undefined_times(r)]
    if unsteady:
        named = False
        for key in ("t_s1", "t_s2"):
            pts = [r for r in unsteady if r[f"{key}_periods"] > 0]
            if not pts:
                continue
            ax.plot([r["value"] for r in pts], [r[f"{key}_periods"] for r in pts], "X", ms=10,
                    mfc="none", mec="red", ls="none",
                    label=None if named else "steady-state check failed")
            named = True
        at = ", ".join(f"{r['value']:g}" for r in unsteady)
        print(f"plot: switch_sweep: the steady-state check failed at {at}: marked",
              file=sys.stderr)
    # A loose time (the printed line's "^"): its upper error is over five times it, F1 crossed
    # the threshold again long after, so the point is in effect a lower bound: an arrow up.
    # Each sits just above its own point (the series' dodge and colour): at the unshifted value
    # and 1.6 t_s, one read as another point's.
    named = False
    for (key, colour), shift in zip((("t_s1", "C0"), ("t_s2", "C1")), shifts):
        pts = [r for r in data if _ok(r) and r.get(f"{key}_loose") == 1 and
               isinstance(r.get(f"{key}_periods"), float) and r[f"{key}_periods"] > 0]
        if pts:
            ax.plot([shift(r["value"]) if shift else r["value"] for r in pts],
                    [1.25 * r[f"{key}_periods"] for r in pts], "^", ms=6, mfc="none",
                    mec=colour, mew=1.2, ls="none", gid=f"loose-{key}",
                    label=None if named else "loose: upper error > 5 $t_s$ (a lower bound)")
            named = True
    if floor and len({f for _, f in floor}) == 1:
        ax.axhline(floor[0][1], ls="--", c="0.45", lw=1, gid="resolution-floor",
                   label=f"floor W + h = {floor[0][1]:g} periods (faded: not resolved,\n"
                   "the time's lower error reaches below it)")
    elif floor:
        ax.plot([v for v, _ in floor], [f for _, f in floor], ls="--", c="0.45", lw=1,
                gid="resolution-floor", label="floor W + h (faded: not resolved,\n"
                "the time's lower error reaches below it)")
    ax.set_xlabel(x_label(s))
    ax.set_ylabel(r"switching time $\omega_0 t_s / 2\pi$ [" + PERIODS + "]")
    logx = log_scale(ax, "x")
    # A few swept values are the ticks themselves (b = 0.003 sat at the edge with none near it),
    # where their labels do not run together.
    xs = sorted({r["value"] for r in data if _ok(r) and (r["value"] > 0 or not logx)})
    if 2 <= len(xs) <= 8:
        pos = [math.log10(v) for v in xs] if logx else xs
        span = pos[-1] - pos[0]
        if span > 0 and min(b - a for a, b in zip(pos, pos[1:])) > 0.06 * span:
            ax.xaxis.set_major_locator(ticker.FixedLocator(xs))
            ax.xaxis.grains_fixed_ticks = True
            # Three digits (a log grid's 0.00197435 ran into its neighbours), more only where
            # two values would read the same.
            digits = 3
            while digits < 8 and len({f"{v:.{digits}g}" for v in xs}) < len(xs):
                digits += 1
            ax.xaxis.set_major_formatter(
                ticker.FuncFormatter(lambda v, _, n=digits: f"{v:.{n}g}"))
            ax.xaxis.set_minor_formatter(ticker.NullFormatter())
    if logx:
        # A point at a value a log axis cannot show is named on the axes, not dropped unsaid.
        off_axis = [r for r in data if _ok(r) and r["value"] <= 0]
        if off_axis:
            what = "; ".join(
                f"{r['value']:g}: " + ("no steady level, no $t_s$" if undefined_times(r) else
                                       "$t_s$ " + ", ".join(f"{r[k + '_periods']:.3g}"
                                                            for k in ("t_s1", "t_s2")))
                for r in off_axis)
            ax.text(0.01, 0.01, f"not on the log axis: {s.get('over', 'value')} = {what}",
                    transform=ax.transAxes, ha="left", va="bottom", fontsize=6, color="0.35",
                    gid="off-axis-note")
            plain = "; ".join(f"{r['value']:g}" for r in off_axis)
            print(f"plot: switch_sweep: {s.get('over', 'value')} = {plain} lies off the log "
                  "axis: named in a note on the axes", file=sys.stderr)
    log_scale(ax, "y")
    # Room below the lowest time drawn: a marker at the axis' edge was cut in half.
    times = [r[f"{k}_periods"] for r in data for k in ("t_s1", "t_s2")
             if _ok(r) and not no_switch(r) and not undefined_times(r)
             and isinstance(r.get(f"{k}_periods"), float) and r[f"{k}_periods"] > 0]
    if times and ax.get_ylim()[0] > min(times) / 1.25:
        ax.set_ylim(bottom=min(times) / 1.25)
    if floor:  # shade what lies below the floor, within the limits the data set
        lo, hi = ax.get_ylim()
        if len({f for _, f in floor}) == 1:
            ax.axhspan(lo, floor[0][1], color="0.5", alpha=0.12, lw=0, zorder=0)
        else:
            ax.fill_between([v for v, _ in floor], lo, [f for _, f in floor], color="0.5",
                            alpha=0.12, lw=0, zorder=0, gid="shade")
        ax.set_ylim(lo, hi)
        # The floor's value beside it, at the right edge: the log axis' ticks may skip it.
        if len({f for _, f in floor}) == 1 and lo < floor[0][1] < hi:
            ax.text(1.005, floor[0][1], f"{floor[0][1]:g}", transform=ax.get_yaxis_transform(),
                    ha="left", va="center", fontsize=7, color="0.35", gid="floor-value")
    # Below the axes (inside, it would cover bars), the series first; the dodge said there.
    legend(ax, order=lambda h, l: not isinstance(h, ErrorbarContainer), fontsize=7,
           loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2,
           title=f"off -> on {dodge_text}, to keep the bars apart" if dodge_text else None,
           title_fontsize=6)
    conditions = switch_conditions(s, data)
    if conditions:
        fig.suptitle(sweep_title(s, data), fontsize=9)
        ax.set_title(conditions, fontsize=8)
    else:
        ax.set_title(sweep_title(s, data), fontsize=9)
    return save(fig, d, s.get("png", "switch_sweep.png"))


def gain_ratio_pon(d):
    """Left: G vs p of every curve. Right: G(p_on)/G(p_off) vs (p_on - p_off)/p_on of the first
    curve for each p_on in the summary (paper Fig. AllPart_GainvsP c)."""
    s = summary(d)
    fig, axs = plt.subplots(1, 2, figsize=(9, 3.6))
    for i in range(s["curves"]):
        data = rows(os.path.join(d, f"curve{i}", "sweep.csv"))
        _gain_axes(axs[0], data, s["labels"][i] if i < len(s["labels"]) else "", i,
                   curve_is_linear(d, i, s))
    axs[0].set_xlabel(x_label(s))
    axs[0].set_ylabel(GAIN + ("\n(" + EXACT + ")" if all(curve_is_linear(d, i, s)
                                                          for i in range(s["curves"])) else ""))
    log_scale(axs[0], "x")
    log_scale(axs[0], "y")
    legend(axs[0], fontsize=7)
    data = sorted(rows(os.path.join(d, "curve0", "sweep.csv")), key=lambda r: r["pressure"])
    for k, pon in enumerate(s.get("p_on", []) if data else []):
        on = min(data, key=lambda r: abs(r["pressure"] - pon))
        pts = [r for r in data if r["pressure"] < on["pressure"]]
        axs[1].plot([ratio(on["pressure"] - r["pressure"], on["pressure"]) for r in pts],
                    [ratio(on["gain"], r["gain"]) for r in pts], ls="-", ms=3,
                    label=f"$p_{{on}}$ = {on['pressure']:.3g}", **style(k))
    axs[1].set_xlabel(r"$(p_{on} - p_{off}) / p_{on}$")
    log_scale(axs[1], "y")
    axs[1].set_ylabel(r"on/off ratio $G_{on} / G_{off}$" + (f" ({s['labels'][0]})" if s["labels"] else ""))
    legend(axs[1], fontsize=7)
    fig.suptitle(sweep_title(s, data, MEASURED["gain"] + " and the on/off ratio"), fontsize=9)
    return save(fig, d, s.get("png", "gain_ratio_pon.png"))


def band_knobs(d):
    s = summary(d)
    data = rows(os.path.join(d, "band_knobs.csv"))
    fig, ax = plt.subplots(figsize=(5.2, 3.8))
    for i, ratio in enumerate(sorted({r["ratio"] for r in data}, reverse=True)):
        pts = [r for r in data if r["ratio"] == ratio]
        ax.errorbar([r["n_kk_over_n"] for r in pts], [r["mean_w"] for r in pts],
                    yerr=no_zero_bars([r["std_w"] for r in pts]), ls="-", ms=4, lw=0.8,
                    capsize=2, label=f"$m_L/m_S$ = {ratio:g}", **style(i))
    ax.set_xlabel(r"knobbed-knobbed Voronoi neighbours per grain $N_{kk}/N$")
    ax.set_ylabel(r"mean widest gap $\langle w \rangle$ [" + FREQ + "] ($\\pm$ s.d.)")
    legend(ax)
    ax.set_title(s.get("title", ""), fontsize=8)
    return save(fig, d, s.get("png", "band_knobs.png"))


# Drawings of packings: grains, knobs and contacts from the files the binary wrote.
DARK, LIGHT, EDGE = "#1f4e9c", "#9cc7ee", "#0b2447"


def read_configuration(path):
    """A configuration grains wrote (extended XYZ, its first frame): box, periodicity and grains
    (cores only)."""
    with open(path) as f:
        lines = f.read().splitlines()
    n = int(lines[0])
    lat = re.search(r'Lattice="([^"]*)"', lines[1]).group(1).split()
    pbc = re.search(r'pbc="([^"]*)"', lines[1]).group(1).split()
    grains = []
    for line in lines[2:2 + n]:
        f = line.split()
        if f[0] == "knob":  # a knob's own row, for viewers: the grain's pose places it
            continue
        grains.append({"species": f[0], "x": float(f[1]), "y": float(f[2]), "d": float(f[4]),
                       "mass": float(f[6]), "theta": float(f[7]), "knobs": int(f[8])})
    return {"Lx": float(lat[0]), "Ly": float(lat[4]), "px": pbc[0] == "T", "py": pbc[1] == "T",
            "grains": grains}


def _images(x, r, L, periodic):
    """x and its periodic images that reach into [0, L)."""
    if not periodic or L is None:
        return [x]
    return [x + k * L for k in (-1, 0, 1) if x + k * L + r > 0 and x + k * L - r < L]


def draw_grains(ax, conf, knobs=(), shade="mass", contacts=(), broken=(), labels=None,
                outline=None):
    """Draws a configuration: filled cores (dark heavy / light light, or light knobbed / dark
    plain with shade="knobbed"), knob sites (x, y, diameter, grain) given by the caller, contact
    lines (i, j; j = -1 bottom wall, -2 top wall) in white, broken contacts dashed red, labels
    {grain: text}, and with outline = linestyle only the outlines. Periodic images are drawn
    where a grain crosses a periodic edge."""
    Lx, Ly, g = conf["Lx"], conf["Ly"], conf["grains"]

    def colour(gr):
        light = gr["knobs"] > 0 if shade == "knobbed" else gr["species"] != "L"
        return LIGHT if light else DARK

    def disk(x, y, dd, gr, z):
        for xi in _images(x, dd / 2, Lx, conf["px"]):
            for yi in _images(y, dd / 2, Ly, conf["py"]):
                if outline:
                    ax.add_patch(plt.Circle((xi, yi), dd / 2, fill=False, ec="k", lw=0.7, ls=outline,
                                            zorder=z + 3))
                else:
                    ax.add_patch(plt.Circle((xi, yi), dd / 2, fc=colour(gr), ec=EDGE, lw=0.5, zorder=z))

    for (x, y, dd, i) in knobs:
        disk(x, y, dd, g[int(i)], 1)
    for gr in g:
        disk(gr["x"], gr["y"], gr["d"], gr, 2)

    def segment(i, j, **kw):
        a = g[i]
        if j < 0:
            ax.plot([a["x"], a["x"]], [a["y"], 0.0 if j == -1 else Ly], **kw)
            return
        b = g[j]
        dx = b["x"] - a["x"]
        dy = b["y"] - a["y"]
        if conf["px"]:
            dx -= Lx * round(dx / Lx)
        if conf["py"]:
            dy -= Ly * round(dy / Ly)
        ax.plot([a["x"], a["x"] + dx], [a["y"], a["y"] + dy], **kw)  # from i, and from j when
        ax.plot([b["x"] - dx, b["x"]], [b["y"] - dy, b["y"]], **kw)  # the pair crosses an edge

    for (i, j) in contacts:
        segment(int(i), int(j), c="w", lw=1.2, zorder=4, solid_capstyle="round")
    for (i, j) in broken:
        segment(int(i), int(j), c="#d62728", lw=1.4, ls=(0, (2, 1.5)), zorder=5)
    for i, text in (labels or {}).items():  # dark on a white halo: readable on either shade
        ax.text(g[i]["x"], g[i]["y"], text, ha="center", va="center", fontsize=11,
                fontweight="bold", color=PORT_TEXT, zorder=6, path_effects=HALO, gid="port")
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    if Lx is None:  # a lone grain: no box
        return
    if not conf["py"]:
        for y in (0.0, Ly):
            ax.axhline(y, c="k", lw=2)
    ax.set_xlim(0, Lx)
    ax.set_ylim(-0.05 * Ly if not conf["py"] else 0, Ly * (1.05 if not conf["py"] else 1))


PORT_TEXT = "#111111"
PORT_NAMES = {"1": "output", "2": "control", "3": "input"}


def _halo(width=2.6, colour="white"):
    from matplotlib import patheffects
    return [patheffects.withStroke(linewidth=width, foreground=colour)]


HALO = _halo()


def drawing_legend(ax, shade="mass", ports=(), contacts=False, broken=False, anchor=(0.5, 0.0),
                   ncol=3, fills=None, loc="upper center"):
    """A small legend below a drawing: what the dark and the light grains are (heavy / light,
    or knobbed / plain), the ports' numbers, the contacts' lines. fills overrides the colours
    {"dark": ..., "light": ...} (a drawing of its own palette)."""
    from matplotlib.patches import Patch
    dark = (fills or {}).get("dark", DARK)
    light = (fills or {}).get("light", LIGHT)
    if shade == "knobbed":
        entries = [(Patch(fc=light, ec="k", lw=0.5), "knobbed grain (core and knobs)"),
                   (Patch(fc=dark, ec="k", lw=0.5), "plain grain (no knobs)")]
    else:
        entries = [(Patch(fc=dark, ec=EDGE, lw=0.5), "heavy grain ($m_L$)"),
                   (Patch(fc=light, ec=EDGE, lw=0.5), "light grain ($m_S$)")]
    for k in ports:
        entries.append((Line2D([], [], ls="none", marker=f"${k}$", ms=7, color=PORT_TEXT,
                               path_effects=_halo(1.5)), f"port {k}: {PORT_NAMES.get(k, k)}"))
    if contacts:
        entries.append((Line2D([], [], c="w", lw=1.4, path_effects=_halo(3.0, "0.35")),
                        contacts if isinstance(contacts, str) else "contact"))
    if broken:
        entries.append((Line2D([], [], c="#d62728", lw=1.4, ls=(0, (2, 1.5))),
                        "broken contact"))
    # The axes' own legend (a drawing has no other): tight_layout makes room for it.
    leg = ax.legend([h for h, _ in entries], [l for _, l in entries], fontsize=7, ncol=ncol,
                    loc=loc, bbox_to_anchor=anchor, framealpha=1.0, facecolor="0.93")
    leg.set_gid("drawing-legend")
    return leg


def save_drawing(fig, d, s):
    return save(fig, d, s.get("png", "drawing.png"))


def knobs(d):
    s = summary(d)
    sites = rows(os.path.join(d, "knob_sites.csv"))
    fig, axs = plt.subplots(1, 3, figsize=(7, 2.6))
    for ax, gr, tag in zip(axs, s["grains"], "abc"):
        n = gr["n_knobs"]
        pts = [r for r in sites if int(r["n_knobs"]) == n]
        core = pts[0]
        conf = {"Lx": None, "Ly": None, "px": False, "py": False,
                "grains": [{"species": "S", "x": core["x"], "y": core["y"], "d": core["diameter"],
                            "knobs": n}]}
        draw_grains(ax, conf, knobs=[(r["x"], r["y"], r["diameter"], 0) for r in pts[1:]],
                    shade="knobbed")
        # The axes fit the largest grain drawn (the sites' reach), the same for every panel.
        lim = 1.15 * max(math.hypot(r["x"] - c["x"], r["y"] - c["y"]) + 0.5 * r["diameter"]
                         for r in sites for c in sites if r["n_knobs"] == c["n_knobs"] and c["site"] == 0)
        ax.set_xlim(core["x"] - lim, core["x"] + lim)
        ax.set_ylim(core["y"] - lim, core["y"] + lim)
        ax.set_axis_off()
        ax.set_title(f"({tag}) n = {n}", fontsize=9)
    drawing_legend(axs[len(axs) // 2], shade="knobbed", anchor=(0.5, -0.02), ncol=1)
    fig.suptitle(rf"$\sigma_k = (2\sqrt{{3}}/3 - 1)\sigma$ = {s['knob_diameter_over_sigma']:.4f} $\sigma$",
                 fontsize=9)
    return save_drawing(fig, d, s)


def packings(d):
    s = summary(d)
    ps = s["packings"]
    cols = 2 if len(ps) > 1 else 1
    nrow = max((len(ps) + cols - 1) // cols, 1)
    fig, axs = plt.subplots(nrow, cols, figsize=(4.2 * cols, 3.9 * nrow), squeeze=False)
    for k, p in enumerate(ps):
        ax = axs[k // cols][k % cols]
        draw_grains(ax, read_configuration(os.path.join(d, p["file"])))
        ax.set_title(f"{p['label']}: N_L = {p['n_heavy']}, N_S = {p['n_light']}", fontsize=9)
    for k in range(len(ps), nrow * cols):
        axs[k // cols][k % cols].set_axis_off()
    if ps:
        last = axs[(len(ps) - 1) // cols][0]  # under the last row's first drawing
        drawing_legend(last, anchor=(0.5, -0.02), ncol=2)
    fig.suptitle(s.get("title", ""), fontsize=9)
    return save_drawing(fig, d, s)


def contact_list(path):
    return [(r["i"], r["j"]) for r in rows(path)]


def three_port(d):
    s = summary(d)
    ports = s["ports"]
    labels = {ports["output"]: "1", ports["control"]: "2", ports["input"]: "3"}
    fig = plt.figure(figsize=(8.4, 6.2))
    grid = fig.add_gridspec(2, 2, height_ratios=[2.2, 1])
    axs = [fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[0, 1]), fig.add_subplot(grid[1, :])]
    a0 = s["a"][0]
    conf = read_configuration(os.path.join(d, a0["file"]))
    draw_grains(axs[0], conf, contacts=contact_list(os.path.join(d, a0["contacts_file"])),
                labels=labels)
    styles = ["-", "--", ":", "-."]
    for k, a in enumerate(s["a"]):
        draw_grains(axs[0], read_configuration(os.path.join(d, a["file"])), outline=styles[k % 4])
    axs[0].set_title("(a) " + ", ".join(f"{a['label']} ({styles[k % 4]}): {a['n_contacts']} contacts"
                                         for k, a in enumerate(s["a"])), fontsize=8)
    b = s["b"]
    snap = read_configuration(os.path.join(d, b["snapshot_file"]))
    draw_grains(axs[1], snap, contacts=contact_list(os.path.join(d, "snapshot_contacts.csv")),
                broken=contact_list(os.path.join(d, "broken.csv")), labels=labels)
    axs[1].set_title(f"(b) p = {b['pressure']:.2g} {PRESSURE}, $A_0$ = {b['amplitude']:g}, $\\omega_0$ = {b['omega']:g}: "
                     f"{b['max_broken']} of {b['n_contacts_undriven']} contacts broken (red)\n"
                     f"at t = {b['max_broken_at_periods']:.0f} periods (paper: four)", fontsize=8)
    line = rows(os.path.join(d, "broken_timeline.csv"))
    axs[2].plot([r["period"] for r in line], [r["max_broken"] for r in line], lw=0.8,
                label="most broken at once in the period")
    axs[2].axhline(s["b"]["paper_lost_contacts"], ls="--", c="gray", lw=1, label="paper: four")
    axs[2].set_xlabel(r"drive periods $\omega_0 t / 2\pi$")
    axs[2].set_ylabel("contacts broken")
    legend(axs[2], fontsize=7)
    # The drawings' legends under them, each no wider than its drawing.
    drawing_legend(axs[0], ports=("1", "2", "3"), contacts=True, anchor=(0.5, -0.02), ncol=3)
    drawing_legend(axs[1], contacts=True, broken=True, anchor=(0.5, -0.02), ncol=2)
    fig.suptitle(s.get("title", ""), fontsize=9)
    return save_drawing(fig, d, s)




TEMPERATURE = r"temperature $T$ [" + ENERGY + r"] ($k_B = 1$)"
NKK = r"knobbed-knobbed Voronoi neighbours $N_{kk}/N$"
PHI = r"packing fraction $\phi$ (cores)"


def random_band(ax, value, colour="0.5", label=None):
    """The random-placement N_kk/N ({"mean", "stderr"} over initial conditions) as a line in a
    band of one standard error."""
    if not isinstance(value, dict) or "mean" not in value:
        return
    m, e = value["mean"], value.get("stderr") or 0.0  # null: one initial condition, no band
    ax.axhline(m, ls=":", lw=1, color=colour, label=label)
    if e > 0:
        ax.axhspan(m - e, m + e, color=colour, alpha=0.15, lw=0)


SPARSE = "faded: a bin holding fewer than half the initial conditions"


def draw_bins(ax, t, y, e, ics, full, ls, st, label):
    """A curve of binned means with their standard errors: the bins holding at least `full`
    initial conditions as the curve (labelled), the others (the T extremes, which few runs
    reach) faded, open and unlabelled, joined to it by a faded line: not to be read as a
    feature. Returns whether a bin was faded."""
    pts = sorted(zip(t, y, e, ics))
    ax.plot([p[0] for p in pts], [p[1] for p in pts], ls=ls, color=st["color"], alpha=0.3,
            lw=1, label="_joins")
    dense = [p for p in pts if p[3] >= full]
    sparse = [p for p in pts if p[3] < full]
    if dense:
        ax.errorbar([p[0] for p in dense], [p[1] for p in dense], yerr=no_zero_bars([p[2] for p in dense]),
                    ls=ls, ms=4, capsize=2, mfc="none", label=label, **st)
    if sparse:
        ax.errorbar([p[0] for p in sparse], [p[1] for p in sparse],
                    yerr=no_zero_bars([p[2] for p in sparse]), ls="none", ms=4, capsize=2, mfc="none",
                    alpha=0.3, label="_sparse", **st)
    return bool(sparse)


def sparse_handle():
    return Line2D([], [], ls="none", marker="o", mfc="none", color="0.3", alpha=0.3)


def legend_below(ax, handles, labels, ncol=2, **kw):
    """A legend under the axes (none when empty): outside the data, whatever the data."""
    if ax.get_legend() is not None:
        ax.get_legend().remove()
    if handles:
        ax.legend(handles, labels, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.17),
                  ncol=ncol, **kw)


def nkkvst(d):
    """N_kk/N and phi against T, one hue per knob count n (umbrella sampling dark and solid,
    cooling light and dashed; a marker of its own per curve), beside each curve's
    random-placement value (dotted, in its colour); bins that fewer than half a curve's
    initial conditions reach are faded."""
    s = summary(d)
    data = rows(os.path.join(d, "nkkvst.csv"))
    has_phi = bool(data) and "phi" in data[0]
    fig, axs = plt.subplots(1, 2 if has_phi else 1, figsize=(10 if has_phi else 5.2, 4.6),
                            squeeze=False)
    ax, axp = axs[0][0], (axs[0][1] if has_phi else None)
    faded, randoms, random_errors, full_of = False, [], [], []
    groups = []  # the knob counts in the order the curves give them
    for c in s["curves"]:
        if c.get("knobs_per_grain") not in groups:
            groups.append(c.get("knobs_per_grain"))
    for i, c in enumerate(s["curves"]):
        # Bins reached by fewer than 3 initial conditions have no meaningful error bar.
        pts = sorted((r for r in data if int(r["curve"]) == i and r["ics"] >= 3),
                     key=lambda r: r["temperature"])
        n_ics = c.get("initial_conditions")
        if not isinstance(n_ics, (int, float)) or n_ics <= 0:
            n_ics = max((r["ics"] for r in data if int(r["curve"]) == i), default=0)
        full = n_ics / 2.0
        full_of.append(int(n_ics))
        umbrella = c["method"].startswith("umbrella")
        ls = "-" if umbrella else "--"
        st = paired_style(groups.index(c.get("knobs_per_grain")), not umbrella)
        t = [r["temperature"] for r in pts]
        ics = [r["ics"] for r in pts]
        faded |= draw_bins(ax, t, [r["nkk_over_n"] for r in pts], [r["stderr"] for r in pts],
                           ics, full, ls, st, c["label"])
        rp = c.get("random_placement_final_nkk_over_n")
        if isinstance(rp, dict) and "mean" in rp:
            random_band(ax, rp, st["color"], label="_random " + c["label"])
            randoms.append(rp["mean"])
            # None: one initial condition, one graph, no error (not "the same on every graph").
            random_errors.append(None if rp.get("stderr") is None else
                                 rp["stderr"] > 1e-9 * abs(rp["mean"]))
        if has_phi:
            draw_bins(axp, t, [r["phi"] for r in pts], [r["phi_stderr"] for r in pts], ics, full,
                      ls, st, c["label"])
    # Every bin needs 3 initial conditions for its error bar: with fewer there is nothing to
    # draw, and the axes say why rather than stand empty.
    if data and not any(r["ics"] >= 3 for r in data):
        most = int(max(r["ics"] for r in data))
        why = (f"no temperature bin is reached by 3 initial conditions (at most {most} here):\n"
               "a bin's mean needs 3 for its error; run with "
               "--set crystallize.initial_conditions=3 or more")
        for a in axs[0]:
            a.text(0.5, 0.5, why, transform=a.transAxes, ha="center", va="center", fontsize=7,
                   color="red", gid="too-few-ics")
        print(f"plot: nkkvst: {why.replace(chr(10), ' ')}", file=sys.stderr)
    for a in axs[0]:
        a.set_xlabel(TEMPERATURE)
        log_scale(a, "x")
    ax.set_ylabel(NKK)
    # The random-placement lines: one entry, per curve in the curve's colour.
    handles, labels = [], []
    if randoms:
        lo, hi = min(randoms), max(randoms)
        span = f"{lo:.3f}" if f"{lo:.3f}" == f"{hi:.3f}" else f"{lo:.3f} to {hi:.3f}"
        handles.append(Line2D([], [], ls=":", lw=1, color="0.3"))
        # A band only where the value varies between graphs (a periodic graph: 3N edges always).
        judged = [e for e in random_errors if e is not None]
        bands = ((", one graph: no error" if len(random_errors) == 1 else
                  ", no error where a curve has one graph") if len(judged) < len(random_errors)
                 and not any(judged) else
                 ", $\\pm$ s.e." if all(random_errors) else
                 ", the same on every graph" if not any(random_errors) else
                 ", $\\pm$ s.e. where it varies between graphs")
        labels.append(("random placement on the final graphs: " + span + "\n(" +
                       ("per curve, dotted in the curve's colour" if len(randoms) > 1 else
                        "dotted") + bands + ")"))
    if faded:
        n = sorted(set(full_of))
        handles.append(sparse_handle())
        labels.append(SPARSE.replace(" the ", "\nthe ", 1) +
                      f" (under {' or '.join(f'{k / 2:g} of {k}' for k in n)})")
    # The curves' own entries: in the phi panel's legend when there is one, else here.
    curves = [(h, l) for h, l in zip(*ax.get_legend_handles_labels()) if not l.startswith("_")]
    if not has_phi:
        handles = [h for h, _ in curves] + handles
        labels = [l for _, l in curves] + labels
    legend_below(ax, handles, labels, ncol=1)
    # Umbrella sampling less cooling from the same initial conditions (paired error).
    pairs = s.get("paired") or []
    if pairs:
        def signed(v):  # a difference that rounds to zero reads 0.000, not -0.000
            t = "%+.3f" % v
            return "0.000" if t in ("+0.000", "-0.000") else t
        ax.set_title("final, umbrella $-$ cooling (paired): " + "; ".join(
            "n = %d: %s%s" % (p["knobs_per_grain"], signed(p["umbrella_minus_cooling"]["mean"]),
                              "" if p["umbrella_minus_cooling"]["stderr"] is None  # one pair
                              else " $\\pm$ %.3f" % p["umbrella_minus_cooling"]["stderr"])
            for p in pairs),
            fontsize=7)
    if has_phi:
        axp.set_ylabel(PHI)
        hp = [(h, l) for h, l in zip(*axp.get_legend_handles_labels()) if not l.startswith("_")
              and _shown(h, axp)]
        # One column per n: a column holds its cooling and umbrella entries.
        legend_below(axp, [h for h, _ in hp], [l for _, l in hp], ncol=min(3, len(groups)))
    fig.suptitle(s.get("title", ""), fontsize=8)
    return save(fig, d, s.get("png", "nkkvst.png"))


def _binned(rows_, value, per_decade=4):
    """Mean and standard error over initial conditions of each IC's mean of value(r) in bins of
    log10 T (the display of grains crystallize; NkkvsT's bins are grains')."""
    bins = {}
    for r in rows_:
        t = r["temperature"]
        if not (isinstance(t, float) and t > 0):
            continue
        b = math.floor(math.log10(t) * per_decade)
        cell = bins.setdefault(b, {}).setdefault(int(r["ic"]), [0.0, 0, 0.0])
        cell[0] += value(r)
        cell[1] += 1
        cell[2] += t
    out = []
    for b in sorted(bins):
        v = [c[0] / c[1] for c in bins[b].values()]
        t = sum(c[2] for c in bins[b].values()) / sum(c[1] for c in bins[b].values())
        m = sum(v) / len(v)
        se = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1) / len(v)) if len(v) > 1 else 0.0
        out.append((t, m, se, len(v)))
    return out


def crystallize(d):
    """grains crystallize: N_kk/N and the packing fraction against T (binned in log T over the
    initial conditions; bins that fewer than half of them reach faded), the random-placement
    N_kk/N on the final graphs as a band; legends below the panels."""
    s = summary(d)
    nkk = rows(os.path.join(d, "crystallize.csv"))
    ens = rows(os.path.join(d, "crystallize_ensemble.csv"))
    # The two tables hold the same samples, row for row (ic, time).
    both = [dict(a, phi=b["packing_fraction"]) for a, b in zip(nkk, ens)]
    fig, axs = plt.subplots(1, 2, figsize=(10, 4.6))
    ics = len(s.get("initial_conditions", []))
    want = min(3, ics)
    faded = False
    for ax, key, lab in ((axs[0], "nkk_over_n", NKK), (axs[1], "phi", PHI)):
        pts = [p for p in _binned(both, lambda r, k=key: r[k]) if p[3] >= want]
        # Runs end at different temperatures: the coldest bins hold fewer of them.
        lo, hi = min((p[3] for p in pts), default=0), max((p[3] for p in pts), default=0)
        n = f"{hi}" if lo == hi else f"{lo} to {hi}"
        faded |= draw_bins(ax, [p[0] for p in pts], [p[1] for p in pts], [p[2] for p in pts],
                           [p[3] for p in pts], ics / 2.0, "-", style(0),
                           "one initial condition: no error bars" if ics == 1 else
                           f"mean over the initial conditions in each bin ({n} of {ics}; "
                           f"$\\pm$ s.e.)")
        ax.set_xlabel(TEMPERATURE)
        ax.set_ylabel(lab)
        log_scale(ax, "x")
    rp = s.get("random_placement_final_nkk_over_n")
    if isinstance(rp, dict):
        e = rp.get("stderr")
        # Every periodic Voronoi graph of N points has 3N edges: the value is then one number.
        err = (" (one graph: no error)" if e is None else
               f" $\\pm$ {e:.2g}" if e > 1e-9 * abs(rp["mean"]) else " (the same on every graph)")
        random_band(axs[0], rp, "C1", label=f"random placement on the final graphs: "
                                            f"{rp['mean']:.3f}{err}")
    for ax in axs:
        keep = [(h, l) for h, l in zip(*ax.get_legend_handles_labels())
                if not l.startswith("_") and _shown(h, ax)]
        if faded:
            keep.append((sparse_handle(), SPARSE + f" (under {ics / 2:g} of {ics})"))
        legend_below(ax, [h for h, _ in keep], [l for _, l in keep], ncol=1)
    p = s.get("pressure")
    at = f" at p = {p:g} $\\epsilon/\\sigma^2$" if isinstance(p, (int, float)) and (
        "pressure" in str(s.get("ensemble", "")) or p > 0) else ""
    fig.suptitle(f"{s.get('method', '')}, {s.get('ensemble', '')}{at}: {s.get('n_knobbed')} of "
                 f"{s.get('n_grains')} grains with {s.get('knobs_per_grain')} knobs, "
                 f"{ics} initial condition{'' if ics == 1 else 's'}", fontsize=9)
    return save(fig, d, "crystallize.png")


def cold_range(s):
    """The highest temperature a crystallisation counts as cold, and where that comes from:
    its stop temperature where summary.json gives it (or its scene), else the warmest end state
    of the initial conditions that stopped on temperature. (None, "") when neither is there."""
    sc = s.get("scene", {}) if isinstance(s.get("scene"), dict) else {}
    for v, how in ((s.get("stop_temperature"), "the stop temperature"),
                   ((sc.get("crystallize") or {}).get("stop_temperature"),
                    "crystallize.stop_temperature")):
        if isinstance(v, (int, float)) and v > 0:
            return float(v), how
    ends = [ic.get("final_temperature") for ic in s.get("initial_conditions", [])
            if isinstance(ic, dict) and "temperature" in str(ic.get("stopped_by", ""))]
    ends = [t for t in ends if isinstance(t, (int, float)) and t > 0]
    if ends:
        return max(ends), "the warmest end of the cooled initial conditions"
    return None, ""


def knobs_config(d):
    """Snapshots: light knobbed grains with their knobs, dark plain grains, kk contacts white."""
    s = summary(d)
    with open(os.path.join(d, "snapshots.json")) as f:
        snaps = json.load(f)
    from matplotlib.patches import Circle, Rectangle
    cold, cold_how = cold_range(s)
    fig, axes = plt.subplots(1, max(len(snaps), 1), figsize=(3.2 * max(len(snaps), 1), 4.0),
                             squeeze=False)
    if not snaps:
        axes[0][0].set_axis_off()
        axes[0][0].set_title("no snapshot found", fontsize=9)
    for ax, sn in zip(axes[0], snaps):
        lx, ly = sn["box"]["lx"], sn["box"]["ly"]
        sig, r_k, off = sn["sigma"], 0.5 * sn["knob_diameter"], sn["knob_offset"]
        n = sn["knobs_per_grain"]
        ax.add_patch(Rectangle((0, 0), lx, ly, fc="0.35", ec="k"))
        shifts = [(a * lx, b * ly) for a in (-1, 0, 1) for b in (-1, 0, 1)]
        if not sn["box"]["periodic_y"]:
            shifts = [(a * lx, 0.0) for a in (-1, 0, 1)]
        for b in sn["bodies"]:
            light = b["knobbed"]
            for sx, sy in shifts:
                x, y = b["x"] + sx, b["y"] + sy
                if not (-sig < x < lx + sig and -sig < y < ly + sig):
                    continue
                ax.add_patch(Circle((x, y), 0.5 * sig, fc="#f2d9a0" if light else "#3b3b58", ec="k", lw=0.4))
                if light:
                    for k in range(n):
                        a = b["theta"] + 2 * math.pi * k / n
                        ax.add_patch(Circle((x + off * math.cos(a), y + off * math.sin(a)), r_k,
                                            fc="#f2d9a0", ec="k", lw=0.4))
        for i, j in sn["kk_pairs"]:
            bi, bj = sn["bodies"][i], sn["bodies"][j]
            dx, dy = bj["x"] - bi["x"], bj["y"] - bi["y"]
            if sn["box"]["periodic_x"]:
                dx -= lx * round(dx / lx)
            if sn["box"]["periodic_y"]:
                dy -= ly * round(dy / ly)
            ax.plot([bi["x"], bi["x"] + dx], [bi["y"], bi["y"] + dy], c="w", lw=1.6)
        ax.set_xlim(0, lx)
        ax.set_ylim(0, ly)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        t = sn.get("temperature")
        warm = isinstance(t, (int, float)) and cold is not None and t > cold
        ax.set_title(f"$N_{{kk}}$ = {sn['nkk']} (wanted {sn['wanted_nkk']:g})" +
                     (f", T = {t:.2g}" if isinstance(t, (int, float)) else "") +
                     (" (not cold)" if warm else ""), fontsize=9,
                     color="#b00000" if warm else "k")
        if warm:
            print(f"plot: knobs_config: the snapshot with N_kk = {sn['nkk']} is at T = {t:.3g}, "
                  f"above the cold range (T <= {cold:.3g}): its title says not cold",
                  file=sys.stderr)
    if snaps:
        drawing_legend(axes[0][len(snaps) // 2], shade="knobbed",
                       contacts="knobbed-knobbed Voronoi neighbours", anchor=(0.5, -0.02),
                       ncol=1, fills={"dark": "#3b3b58", "light": "#f2d9a0"})
        if cold is not None:
            axes[0][0].text(0.0, -0.03, f"cold: T $\\leq$ {cold:.2g} ({cold_how})",
                            transform=axes[0][0].transAxes, ha="left", va="top", fontsize=6,
                            color="0.3", gid="cold-note")
    fig.suptitle(s.get("title", ""), fontsize=8)
    return save(fig, d, s.get("png", "knobs_config.png"))


def nkkvst_protocols(d):
    """The protocol map: per grid point (x, its overrides as tick labels) and n (one colour and
    marker each), umbrella sampling less cooling of final N_kk/N, paired, with its standard
    error; zero (no effect) drawn."""
    s = summary(d)
    pts = s.get("points", [])
    ns = sorted({p["knobs_per_grain"] for pt in pts for p in pt["paired"]})
    fig, ax = plt.subplots(figsize=(max(5.2, 0.45 * len(pts) + 2.5), 4.2))
    width = 0.6 / max(1, len(ns))
    for j, n in enumerate(ns):
        xs, ys, es = [], [], []
        for k, pt in enumerate(pts):
            for p in pt["paired"]:
                if p["knobs_per_grain"] == n:
                    xs.append(k + (j - (len(ns) - 1) / 2) * width)
                    ys.append(p["umbrella_minus_cooling"]["mean"])
                    es.append(p["umbrella_minus_cooling"]["stderr"])
        ax.errorbar(xs, ys, yerr=no_zero_bars(es), ls="none", ms=5, capsize=2, label=f"n = {n}",
                    **style(j))
    ax.axhline(0.0, color="0.4", lw=0.8, ls=":", label="no difference")
    # Each tick: the grid point's values, one per line, in the order the x label names the keys.
    keys = [v.split("=", 1)[0].rsplit(".", 1)[-1] for v in (pts[0]["sets"] if pts else [])]
    ax.set_xticks(range(len(pts)))
    ax.set_xticklabels(["\n".join(v.split("=", 1)[-1] for v in pt["sets"]) for pt in pts],
                       fontsize=6)
    ax.set_xlabel("protocol: " + " / ".join(keys) if keys else "protocol")
    ax.set_ylabel(r"final $N_{kk}/N$, umbrella $-$ cooling (paired)")
    legend(ax, fontsize=7)
    fig.suptitle(s.get("title", ""), fontsize=8)
    return save(fig, d, s.get("png", "protocols.png"))


KINDS = {"crystallize": crystallize, "crystallize_sweep": crystallize_sweep, "nkkvst": nkkvst, "nkkvst_protocols": nkkvst_protocols, "knobs_config": knobs_config, "band_knobs": band_knobs, "gain_ratio_pon": gain_ratio_pon, "switch_sweep": switch_sweep, "gain_ratio": gain_ratio, "fourier": fourier, "convergence": convergence, "switch": switch, "spectrum": spectrum, "spectra": spectra, "sweep": sweep, "vacf": vacf,
         "gain_sweep": gain_sweep, "gain_curves": gain_curves,
         "knobs": knobs, "packings": packings, "three_port": three_port}

if __name__ == "__main__":
    if len(sys.argv) != 3 or sys.argv[1] not in KINDS:
        sys.exit(f"usage: plot.py {{{','.join(KINDS)}}} DIR")
    try:
        KINDS[sys.argv[1]](sys.argv[2])
    except FileNotFoundError as e:  # a run that wrote no data for what this kind draws
        sys.exit(f"plot: {sys.argv[1]} {sys.argv[2]}: no {e.filename} (the run wrote no data "
                 "for it): nothing drawn")
