#!/usr/bin/env bash
# Under mpirun with 1, 2 and 3 ranks grains writes what the plain (no mpirun) run writes: every
# CSV and PNG byte for byte, summary.json apart from its timing fields. And a rank that dies
# after its first initial condition ends the run with the error naming it, no summary.json, and
# --resume (on another number of ranks) finishes to the same files.
# Usage: check_mpi.sh GRAINS MPIEXEC SOURCE_DIR CASE
#   CASE: cooling, umbrella, copies (umbrella copies shared by teams of ranks), sweep, figure,
#   resume, errors (a unit failing on one rank, in a team and alone)
set -euo pipefail
grains=$1
mpiexec=$2
src=$3
case=$4
work=$(mktemp -d "${TMPDIR:-/tmp}/grains-mpi-$$-XXXX")
trap 'rm -rf "$work"' EXIT
# Open MPI refuses to run as root without these (CI runs as root).
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mpi() { # $1: ranks, then the grains arguments
    local k=$1
    shift
    "$mpiexec" --oversubscribe -n "$k" "$grains" "$@"
}

# $1 $2: output folders. Timing (timing, ns_per_step, *_seconds keys and columns) differs run to
# run.
same_outputs() {
    python3 - "$1" "$2" <<'PY'
import csv, json, os, sys
a, b = sys.argv[1], sys.argv[2]
def timing(k):
    return k in ("timing", "ns_per_step") or k.endswith("_seconds")
def strip(j):
    if isinstance(j, dict):
        return {k: strip(v) for k, v in j.items() if not timing(k)}
    if isinstance(j, list):
        return [strip(v) for v in j]
    return j
def checkpoint(f):  # run state, one file per rank
    return f.startswith(("crystallize_checkpoint", "sweep_checkpoint", "figure_checkpoint",
                         "convergence_checkpoint", "vacf_checkpoint"))
def files(d):
    return sorted(os.path.relpath(os.path.join(r, f), d) for r, _, fs in os.walk(d) for f in fs
                  if not checkpoint(f))
def listed(p):
    return sorted(f for f in json.load(open(p))["files"] if not checkpoint(f))
fa, fb = files(a), files(b)
if fa != fb:
    sys.exit(f"FAIL: {b} holds {fb}, {a} holds {fa}")
for f in fa:
    pa, pb = os.path.join(a, f), os.path.join(b, f)
    if f.endswith(".grains-files"):  # the list of grains' files: the same names, own times
        if listed(pa) != listed(pb):
            sys.exit(f"FAIL: {f} lists other files ({a} vs {b})")
    elif f.endswith("summary.json"):
        if strip(json.load(open(pa))) != strip(json.load(open(pb))):
            sys.exit(f"FAIL: {f} differs apart from timing ({a} vs {b})")
    elif f.endswith(".csv") and "wall_seconds" in open(pa).readline():
        ra, rb = list(csv.reader(open(pa))), list(csv.reader(open(pb)))
        keep = [i for i, h in enumerate(ra[0]) if not timing(h)]
        if [[r[i] for i in keep] for r in ra] != [[r[i] for i in keep] for r in rb]:
            sys.exit(f"FAIL: {f} differs apart from its timing column ({a} vs {b})")
    elif open(pa, "rb").read() != open(pb, "rb").read():
        sys.exit(f"FAIL: {f} differs ({a} vs {b})")
print(f"  {b}: {len(fa)} files as in the plain run")
PY
}

# $1: a folder a failed run left: no summary.json of results. mpirun ends the other ranks of a
# dying one with SIGTERM, and rank 0 then writes one marked interrupted (its finished parts and
# the command that resumes), which is not a result.
no_results() {
    [ ! -e "$1/summary.json" ] || grep -q '"status": "interrupted"' "$1/summary.json"
}

# $1: a name, then the grains arguments (without --out and --threads).
against_plain() {
    local name=$1
    shift
    "$grains" "$@" --threads 1 --out "$work/$name-plain" >"$work/$name-plain.log" 2>&1 ||
        { cat "$work/$name-plain.log"; exit 1; }
    for k in 1 2 3; do
        local threads=1
        [ "$k" = 2 ] && threads=2 # and another thread count
        mpi "$k" "$@" --threads "$threads" --out "$work/$name-$k" >"$work/$name-$k.log" 2>&1 ||
            { echo "FAIL: $name on $k ranks:"; cat "$work/$name-$k.log"; exit 1; }
        same_outputs "$work/$name-plain" "$work/$name-$k"
    done
    # Rank 0 alone prints: the report once, not once per rank.
    local lines
    lines=$(grep -c '^timing:' "$work/$name-3.log" || true)
    [ "$lines" = 1 ] || { echo "FAIL: $name: $lines timing lines on 3 ranks"; cat "$work/$name-3.log"; exit 1; }
    echo "$name: identical on 1, 2 and 3 ranks"
}

