#!/usr/bin/env bash
# Installs the peer DEM codes used by `cargo xtask bench-peers` (Debian packages).
# Dev use only: never run in CI. Needs root (or sudo) and network access to the Debian mirror.
#   liggghts  LIGGGHTS-PUBLIC 3.8.0  (binary `liggghts`)
#   lammps    LAMMPS, GRANULAR package (binary `lmp`)
#   yade      YADE DEM (binary `yade`)
#   voro++    Voronoi library (YADE optional dependency)
#   openmpi-bin  `mpirun` for the 2-rank LIGGGHTS/LAMMPS runs
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update
$SUDO apt-get install -y liggghts lammps yade voro++ openmpi-bin
for b in liggghts lmp yade mpirun; do
  command -v "$b" >/dev/null || { echo "install-peers: $b not found after install" >&2; exit 1; }
done
echo "install-peers: ok"
