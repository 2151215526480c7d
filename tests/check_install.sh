#!/usr/bin/env bash
# Installs grains into a temporary prefix and runs a figure from another directory with no
# access to the source or build tree's data: the binary must find its scenes and plot script
# beside itself (P/share/grains).
set -euo pipefail
build=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
mkdir -p "$tmp/elsewhere"
cd "$tmp/elsewhere"
env -u GRAINS_DATA_DIR "$tmp/prefix/bin/grains" figure BandGap --out "$tmp/elsewhere/D" >"$tmp/log" 2>&1 ||
    { cat "$tmp/log"; exit 1; }
test -s "$tmp/elsewhere/D/summary.json" || { echo "no summary.json"; exit 1; }
test -s "$tmp/elsewhere/D/sweep.csv" || { echo "no sweep.csv"; ls "$tmp/elsewhere/D"; exit 1; }
grep -q "$tmp/prefix" <(strings "$tmp/prefix/bin/grains") && { echo "prefix baked in?"; exit 1; }
src=$(cd "$(dirname "$0")/.." && pwd)
if strings "$tmp/prefix/bin/grains" | grep -q "$src/scenes"; then
    echo "the source tree's path is compiled into grains"; exit 1
fi
# GRAINS_DATA_DIR pointing at nothing useful is refused with its name.
if GRAINS_DATA_DIR="$tmp/nowhere" "$tmp/prefix/bin/grains" figure BandGap --out "$tmp/E" 2>"$tmp/err"; then
    echo "a bad GRAINS_DATA_DIR was accepted"; exit 1
fi
grep -q GRAINS_DATA_DIR "$tmp/err" || { cat "$tmp/err"; exit 1; }
# A binary copied away from its data still gives its result: the figure it cannot draw is a
# warning that says how to draw it, and the command succeeds.
mkdir -p "$tmp/lone/bin"
cp "$tmp/prefix/bin/grains" "$tmp/lone/bin/"
env -u GRAINS_DATA_DIR "$tmp/lone/bin/grains" sweep --over pressure.target --values 0.1,0.2 \
    --out "$tmp/lone/S" >"$tmp/log" 2>&1 || { echo "a lone binary's sweep failed"; cat "$tmp/log"; exit 1; }
test -s "$tmp/lone/S/sweep.csv" || { echo "no sweep.csv from the lone binary"; exit 1; }
grep -q "warning: no figure drawn: grains' data" "$tmp/log" || { cat "$tmp/log"; exit 1; }
echo "installed grains runs from $tmp/elsewhere"
