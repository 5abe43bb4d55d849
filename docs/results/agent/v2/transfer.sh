#!/bin/bash
# transfer check of the v2 person: env (v2) ProMPs on the recorded people, recorded ProMPs in v2
set -e
cd "$(dirname "$0")/../../../.."
export MUJOCO_GL=egl OMP_NUM_THREADS=1
PY=.venv/bin/python
O=results/v2
mkdir -p $O
for t in heights FLT; do
  id=$([ $t = heights ] && echo icub_collab_env/Heights-v2 || echo icub_collab_env/FLT-v2)
  $PY scripts/collect_demos.py --env $id --per-task 30 --seed 0 --out $O/demos_$t --no-progress
  $PY scripts/fit_promps.py $O/demos_$t --out $O/model_$t.npz
  $PY scripts/evaluate.py --recordings ../shared/seed-data/$t --model $O/model_$t.npz --release 0.3,0.4 --json $O/transfer_$t.json --no-progress
  $PY scripts/fit_promps.py ../shared/seed-data/$t --out $O/model_rec_$t.npz --env $id
  $PY scripts/evaluate.py --env $id --agent promp --model $O/model_rec_$t.npz --episodes 45 --release 0.3,0.4 --seed 10000 --json $O/rec2env_$t.json --no-progress
done
echo transfer done
