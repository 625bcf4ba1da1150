#!/bin/bash
# One resumable shard of an omnisynth table per array task.
#   sbatch --array=0-15 --export=ALL,SHARDS=16,OUT_DIR=/scratch/omnisynth deploy/slurm/build-table.sbatch
# then, when every task has finished:
#   sbatch --dependency=afterok:<jobid> --export=ALL,SHARDS=16,OUT_DIR=/scratch/omnisynth deploy/slurm/merge.sbatch
# --requeue: a pre-empted or failed node's task runs again and continues its
# shard from its last checkpoint (build-shard.sh passes --resume).
#SBATCH --job-name=omnisynth-shard
#SBATCH --cpus-per-task=16
#SBATCH --mem=4G
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=omnisynth-shard-%A_%a.log
set -euo pipefail
exec "${SLURM_SUBMIT_DIR:-.}/deploy/build-shard.sh"
