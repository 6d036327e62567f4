#!/usr/bin/env bash
# The chapter-5 shape study at the dissertation's scale on a Slurm cluster: one array task per case.
#
#   aggpack study expand fixtures/examples/study/shape-full.toml -o shape-full.manifest.toml
#   sbatch --array=0-139 scripts/slurm-shape-study.sh shape-full.manifest.toml
#   # when the array is done (or to look at a partial one: add --partial)
#   aggpack study analyse shape-full.manifest.toml --plots shape-full.figures
#
# Each task runs the cases of its shard (`aggpack sweep run` reads SLURM_ARRAY_TASK_ID/COUNT, minus
# SLURM_ARRAY_TASK_MIN) and appends each finished case to its own JSON-lines file under the output folder; a
# task that is requeued or resubmitted skips the cases it already finished. With --array=0-139 and the 140-case
# manifest of shape-full.toml every task runs one case. The time and memory requests are the planning figures of
# docs/shape-study.md ("At the dissertation's scale") with a margin; adjust them for your CPUs.
#SBATCH --job-name=shape-study
#SBATCH --cpus-per-task=4
#SBATCH --mem=4G
#SBATCH --time=08:00:00
#SBATCH --requeue
set -euo pipefail
manifest=${1:?usage: sbatch --array=0-N scripts/slurm-shape-study.sh MANIFEST.toml [OUT_DIR]}
out=${2:-${manifest%.toml}.out}
threads=${SLURM_CPUS_PER_TASK:-1}
exec aggpack sweep run "$manifest" --out "$out" --threads "$threads"
