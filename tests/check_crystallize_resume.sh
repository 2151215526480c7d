#!/usr/bin/env bash
# A crystallize run killed with SIGKILL, or ended with SIGTERM (which must say how to go on,
# write summary.json marked interrupted and end with status 143; a script's background job ignores SIGINT, so SIGTERM stands for both),
# once its first checkpoint exists, then resumed with --resume, gives the files an uninterrupted
# run gives: the same CSVs byte for byte and the same summary.json apart from its timing fields.
# Also: a resume against another seed is refused naming crystallize.seed.
# Usage: check_crystallize_resume.sh GRAINS SOURCE_DIR
set -euo pipefail
grains=$1
src=$2
work=$(mktemp -d "${TMPDIR:-/tmp}/grains-resume-$$-XXXX")
trap 'rm -rf "$work"' EXIT

same_files() { # $1 $2: output folders
    for f in crystallize.csv crystallize_ensemble.csv; do
        cmp "$1/$f" "$2/$f" || { echo "FAIL: $f differs"; return 1; }
    done
    python3 - "$1/summary.json" "$2/summary.json" <<'PY'
import json, sys
def load(p):
    j = json.load(open(p))
    j.pop("timing", None)
    j.pop("wall_seconds", None)
    j.pop("all_runs_wall_seconds", None)
    return json.dumps(j, sort_keys=True)
a, b = load(sys.argv[1]), load(sys.argv[2])
if a != b:
    sys.exit("FAIL: summary.json differs apart from timing")
PY
}

check() { # $1: KILL or TERM, $2: scene, then its --set overrides
    local sig=$1 scene=$2 name
    shift 2
    name=$(basename "$scene" .toml)
    local sets=()
    for s in "$@"; do sets+=(--set "$s"); done
    "$grains" crystallize "$scene" "${sets[@]}" --threads 1 --out "$work/$name-full" >/dev/null 2>&1
    "$grains" crystallize "$scene" "${sets[@]}" --threads 1 --out "$work/$name-cut" \
        >/dev/null 2>"$work/$name-cut.log" &
    local pid=$! ck="$work/$name-cut/crystallize_checkpoint.json" rc=0
    for _ in $(seq 1 600); do
        [ -s "$ck" ] && break
        kill -0 "$pid" 2>/dev/null || break
        sleep 0.02
    done
    kill "-$sig" "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || rc=$?
    # An interrupt (SIGTERM) writes summary.json marked interrupted; a finished run's has no status.
    local interrupted=0
    if [ -e "$work/$name-cut/summary.json" ] &&
        grep -q '"status": "interrupted"' "$work/$name-cut/summary.json"; then
        interrupted=1
    fi
    if [ "$sig" = TERM ]; then
        [ "$rc" = 143 ] || { echo "FAIL: $name: SIGTERM ended with status $rc, not 143"; return 1; }
        grep -q "interrupted: the finished initial conditions are kept in '$work/$name-cut' (summary.json says which); continue with: .*--resume $work/$name-cut" \
            "$work/$name-cut.log" ||
            { echo "FAIL: $name: SIGTERM without the notice:"; cat "$work/$name-cut.log"; return 1; }
        [ "$interrupted" = 1 ] ||
            { echo "FAIL: $name: SIGTERM left no summary.json marked interrupted"; return 1; }
    fi
    [ -s "$ck" ] || { echo "FAIL: $name: no checkpoint before the run ended"; return 1; }
    [ ! -e "$work/$name-cut/summary.json" ] || [ "$interrupted" = 1 ] ||
        { echo "FAIL: $name: the run finished before the kill; lengthen it"; return 1; }
    python3 -c "import json,sys; j=json.load(open(sys.argv[1])); \
print('$name: killed with', len(j['finished']), 'finished and', len(j['in_progress']), \
'in progress')" "$ck"
    # Resumed on two threads: the result depends on neither the kill nor the thread count.
    "$grains" crystallize "$scene" "${sets[@]}" --threads 2 --resume "$work/$name-cut" \
        >/dev/null 2>"$work/$name-resume.log" || { cat "$work/$name-resume.log"; return 1; }
    same_files "$work/$name-full" "$work/$name-cut"
    # Another seed: refused, naming the key, and nothing is run.
    if "$grains" crystallize "$scene" "${sets[@]}" --set crystallize.seed=99 \
        --resume "$work/$name-cut" >/dev/null 2>"$work/$name-refused.log"; then
        echo "FAIL: $name: a resume with another seed was accepted"
        return 1
    fi
    grep -q "crystallize.seed" "$work/$name-refused.log" ||
        { echo "FAIL: $name: the refusal does not name crystallize.seed:"; cat "$work/$name-refused.log"; return 1; }
    echo "$name: resumed run identical to the uninterrupted one"
}

check KILL "$src/scenes/crystallize_umbrella.toml" crystallize.initial_conditions=3 \
    crystallize.copies=3 crystallize.melt_time=40 crystallize.round_time=15 \
    crystallize.stop_temperature=2e-5 crystallize.sample_every=100
check TERM "$src/scenes/crystallize_pressure.toml" crystallize.initial_conditions=4 \
    crystallize.melt_time=100 crystallize.stop_temperature=1e-5 crystallize.sample_every=100
echo PASS
