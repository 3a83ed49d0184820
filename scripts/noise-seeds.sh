#!/usr/bin/env bash
# One batch per noise seed, and the sums over them: what a noise figure is
# worth when one seed's draws (each sensor's gain and offset, each wheel's
# bias) can move a count by a few either way. Each batch runs with
# `--oracle`; its CSV and summary go to OUT/noise_seed_N.csv and
# .summary.json, and the table goes to standard output: per seed and in
# all, the goals on solvable maps, the collisions (on any map) and the
# maps that ended each collision.
#
#   scripts/noise-seeds.sh [-n COUNT] [-o OUT] -- BATCH ARGS...
#   scripts/noise-seeds.sh -n 8 -- --brain navigator --seeds 0..1000 \
#       --robot khepera-iv --noise realistic
#
# COUNT: noise seeds 0 to COUNT-1 (default 8); OUT: default noise-seeds/.
# BATCH ARGS are `sobot batch`'s, without --noise-seed, --out or --oracle.
# Uses target/release/sobot (built if missing) or $SOBOT.
set -euo pipefail
cd "$(dirname "$0")/.."

count=8
out=noise-seeds
while getopts "n:o:" opt; do
  case $opt in
    n) count=$OPTARG ;;
    o) out=$OPTARG ;;
    *) echo "usage: $0 [-n COUNT] [-o OUT] -- BATCH ARGS..." >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
[[ ${1:-} == "--" ]] && shift
[[ $count =~ ^[1-9][0-9]*$ ]] || { echo "$0: -n needs a positive whole number, not '$count'" >&2; exit 2; }
for a in "$@"; do
  case $a in
    --noise-seed* | --out* | --oracle)
      echo "$0: $a is set by this script; give the other batch arguments" >&2
      exit 2
      ;;
  esac
done

sobot=${SOBOT:-target/release/sobot}
if [[ -z ${SOBOT:-} && ! -x $sobot ]]; then
  cargo build --release --locked -q
fi
mkdir -p "$out"

printf '%-10s %20s %10s  %s\n' "noise_seed" "goal_on_solvable" "collisions" "collided"
total_goals=0 total_solvable=0 total_collisions=0
for ((seed = 0; seed < count; seed++)); do
  csv="$out/noise_seed_$seed.csv"
  "$sobot" batch "$@" --oracle --noise-seed "$seed" --out "$csv" >/dev/null 2> >(grep -v '^wrote ' >&2)
  read -r goals solvable collisions < <(python3 -c '
import json, sys
s = json.load(open(sys.argv[1]))
o = s["oracle"]
print(o["goal_on_solvable"], o["solvable"], s["collision"])
' "${csv%.csv}.summary.json")
  collided=$(awk -F, 'NR > 1 && $2 == "collision" { printf "%s%s", sep, $1; sep = " " }' "$csv")
  printf '%-10s %20s %10s  %s\n' "$seed" "$goals/$solvable" "$collisions" "$collided"
  total_goals=$((total_goals + goals))
  total_solvable=$((total_solvable + solvable))
  total_collisions=$((total_collisions + collisions))
done
printf '%-10s %20s %10s\n' "all" "$total_goals/$total_solvable" "$total_collisions"
