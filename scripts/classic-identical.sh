#!/usr/bin/env bash
# Checks that the classic brain still does exactly what it did at BASE
# (default HEAD~1): every shipped map's trajectory.csv, plot.png and
# summary line, and the 500-seed batch's results.csv, byte for byte,
# built from BASE and from the working tree. Run it after any change that
# could touch the classic (the brief's rule); it prints IDENTICAL or the
# files that differ, and exits 1 if any do.
#
#   scripts/classic-identical.sh [BASE]
set -euo pipefail
cd "$(dirname "$0")/.."
BASE=${1:-HEAD~1}
WORK=$(mktemp -d)
cleanup() {
  git worktree remove --force "$WORK/base" >/dev/null 2>&1 || true
  rm -rf "$WORK"
}
trap cleanup EXIT
git worktree add -q --detach "$WORK/base" "$BASE"
cargo build --release --locked -q
(cd "$WORK/base" && CARGO_TARGET_DIR="$WORK/target-base" cargo build --release --locked -q)

# The same inputs (this tree's maps) through each binary.
run_all() {
  local bin=$1 out=$2
  mkdir -p "$out"
  for map in maps/*.toml maps/multi/*.toml; do
    local name
    name=$(basename "$map" .toml)
    "$bin" run --map "$map" --out "$out/$name" 2>&1 | sed "s|$out|OUT|g" > "$out/$name.txt" || true
  done
  "$bin" batch --seeds 0..500 --out "$out/results.csv" > /dev/null 2>&1
  rm -f "$out"/results.summary.json "$out"/results.provenance.json
}
run_all "$PWD/target/release/sobot" "$WORK/now"
run_all "$WORK/target-base/release/sobot" "$WORK/then"
if diff -rq "$WORK/then" "$WORK/now"; then
  echo "IDENTICAL (against $BASE)"
else
  exit 1
fi
