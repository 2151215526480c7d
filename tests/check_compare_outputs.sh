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
# Numbers are compared as values: a CSV and a trajectory rewritten with 17 digits (as an older
# grains wrote them) are the same results; one number moved by one ulp is not.
cp -r "$tmp/sweep1" "$tmp/digits"
cp -r "$tmp/run1" "$tmp/run_digits"
/usr/bin/python3 - "$tmp/digits/sweep.csv" "$tmp/run_digits" <<'PY'
import glob, re, sys
def g17(m):
    return "%.17g" % float(m.group(0))
num = re.compile(r"(?<![\w.])-?\d+\.\d+(?:e[-+]?\d+)?(?![\w.])")
for path in [sys.argv[1]] + glob.glob(sys.argv[2] + "/*.xyz"):
    text = open(path).read()
    new = num.sub(g17, text)
    assert new != text, path
    open(path, "w").write(new)
PY
python3 "$src/scripts/compare-outputs" "$tmp/sweep1" "$tmp/digits"
python3 "$src/scripts/compare-outputs" "$tmp/run1" "$tmp/run_digits"
/usr/bin/python3 - "$tmp/digits/sweep.csv" <<'PY'
import math, sys
path = sys.argv[1]
lines = open(path).read().splitlines()
head = lines[0].split(",")
cells = lines[1].split(",")
k = head.index("gap_low")
cells[k] = repr(math.nextafter(float(cells[k]), math.inf))
lines[1] = ",".join(cells)
open(path, "w").write("\n".join(lines) + "\n")
PY
if python3 "$src/scripts/compare-outputs" "$tmp/sweep1" "$tmp/digits"; then
    echo "FAIL: a number one ulp away was not reported"
    exit 1
fi
echo "compare-outputs works as the README says"
