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
    "$grains" figure "$f" --threads 1 --out "$tmp/out/$f" >"$tmp/$f.log" 2>&1 ||
        { cat "$tmp/$f.log"; exit 1; }
done
"$grains" gain --threads 1 --out "$tmp/out/gain" >"$tmp/gain.log" 2>&1 ||
    { cat "$tmp/gain.log"; exit 1; }
# AllPart_GainvsP's (c) rows come from its summary.json's curve fields (its (b) row needs a
# sweep this test does not run, so the figure is compared, not required whole).
"$grains" figure AllPart_GainvsP --threads 1 --out "$tmp/out/AllPart_GainvsP" \
    >"$tmp/AllPart_GainvsP.log" 2>&1 || { cat "$tmp/AllPart_GainvsP.log"; exit 1; }
tables=$src/scripts/reproduction-tables
required="$(IFS=,; echo "${figs[*]},gain")"
/usr/bin/python3 "$tables" "$tmp/out" --check --require "$required" 2>&1 | grep -v '^kept as it is'
# The generated (c) rows were compared, not kept.
if /usr/bin/python3 "$tables" "$tmp/out" --check 2>&1 | grep -q '^kept as it is.*AllPart_GainvsP (c)'; then
    echo "FAIL: AllPart_GainvsP's (c) rows were not regenerated from its summary.json"
    exit 1
fi
# It can fail: a doc whose row says another number than the run is reported.
sed 's/^\(| dGdp_mRatio_1: widest gap[^|]*|[^|]*| \)[0-9]/\19/' "$src/docs/reproduction.md" \
    >"$tmp/changed.md"
if cmp -s "$tmp/changed.md" "$src/docs/reproduction.md" ||
   /usr/bin/python3 "$tables" "$tmp/out" --check --doc "$tmp/changed.md" >/dev/null 2>&1; then
    echo "FAIL: a changed row of docs/reproduction.md was not reported"
    exit 1
fi
echo "docs/reproduction.md's rows agree with a fresh run"
