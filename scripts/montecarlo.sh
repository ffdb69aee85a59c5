#!/usr/bin/env bash
# A Monte Carlo robustness campaign: N drawn trials (vehicle, sea, sensor noise, latency,
# start, cage), each flying ARC, LARC k = 1..K, RC and PID on the embedded runner, on local
# worker processes or a Dask cluster (--scheduler tcp://host:8786).
# Writes DIR/montecarlo.json, montecarlo.md, montecarlo.log and two PNG figures.
# Example: scripts/montecarlo.sh --trials 20 --seed 1 --iterations 3 --out runs/mc
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh" >&2
exec "$root/.venv/bin/larc_montecarlo" "$@"
