#!/usr/bin/env bash
# What each of the `realistic` profile's error sources costs a brain: the
# batch under the whole profile, then under the profile with one source
# switched off at a time (the IR sensors' noise, gains and offsets; the
# wheels' biases and per-command factors; the encoders' scale error; their
# left-right mismatch; both encoder errors), each summed over noise seeds
# with scripts/noise-seeds.sh. Prints one line per variant: goals on
# solvable maps and collisions, over all the seeds. The noise files and
# every batch's files go to OUT (default noise-ablation/).
#
#   scripts/noise-ablation.sh [-n COUNT] [-s SCALE] [-o OUT] -- BATCH ARGS...
#   scripts/noise-ablation.sh -n 4 -s 2 -- --brain navigator --seeds 0..1000
#
# COUNT: noise seeds 0 to COUNT-1 (default 4); SCALE: --noise-scale of every
# variant (default 1). BATCH ARGS are `sobot batch`'s, without --noise,
# --noise-scale, --noise-seed, --out or --oracle (which the batch refuses
# twice). Uses target/release/sobot (built if missing) or $SOBOT.
set -euo pipefail
cd "$(dirname "$0")/.."

count=4
scale=1
out=noise-ablation
while getopts "n:s:o:" opt; do
  case $opt in
    n) count=$OPTARG ;;
    s) scale=$OPTARG ;;
    o) out=$OPTARG ;;
    *) echo "usage: $0 [-n COUNT] [-s SCALE] [-o OUT] -- BATCH ARGS..." >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
[[ ${1:-} == "--" ]] && shift
mkdir -p "$out"

# Each variant: its name, then the noise file's lines after the profile.
variants=(
  "realistic|"
  "without_ir|[ir]\nsd = 0.0\ngain_sd = 0.0\noffset_sd = 0.0"
  "without_wheels|[wheels]\nbias_sd = 0.0\ncommand_range = 0.0"
  "without_encoder_scale|[encoders]\nscale_range = 0.0"
  "without_encoder_mismatch|[encoders]\nmismatch_range = 0.0"
  "without_encoders|[encoders]\nscale_range = 0.0\nmismatch_range = 0.0"
)

printf '%-26s %20s %10s\n' "noise (scale $scale)" "goal_on_solvable" "collisions"
for variant in "${variants[@]}"; do
  name=${variant%%|*}
  file="$out/$name.toml"
  printf 'profile = "realistic"\nscale = %s\n%b\n' "$scale" "${variant#*|}" >"$file"
  read -r goals collisions < <(
    scripts/noise-seeds.sh -n "$count" -o "$out/$name" -- "$@" --noise "$file" |
      awk '$1 == "all" { print $2, $3 }'
  )
  printf '%-26s %20s %10s\n' "$name" "$goals" "$collisions"
done
