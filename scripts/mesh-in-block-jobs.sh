#!/usr/bin/env bash
# Meshes a molecule's surface in block jobs (`skinmesh blocks`): the plan, then the 8 rounds of
# jobs (a round's jobs at once, JOBS at a time, by xargs -P), then the merge. The same jobs may
# run on other machines sharing PLAN_DIR (one `skinmesh blocks job PLAN_DIR K` each, a
# round's jobs after the rounds before it, e.g. a Slurm job array per line of rounds.txt).
#
#   scripts/mesh-in-block-jobs.sh MOLECULE PLAN_DIR OUTPUT [plan options ...]
#   JOBS=4 SKINMESH=build/apps/skinmesh scripts/mesh-in-block-jobs.sh 1f2n.xyzr.gz plan 1f2n.pvtp --block-width 60
#
# The plan options are those of `skinmesh blocks plan` (--probe, --epsilon, --block-width, ...).
# Exit status: 0 when the mesh is written; else non-zero, with the failing step's error on stderr.
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 MOLECULE PLAN_DIR OUTPUT [plan options ...]" >&2
  exit 64
fi
molecule=$1 dir=$2 output=$3
shift 3
root="$(cd "$(dirname "$0")/.." && pwd)"
skinmesh=${SKINMESH:-$root/build/apps/skinmesh}
jobs=${JOBS:-$(nproc 2>/dev/null || echo 2)}

"$skinmesh" blocks plan "$molecule" "$dir" "$@" --quiet
round=0
while IFS= read -r ids; do
  if [ -n "$ids" ]; then
    echo "round $round: blocks $ids" >&2
    # Each job on one thread: the round's jobs share the cores.
    printf '%s\n' $ids | xargs -P "$jobs" -I{} "$skinmesh" blocks job "$dir" {} --threads 1 --quiet >/dev/null
  fi
  round=$((round + 1))
done < "$dir/rounds.txt"
"$skinmesh" blocks merge "$dir" -o "$output"
