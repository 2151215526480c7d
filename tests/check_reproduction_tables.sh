#!/usr/bin/env bash
# docs/reproduction.md's rows against a fresh run: the fast figures and `grains gain` are run
# with this build, their rows regenerated and compared at the printed digits (run times
# excluded); every row of docs/paper_values.toml has its row in the doc and the doc no other.
set -euo pipefail
grains=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
figs=(EigenFreq_2 AllPart_w dGdp_mRatio_1)
for f in "${figs[@]}"; do
    "$grains" figure "$f" --threads 1 --out "$tmp/$f" >"$tmp/$f.log" 2>&1 ||
        { cat "$tmp/$f.log"; exit 1; }
done
"$grains" gain --threads 1 --out "$tmp/gain" >"$tmp/gain.log" 2>&1 || { cat "$tmp/gain.log"; exit 1; }
/usr/bin/python3 "$src/scripts/reproduction-tables" "$tmp" --check \
    --require "$(IFS=,; echo "${figs[*]},gain")" 2>&1 | grep -v '^kept as it is'
