"""Every configuration file grains writes is read back by `grains nkk`, by ASE (the extended-XYZ
reader most Python users have) and by a plain parser of the format that checks its conventions:
the count line counts the rows, types S, L, K and knob, theta in (-pi, pi], each knobbed grain
followed by one knob row per knob at offset * diameter from its centre, and Time= and
Temperature= in every frame of a trajectory.

usage: check_configurations.py GRAINS_BINARY WORK_DIR"""
import glob
import math
import os
import re
import shutil
import subprocess
import sys

import ase.io  # scripts/setup installs python3-ase


def grains(binary, *args):
    r = subprocess.run([binary, *args], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"grains {' '.join(args)} failed ({r.returncode}):\n{r.stderr}")
    return r.stdout


def frames_of(path):
    """Plain parser: every frame as (header fields, rows)."""
    with open(path) as f:
        lines = f.read().splitlines()
    frames, at = [], 0
    while at < len(lines) and lines[at].strip():
        n = int(lines[at])
        header = dict(re.findall(r'(\w+)=("[^"]*"|\S+)', lines[at + 1]))
        rows = [line.split() for line in lines[at + 2:at + 2 + n]]
        assert len(rows) == n, f"{path}: count {n}, {len(rows)} rows"
        frames.append((header, rows))
        at += 2 + n
    return frames


def check_frame(path, header, rows, trajectory):
    assert header["Properties"].startswith("type:S:1:pos:R:3:"), header["Properties"]
    lx, ly = (float(v) for v in header["Lattice"].strip('"').split()[0:5:4])
    pbc = header["pbc"].strip('"').split()
    offset = float(header["knob_offset"])
    if trajectory:
        assert "Time" in header and "Temperature" in header, f"{path}: {header}"
        assert float(header["Temperature"]) >= 0.0
    due, grain, grains_seen = 0, None, 0
    for r in rows:
        kind, x, y, d, theta, knobs = r[0], float(r[1]), float(r[2]), float(r[4]), float(r[7]), int(r[8])
        assert -math.pi < theta <= math.pi, f"{path}: theta {theta} outside (-pi, pi]"
        if kind == "knob":
            assert due > 0, f"{path}: a knob row without its grain"
            due -= 1
            dx, dy = x - grain[0], y - grain[1]
            if pbc[0] == "T":
                dx -= lx * round(dx / lx)
            if pbc[1] == "T":
                dy -= ly * round(dy / ly)
            assert abs(math.hypot(dx, dy) - offset * grain[2]) < 1e-9, f"{path}: knob at {x}, {y}"
            continue
        assert due == 0, f"{path}: a grain's knob rows are missing"
        assert kind in ("S", "L", "K"), kind
        assert (kind == "K") == (knobs > 0), f"{path}: type {kind} with {knobs} knobs"
        grain, due, grains_seen = (x, y, d), knobs, grains_seen + 1
    assert due == 0
    return grains_seen


def check_file(binary, path, trajectory=False):
    frames = frames_of(path)
    grains_n = [check_frame(path, h, rows, trajectory) for h, rows in frames]
    read = ase.io.read(path, index=":", format="extxyz")
    assert len(read) == len(frames), f"{path}: ASE read {len(read)} frames of {len(frames)}"
    for atoms, (header, rows) in zip(read, frames):
        assert len(atoms) == len(rows)
        assert list(atoms.arrays["type"]) == [r[0] for r in rows]
        # ASE's masses are the file's (knob rows massless), so its centre of mass is the grains'.
        assert list(atoms.get_masses()) == [float(r[6]) for r in rows], f"{path}: ASE's masses"
        assert list(atoms.get_pbc()[:2]) == [v == "T" for v in header["pbc"].strip('"').split()[:2]]
        if trajectory:
            assert "Time" in atoms.info and "Temperature" in atoms.info
    out = grains(binary, "nkk", path)
    m = re.search(r": (\d+) grains, (\d+) knobbed", out)
    assert m and int(m.group(1)) == grains_n[-1], f"{path}: grains nkk says {out!r}"
    knobbed = sum(1 for r in frames[-1][1] if r[0] == "K")
    assert int(m.group(2)) == knobbed, out
    # The last frame written back by ASE (its own species column first, 8 decimals) is read by
    # grains nkk to the same count.
    back = path + ".ase.xyz"
    ase.io.write(back, read[-1], format="extxyz")
    with open(back) as f:
        f.readline()
        assert not f.readline().split("Properties=")[1].startswith("type:"), "not reordered"
    again = grains(binary, "nkk", back, "--out", os.path.join(os.path.dirname(back), "ase_nkk"))
    nkk = re.search(r"N_kk = (\d+)", out), re.search(r"N_kk = (\d+)", again)
    assert nkk[0] and nkk[1] and nkk[0].group(1) == nkk[1].group(1), f"{out!r} and {again!r}"
    os.remove(back)
    shutil.rmtree(os.path.join(os.path.dirname(back), "ase_nkk"))
    return knobbed


def main():
    binary, work = sys.argv[1], sys.argv[2]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    run_dir = os.path.join(work, "run")
    grains(binary, "run", "--set", "run.periods=2", "--set", "run.trajectory_every=64", "--out", run_dir)
    check_file(binary, os.path.join(run_dir, "trajectory.xyz"), trajectory=True)
    written = {"run": 1}
    # A cooling's trajectory: every third sample a frame, melt and cooling, and the last.
    cr_dir = os.path.join(work, "crystallize")
    scene = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scenes",
                         "crystallize_pressure.toml")
    grains(binary, "crystallize", scene, "--set", "crystallize.initial_conditions=1",
           "--set", "crystallize.trajectory_every=600", "--set", "crystallize.max_time=300",
           "--threads", "1", "--out", cr_dir)
    traj = os.path.join(cr_dir, "trajectory_0.xyz")
    assert check_file(binary, traj, trajectory=True) == 9
    with open(os.path.join(cr_dir, "crystallize.csv")) as f:
        samples = [l.split(",") for l in f.read().split("\n")[1:] if l.strip()]
    frames = frames_of(traj)
    # Every third sample, and the last one whatever its number: the run's final state ends it
    # (827 samples here: frames at 0, 3, ..., 825, then 826).
    every_third = (len(samples) + 2) // 3
    assert (len(samples) - 1) % 3 != 0, "the last sample must fall between frames to test it"
    assert len(frames) == every_third + 1, f"{len(frames)} frames of {len(samples)} samples"
    # The last frame is the last sample: its time, and N_kk as grains nkk counts it.
    last = samples[-1]
    assert abs(float(frames[-1][0]["Time"]) - float(last[1])) <= 1e-9 * float(last[1])
    out = grains(binary, "nkk", traj)
    m = re.search(r"N_kk = (\d+)", out)
    assert m and int(m.group(1)) == round(float(last[3]) * 30), f"{out!r} against {last}"
    written["crystallize"] = len(frames)
    for figure, extra in (("EigenFreq", []), ("ThreePort", []),
                          ("Knobs_config", ["--set", "crystallize.initial_conditions=2"])):
        d = os.path.join(work, figure)
        grains(binary, "figure", figure, *extra, "--threads", "2", "--out", d)
        files = sorted(glob.glob(os.path.join(d, "*.xyz")))
        assert files, f"figure {figure} wrote no configuration"
        knobbed = [check_file(binary, f) for f in files]
        if figure == "Knobs_config":
            assert all(k > 0 for k in knobbed), "Knobs_config's snapshots carry knobbed grains"
        written[figure] = len(files)
    print("read back:", written)


if __name__ == "__main__":
    main()