cooling=("$src/scenes/crystallize_pressure.toml" --set crystallize.initial_conditions=4
         --set crystallize.melt_time=100 --set crystallize.stop_temperature=1e-5
         --set crystallize.sample_every=100)
umbrella=("$src/scenes/crystallize_umbrella.toml" --set crystallize.initial_conditions=3
          --set crystallize.copies=3 --set crystallize.melt_time=40 --set crystallize.round_time=15
          --set crystallize.stop_temperature=2e-5 --set crystallize.sample_every=100)

# $1: a folder written on $2 ranks with $3 units: timing.ranks reports every rank's share, and
# its sum, maximum and idle fraction agree with the shares (the plain run has no such block).
rank_timing() {
    python3 - "$@" <<'PY'
import json, math, sys
d, k, units = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
t = json.load(open(f"{d}/summary.json"))["timing"]
if k == 0:
    sys.exit("FAIL: the plain run has timing.ranks") if "ranks" in t else sys.exit(0)
r = t["ranks"]
shares = r["share_seconds"]
ok = (r["count"] == k and len(shares) == k and len(r["per_rank"]) == k
      and all(s > 0 for s in shares)
      and math.isclose(r["sum_seconds"], sum(shares), rel_tol=1e-12)
      and r["max_seconds"] == max(shares)
      and math.isclose(r["idle_fraction"], 1 - sum(shares) / (k * max(shares)), abs_tol=1e-12)
      and sum(p["units"] for p in r["per_rank"]) == units and len(r["unit_seconds"]) == units
      and all(0 < u <= max(shares) for u in r["unit_seconds"]))
if not ok:
    sys.exit(f"FAIL: timing.ranks of {d} on {k} ranks: {json.dumps(r)}")
print(f"  timing.ranks on {k} ranks: shares {shares}, idle {r['idle_fraction']:.3f}")
PY
}

case $case in
cooling) against_plain cooling crystallize "${cooling[@]}" ;;
umbrella) against_plain umbrella crystallize "${umbrella[@]}" ;;
sweep)
    against_plain sweep sweep --measure gain --over pressure.target --values 0.05:0.15:4 \
        --set gain.periods=100
    rank_timing "$work/sweep-plain" 0 4
    rank_timing "$work/sweep-3" 3 4
    grep -q '^  ranks: 3, shares' "$work/sweep-3.log" ||
        { echo "FAIL: no line on the ranks' shares:"; cat "$work/sweep-3.log"; exit 1; }
    # Points of unequal length are dealt by their cost, longest first onto the least loaded rank:
    # on 3 ranks 320 -> rank 0, 160 -> 1, 80 and 40 -> 2 (round robin would put 2 on rank 0).
    against_plain periods sweep --measure gain --over gain.periods --values 40,80,160,320
    python3 - "$work/periods-3/summary.json" <<'PY' || exit 1
import json, sys
units = [p["units"] for p in json.load(open(sys.argv[1]))["timing"]["ranks"]["per_rank"]]
if units != [1, 1, 2]:
    sys.exit(f"FAIL: the periods sweep was dealt {units} units per rank, not [1, 1, 2]")
PY
    # A point that fails inside its job (on rank 1 of 2): its error travels with the results, the
    # others are written as by the plain run, exit status 1 and one error line.
    failing=(sweep "$src/scenes/crystallize_pressure.toml" --measure crystallize --over knobs.count
             --values 3,40,5 --set crystallize.initial_conditions=1 --set crystallize.melt_time=50
             --set crystallize.stop_temperature=1e-4 --threads 1)
    rc=0
    "$grains" "${failing[@]}" --out "$work/failing-plain" >/dev/null 2>&1 || rc=$?
    [ "$rc" = 1 ] || { echo "FAIL: the plain failing sweep exited $rc"; exit 1; }
    rc=0
    mpi 2 "${failing[@]}" --out "$work/failing-2" >"$work/failing-2.log" 2>&1 || rc=$?
    [ "$rc" = 1 ] || { echo "FAIL: the failing sweep on 2 ranks exited $rc"; exit 1; }
    [ "$(grep -c '^grains: error' "$work/failing-2.log")" = 1 ] ||
        { echo "FAIL: not one error line:"; cat "$work/failing-2.log"; exit 1; }
    same_outputs "$work/failing-plain" "$work/failing-2"
    echo "failing sweep point: the same files and status on 2 ranks"
    ;;
