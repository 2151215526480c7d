#!/usr/bin/env bash
# The README's comparison of two output folders, as written: `run` and `sweep` at 1 and 2
# threads give the same results; a changed result is reported.
set -euo pipefail
grains=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for t in 1 2; do
    "$grains" run --set run.periods=20 --set run.trajectory_every=64 --threads "$t" \
        --out "$tmp/run$t" >/dev/null 2>&1
    "$grains" sweep --over pressure.target --values 0.1,0.2 --threads "$t" \
        --out "$tmp/sweep$t" >/dev/null 2>&1
done
python3 "$src/scripts/compare-outputs" "$tmp/run1" "$tmp/run2"
python3 "$src/scripts/compare-outputs" "$tmp/sweep1" "$tmp/sweep2"
# It can fail: another pressure is another result.
"$grains" run --set run.periods=20 --set run.trajectory_every=64 --set pressure.target=0.09 \
    --threads 1 --out "$tmp/other" >/dev/null 2>&1
if python3 "$src/scripts/compare-outputs" "$tmp/run1" "$tmp/other"; then
    echo "FAIL: a changed result was not reported"
    exit 1
fi
echo "compare-outputs works as the README says"
