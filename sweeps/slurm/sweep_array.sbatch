#!/bin/bash
# One sweep over N cluster nodes as a Slurm job array: task I computes shard I of N
# (roasweep run --shard I/N), a dependent job merges the N shard files into one results
# file equal to a single-machine run (docs/cluster.md).
#
# Submit (N = 8 shards, array indices 0..7), then the merge once every task succeeded:
#   N=8 CONFIG=sweeps/configs/fig5.toml OUT=results/fig5
#   jid=$(sbatch --parsable --array=0-$((N-1)) --export=ALL,N=$N,CONFIG=$CONFIG,OUT=$OUT \
#         sweeps/slurm/sweep_array.sbatch)
#   sbatch --dependency=afterok:$jid --wrap \
#     "roasweep merge $OUT.h5 $(for i in $(seq 0 $((N-1))); do printf '%s ' $OUT.shard$i-of-$N.h5; done)"
# A failed or killed task leaves its journal; resubmit only that index with the same
# settings (sbatch --array=3 ...): --resume completes the shard from the journal.
#SBATCH --job-name=roasweep-shard
#SBATCH --cpus-per-task=8
#SBATCH --time=02:00:00
#SBATCH --output=roasweep-shard-%A_%a.log
set -euo pipefail
: "${N:?set N, the number of shards (= the size of --array)}"
: "${CONFIG:?set CONFIG, the sweep config file}"
: "${OUT:?set OUT, the output path without .h5}"
I=${SLURM_ARRAY_TASK_ID:?run as a job array: sbatch --array=0-$((N-1))}
ROASWEEP=${ROASWEEP:-roasweep}
shard="$OUT.shard$I-of-$N.h5"
resume=()
# --resume completes an interrupted shard from its journal, and is a no-op for a finished one.
if [ -f "$shard.journal" ] || [ -f "$shard" ]; then resume=(--resume); fi
# Every task gets the slice k mod N == I of the points; threads = the CPUs Slurm gave us.
exec "$ROASWEEP" run "$CONFIG" --shard "$I/$N" --threads "${SLURM_CPUS_PER_TASK:-1}" \
  --progress-every 60 -o "$shard" "${resume[@]}"
