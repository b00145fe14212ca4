#!/bin/bash
# Run a rubble campaign on a Slurm cluster with the MPI backend.
#   sbatch docs/slurm/rubble-campaign.sbatch campaigns/ballouz2014.yaml study.sqlite
# One MPI task per case slot plus one for the coordinator (rank 0, which owns the database and runs no
# case); each worker task runs one `rubble solve` at a time with --cpus-per-task threads.
# Resubmitting the same command resumes: finished cases are skipped, interrupted ones re-run.
#SBATCH --job-name=rubble-campaign
#SBATCH --nodes=2
#SBATCH --ntasks=9                # 1 coordinator + 8 workers
#SBATCH --cpus-per-task=4         # solver threads per case
#SBATCH --time=24:00:00
#SBATCH --output=rubble-campaign-%j.log
#SBATCH --signal=B:TERM@120       # ask for a clean stop 2 min before the time limit
set -euo pipefail

campaign=${1:?usage: sbatch rubble-campaign.sbatch CAMPAIGN.yaml [DB]}
db=${2:-results.sqlite}           # must be on a shared file system (case directories are created beside it)

# The database is written by rank 0 only; put it on a file system with working POSIX locks (not all NFS
# setups have them: then keep it on the coordinator node's local disk and copy it back at the end).
srun --mpi=pmix --cpu-bind=cores \
  rubble run "$campaign" --backend mpi --threads-per-job "${SLURM_CPUS_PER_TASK}" --db "$db" &
wait $!
rubble status --db "$db"
