#!/bin/bash
# MAP-task against mixture-over-tasks prediction (seed_eval.py --prediction) on fresh simulated
# heights demonstrations (Heights-v3, 20 per target, seed 8000, never used before), with the
# declared v1-human configuration of docs/predictor.md (OU pool-cv, hyperparameters from
# results/i4v1/simdemos/heights: collect_demos.py --env icub_collab_env/Heights-v1 ... --seed
# 3000, see there).
# Writes docs/results/predictor/sim8000_heights_{map,mixture}.json; a few minutes per run (most
# of it the tuning on the seed-3000 demonstrations).
set -e
cd "$(dirname "$0")/../../.."
export MUJOCO_GL=egl MPLBACKEND=Agg OMP_NUM_THREADS=1
PY=${PY:-.venv/bin/python}
D=results/i4mix/sim_Heights-v3
[ -f $D/run.json ] || $PY scripts/collect_demos.py --env icub_collab_env/Heights-v3 --per-task 20 \
  --seed 8000 --wrench person --out $D --no-progress
for how in map mixture; do
  $PY scripts/seed_eval.py --data $D --hyper-from results/i4v1/simdemos/heights \
    --tau-grid 0.05,0.1,0.2 --methods pool-cv,2017 --inner-folds 3 --prediction $how \
    --observed 0.2,0.3,0.4,0.5 --json docs/results/predictor/sim8000_heights_$how.json
done
