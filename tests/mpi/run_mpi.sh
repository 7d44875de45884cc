#!/usr/bin/env bash
# Runs a command as an MPI job on this machine's loopback, as the `mpi` ctest label does:
#   tests/mpi/run_mpi.sh N COMMAND ARGS...
# --oversubscribe: more ranks than this machine's 2 cores are allowed; --allow-run-as-root where
# the tests run as root (CI containers); PoCL limited to one thread per rank
# (POCL_MAX_PTHREAD_COUNT=1), so 2 ranks use the 2 cores as one process with 2 threads would.
set -euo pipefail
n=$1
shift
root=()
[[ $(id -u) -eq 0 ]] && root=(--allow-run-as-root)
env=(-x POCL_MAX_PTHREAD_COUNT=1)
[[ -n "${GESTURECL_DEVICE:-}" ]] && env+=(-x GESTURECL_DEVICE)
exec mpirun --oversubscribe "${root[@]}" -np "$n" "${env[@]}" "$@"