figure) against_plain figure figure AllPart_w ;;
copies)
    # The copies of each umbrella-sampled initial condition shared by a team of ranks: the winner
    # of each round agreed over the team, its state sent by the rank that ran it.
    "$grains" crystallize "${umbrella[@]}" --threads 1 --out "$work/copies-plain" >/dev/null 2>&1
    for team in "2 2" "3 3"; do
        set -- $team
        mpi "$1" crystallize "${umbrella[@]}" --threads 1 --ranks-per-ic "$2" \
            --out "$work/copies-$1-$2" >"$work/copies-$1-$2.log" 2>&1 ||
            { echo "FAIL: $1 ranks, $2 per IC:"; cat "$work/copies-$1-$2.log"; exit 1; }
        same_outputs "$work/copies-plain" "$work/copies-$1-$2"
    done
    # Rank 1 (a team member) dies after its first initial condition; resumed by a team of 3.
    if GRAINS_TEST_ABORT_RANK=1 mpi 2 crystallize "${umbrella[@]}" --threads 1 --ranks-per-ic 2 \
        --out "$work/copies-cut" >"$work/copies-cut.log" 2>&1; then
        echo "FAIL: the team run with a dying rank exited 0"
        exit 1
    fi
    no_results "$work/copies-cut" || { echo "FAIL: a summary.json was written"; exit 1; }
    mpi 3 crystallize "${umbrella[@]}" --threads 1 --ranks-per-ic 3 --resume "$work/copies-cut" \
        >"$work/copies-resume.log" 2>&1 || { cat "$work/copies-resume.log"; exit 1; }
    same_outputs "$work/copies-plain" "$work/copies-cut"
    # A team larger than the copies, or one that does not divide the ranks: refused (each with a
    # folder of its own: without --out crystallize writes to out/crystallize, ctest's for all).
    if mpi 2 crystallize "${umbrella[@]}" --set crystallize.copies=1 --ranks-per-ic 2 \
        --out "$work/copies-refused" >"$work/copies-refused.log" 2>&1; then
        echo "FAIL: 2 ranks per IC for 1 copy accepted"
        exit 1
    fi
    grep -q "crystallize.copies" "$work/copies-refused.log" ||
        { echo "FAIL: the refusal does not name crystallize.copies"; exit 1; }
    if mpi 3 crystallize "${umbrella[@]}" --ranks-per-ic 2 --out "$work/copies-refused" \
        >"$work/copies-refused.log" 2>&1; then
        echo "FAIL: 2 ranks per IC on 3 ranks accepted"
        exit 1
    fi
    grep -q "must divide the number of ranks" "$work/copies-refused.log" ||
        { echo "FAIL: no usage error for 3 ranks in teams of 2"; exit 1; }
    echo "copies: teams of 2 and 3 ranks per initial condition give the plain run's files"
    ;;
