#!/bin/bash
# Transfer check of one human calibration (docs/env.md): env ProMPs on the recorded people, and
# recorded ProMPs driving the agent in the env. Usage: docs/results/agent/transfer.sh v2|v3
# (writes results/<version>/; copy the JSON to docs/results/agent/<version>/). The models use
# the configuration the v1 check used (heights: the Heights-v1 section, M = 12, noise 3e-6;
# FLT: the defaults, M = 12, noise 1e-5, as in the FLT-v0 section), so that the checks differ
# only in the person. (The v0 check used the v0 sections: docs/results/agent/v0/transfer.sh.)
set -e
V=${1:?usage: transfer.sh VERSION (v2, v3)}
cd "$(dirname "$0")/../../.."
export MUJOCO_GL=egl OMP_NUM_THREADS=1
PY=${PY:-.venv/bin/python}
O=results/$V
mkdir -p $O
for t in heights FLT; do
  id=$([ $t = heights ] && echo icub_collab_env/Heights-$V || echo icub_collab_env/FLT-$V)
  [ -f $O/demos_$t/run.json ] || \
    $PY scripts/collect_demos.py --env $id --per-task 30 --seed 0 --out $O/demos_$t --no-progress
  cfg=$([ $t = heights ] && echo icub_collab_env/Heights-v1 || echo icub_collab_env/FLT-v0)
  $PY scripts/fit_promps.py $O/demos_$t --out $O/model_transfer_$t.npz --env $cfg
  $PY scripts/evaluate.py --recordings ../shared/seed-data/$t --model $O/model_transfer_$t.npz --release 0.3,0.4 --json $O/transfer_$t.json --no-progress
  $PY scripts/fit_promps.py ../shared/seed-data/$t --out $O/model_rec_$t.npz --env $cfg
  $PY scripts/evaluate.py --env $id --agent promp --model $O/model_rec_$t.npz --episodes 45 --release 0.3,0.4 --seed 10000 --json $O/rec2env_$t.json --no-progress
done
echo transfer done
