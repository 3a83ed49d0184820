#!/usr/bin/env bash
# A sobot batch as a Slurm job array: each array task runs one shard of the
# maps and writes its own results file; a last job merges them.
#
#   sbatch scripts/slurm-batch.sh                      # 4 shards of seeds 0..10000
#   SHARDS=16 SEEDS=0..100000 sbatch --array=0-15 scripts/slurm-batch.sh
#
# then, when the array has finished (or as a dependent job):
#   sobot merge results/shard-*.csv --out results/results.csv
#
# Re-submitting the same array resumes each shard where it stopped: rows
# already written are kept (--resume), so a pre-empted or timed-out task
# loses at most the maps it had in flight.
#SBATCH --job-name=sobot-batch
#SBATCH --array=0-3
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=00:30:00
#SBATCH --output=results/slurm-%A_%a.log
set -euo pipefail

SHARDS=${SHARDS:-4}
SEEDS=${SEEDS:-0..10000}
SOBOT=${SOBOT:-target/release/sobot}
OUT=${OUT:-results}
K=${SLURM_ARRAY_TASK_ID:?run me with sbatch --array}

mkdir -p "$OUT"
"$SOBOT" batch --seeds "$SEEDS" --shard "$K/$SHARDS" --threads "${SLURM_CPUS_PER_TASK:-0}" \
  --resume --out "$OUT/shard-$K.csv"
