#!/bin/bash
# Example Slurm batch script: one MPI task per GPU, every task runs cases from
# the shared queue (largest cost first); rank 0 also gathers sweep.nc at the end.
#
#   sbatch jobs/slurm_example.sh                      # the 3D reference sweep
#   JOB=jobs/kobayashi_2d.toml sbatch jobs/slurm_example.sh
#
# Rerunning the same script into the same --out folder resumes: finished cases
# are skipped, interrupted ones continue from their last checkpoint.
#SBATCH --job-name=sweepmps
#SBATCH --nodes=1
#SBATCH --ntasks-per-node=4          # = GPUs per node
#SBATCH --gpus-per-node=4
#SBATCH --cpus-per-task=4
#SBATCH --time=12:00:00
#SBATCH --output=sweepmps-%j.log

set -euo pipefail
JOB=${JOB:-jobs/kobayashi.toml}
OUT=${OUT:-runs/$(basename "$JOB" .toml)}

# module load cuda ...                  # site specific
# source .venv/bin/activate             # a venv with: pip install -e '.[mpi,gpu]'

export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
# Each task sees every GPU of its node and takes the one of its node-local rank
# (local_rank % visible GPUs).  Do not bind GPUs per task here (e.g. with
# --gpus-per-task), or every task would see one GPU as device 0 -- which also works.
# The case counter is an MPI one-sided Fetch_and_op on rank 0; across several
# nodes MPICH may need an asynchronous progress thread if a queue fetch stalls:
# export MPICH_ASYNC_PROGRESS=1     # (costs one spinning core per task)

srun --ntasks-per-node="${SLURM_NTASKS_PER_NODE:-4}" --mpi=pmi2 \
    sweepmps run "$JOB" --out "$OUT" --backend auto

# Afterwards (any time, also while running): sweepmps gather "$OUT"; sweepmps analyze "$OUT"