resume)
    for scene in cooling umbrella; do
        declare -n args=$scene
        "$grains" crystallize "${args[@]}" --threads 1 --out "$work/$scene-plain" >/dev/null 2>&1
        # Rank 1 of 2 dies once its first initial condition is in its checkpoint.
        if GRAINS_TEST_ABORT_RANK=1 mpi 2 crystallize "${args[@]}" --threads 1 \
            --out "$work/$scene-cut" >"$work/$scene-cut.log" 2>&1; then
            echo "FAIL: $scene: the run with a dying rank exited 0"
            exit 1
        fi
        grep -q "grains: error: rank 1 of 2: GRAINS_TEST_ABORT_RANK" "$work/$scene-cut.log" ||
            { echo "FAIL: $scene: no error naming rank 1:"; cat "$work/$scene-cut.log"; exit 1; }
        grep "grains: error" "$work/$scene-cut.log"
        no_results "$work/$scene-cut" ||
            { echo "FAIL: $scene: a summary.json was written by the failed run"; exit 1; }
        [ -s "$work/$scene-cut/crystallize_checkpoint.rank-1.json" ] ||
            { echo "FAIL: $scene: rank 1 left no checkpoint"; exit 1; }
        # Resumed on 3 ranks (cooling) or without mpirun (umbrella): the plain run's files.
        local_resume=("$grains")
        [ "$scene" = cooling ] && local_resume=("$mpiexec" --oversubscribe -n 3 "$grains")
        "${local_resume[@]}" crystallize "${args[@]}" --threads 1 --resume "$work/$scene-cut" \
            >"$work/$scene-resume.log" 2>&1 || { cat "$work/$scene-resume.log"; exit 1; }
        # One process merges the ranks' checkpoints into its own and removes theirs.
        [ "$scene" = cooling ] || [ "$(ls "$work/$scene-cut" | grep -c '^crystallize_checkpoint')" = 1 ] ||
            { echo "FAIL: $scene: the resume left the ranks' checkpoints beside the merged one"; exit 1; }
        grep "resuming" "$work/$scene-resume.log" ||
            { echo "FAIL: $scene: the resume did not say what it resumed"; exit 1; }
        same_outputs "$work/$scene-plain" "$work/$scene-cut"
        echo "$scene: killed rank reported, resumed to the plain run's files"
    done
    ;;
errors)
    # A unit that throws on one rank (GRAINS_TEST_THROW_RANK: the second unit it starts): in a
    # team and in plain dealing, the error travels with the results. One error line naming the
    # rank, exit status 1 from every rank (no abort), no summary.json, the finished units'
    # checkpoints kept, and --resume ends with the plain run's files.
    "$grains" crystallize "${umbrella[@]}" --threads 1 --out "$work/umbrella-plain" >/dev/null 2>&1
    "$grains" crystallize "${cooling[@]}" --threads 1 --out "$work/cooling-plain" >/dev/null 2>&1
    # name, ranks, throwing rank, the ICs its checkpoints must hold, plain run, grains arguments
    for spec in "team2 2 1 0,2 umbrella --ranks-per-ic 2" "team3 3 2 0,2 umbrella --ranks-per-ic 3" \
        "plain 2 1 0,1,2 cooling"; do
        set -- $spec
        name=$1 k=$2 thrower=$3 kept=$4 plain=$5
        shift 5
        declare -n args=$plain
        rc=0
        GRAINS_TEST_THROW_RANK=$thrower mpi "$k" crystallize "${args[@]}" --threads 1 "$@" \
            --out "$work/$name" >"$work/$name.log" 2>&1 || rc=$?
        [ "$rc" = 1 ] || { echo "FAIL: $name exited $rc:"; cat "$work/$name.log"; exit 1; }
        [ "$(grep -c '^grains: error' "$work/$name.log")" = 1 ] &&
            grep -q "^grains: error: rank $thrower of $k: GRAINS_TEST_THROW_RANK" "$work/$name.log" ||
            { echo "FAIL: $name: not one error line naming rank $thrower:"; cat "$work/$name.log"; exit 1; }
        ! grep -q "MPI_ABORT\|ending all ranks" "$work/$name.log" ||
            { echo "FAIL: $name: the ranks were aborted:"; cat "$work/$name.log"; exit 1; }
        [ ! -e "$work/$name/summary.json" ] || { echo "FAIL: $name: a summary.json was written"; exit 1; }
        python3 - "$work/$name" "$kept" <<'PY' || exit 1
import glob, json, sys
done = set()
for f in glob.glob(f"{sys.argv[1]}/crystallize_checkpoint*.json"):
    done |= set(json.load(open(f))["finished"])
want = set(sys.argv[2].split(","))
if done != want:
    sys.exit(f"FAIL: the checkpoints hold ICs {sorted(done)}, not {sorted(want)}")
PY
        mpi "$k" crystallize "${args[@]}" --threads 1 "$@" --resume "$work/$name" \
            >"$work/$name-resume.log" 2>&1 || { cat "$work/$name-resume.log"; exit 1; }
        same_outputs "$work/$plain-plain" "$work/$name"
        echo "$name: the error of rank $thrower of $k reported, resumed to the plain run's files"
    done
    ;;
*)
    echo "unknown case $case"
    exit 2
    ;;
esac
echo PASS
