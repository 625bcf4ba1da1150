#!/bin/bash
# Merge the shards of deploy/slurm/build-table.sbatch (see there).
#SBATCH --job-name=omnisynth-merge
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --output=omnisynth-merge-%j.log
set -euo pipefail
exec "${SLURM_SUBMIT_DIR:-.}/deploy/merge.sh"
