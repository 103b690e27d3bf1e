#!/bin/bash
# A SLURM job array running one sweep in shards (README "Sweeps at scale"):
#   jid=$(sbatch --parsable scripts/slurm-sweep.sh)
#   sbatch --dependency=afterok:$jid --wrap 'build/granrheo merge --dir runs/all runs/shard*'
# Every task must get the same options (merge compares the plans).
#SBATCH --job-name=granrheo-sweep
#SBATCH --array=1-8                 # shard i of 8 = $SLURM_ARRAY_TASK_ID
#SBATCH --cpus-per-task=4
#SBATCH --time=24:00:00
set -euo pipefail
n=8
build/granrheo sweep --I 0.005,0.01,0.03,0.1,0.3 --C 0,1,2,5,10 --K 1e-5,1e-4,1e-3 --seeds 1,2 \
    --grains 10000 --strain 15 --threads 1 --jobs "$SLURM_CPUS_PER_TASK" \
    --shard "$SLURM_ARRAY_TASK_ID/$n" --dir "runs/shard$SLURM_ARRAY_TASK_ID"
