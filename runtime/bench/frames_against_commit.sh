#!/usr/bin/env bash
# The built-in scene's frame time with this checkout's renderer against an earlier commit's, the
# builds taking turns so that a drift of the machine's speed slows both alike: 1280x720, one
# sample, the median of `--bench --frames 5` per turn and the median of the turns.
#
#   bash runtime/bench/frames_against_commit.sh [COMMIT] [ROUNDS]
#
# COMMIT defaults to 396edd5, the renderer before s and p were carried apart (the first real-time
# model as it was then built, README "Run time against error"); ROUNDS to 5. The earlier tree is
# unpacked and built under target/against/COMMIT. WGPU_BACKEND picks the adapter as for the renderer.
set -euo pipefail
cd "$(dirname "$0")/../.."
commit="${1:-396edd5}"
rounds="${2:-5}"
old="target/against/$commit"
if [ ! -x "$old/target/release/thinfilm-render" ]; then
  mkdir -p "$old"
  git archive "$commit" | tar -x -C "$old"
  cargo build --release --quiet -p thinfilm-render --manifest-path "$old/Cargo.toml"
fi
cargo build --release --quiet -p thinfilm-render
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"

names=("$commit" "first model" "default (spectral bands)" "no spectral bands" "1 bounce" "none (no film)")
runs=(
  "$old/target/release/thinfilm-render"
  "target/release/thinfilm-render --unpolarised --reflected-bounces 1 --no-chord-rest --no-onward-reflections --no-spectral-bands"
  "target/release/thinfilm-render"
  "target/release/thinfilm-render --no-spectral-bands"
  "target/release/thinfilm-render --reflected-bounces 1"
  "target/release/thinfilm-render --film none"
)
times=$(mktemp)
for round in $(seq "$rounds"); do
  for i in "${!runs[@]}"; do
    # shellcheck disable=SC2086 # each entry is a command and its flags
    ms=$(${runs[$i]} --bench --frames 5 --samples 1 --no-self-check 2>/dev/null |
      sed -n 's/.*median_ms=\([0-9.]*\).*/\1/p')
    echo "$i $ms" >>"$times"
  done
  echo "round $round of $rounds done" >&2
done
median() { awk -v i="$1" '$1 == i { print $2 }' "$times" | sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
base=$(median 0)
echo "| renderer | ms per frame (median of $rounds turns) | against $commit | turns |"
echo "|---|---|---|---|"
for i in "${!runs[@]}"; do
  m=$(median "$i")
  all=$(awk -v i="$i" '$1 == i { printf "%s%.0f", sep, $2; sep = ", " }' "$times")
  label="${names[$i]}"
  [ "$i" -gt 0 ] && label="this build, ${names[$i]}"
  awk -v l="$label" -v m="$m" -v b="$base" -v a="$all" 'BEGIN { printf "| %s | %.0f | %.2fx | %s |\n", l, m, m / b, a }'
done
rm -f "$times"
