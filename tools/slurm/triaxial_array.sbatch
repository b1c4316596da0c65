#!/bin/bash
# Slurm job array: one `dem run` per scene file (the paper's parameter studies).
#   sbatch --array=0-11 tools/slurm/triaxial_array.sbatch scenes/triaxial/*.toml
# Each array task runs scene number SLURM_ARRAY_TASK_ID of the arguments with the cores Slurm
# gave it, into runs/<scene name>/. Adjust the resources to your cluster.
#SBATCH --job-name=triaxdem
#SBATCH --nodes=1
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=8
#SBATCH --time=04:00:00
#SBATCH --output=runs/slurm-%A_%a.out
set -euo pipefail
scenes=("$@")
if [ "${#scenes[@]}" -eq 0 ]; then echo "usage: sbatch --array=0-N $0 SCENE..." >&2; exit 2; fi
scene=${scenes[$SLURM_ARRAY_TASK_ID]}
name=$(basename "$scene" .toml)
mkdir -p runs
export OMP_PROC_BIND=close OMP_PLACES=cores
srun build/bin/dem run "$scene" --out "runs/$name" --threads "${SLURM_CPUS_PER_TASK:-1}"
