#!/bin/bash
# Transfer check of the v3 person (docs/env.md, "v3"): env (v3) ProMPs on the recorded people,
# and recorded ProMPs driving the agent in v3. The models use the configuration the v0 and v1
# checks used (heights: the Heights-v1 section, M = 12, noise 3e-6; FLT: the defaults, M = 12,
# noise 1e-5, as in the FLT-v0 section), so that the three checks differ only in the person.
set -e
cd "$(dirname "$0")/../../../.."
export MUJOCO_GL=egl OMP_NUM_THREADS=1
PY=${PY:-.venv/bin/python}
O=results/v3
mkdir -p $O
for t in heights FLT; do
  id=$([ $t = heights ] && echo icub_collab_env/Heights-v3 || echo icub_collab_env/FLT-v3)
  [ -f $O/demos_$t/run.json ] || \
    $PY scripts/collect_demos.py --env $id --per-task 30 --seed 0 --out $O/demos_$t --no-progress
  cfg=$([ $t = heights ] && echo icub_collab_env/Heights-v1 || echo icub_collab_env/FLT-v0)
  $PY scripts/fit_promps.py $O/demos_$t --out $O/model_transfer_$t.npz --env $cfg
  $PY scripts/evaluate.py --recordings ../shared/seed-data/$t --model $O/model_transfer_$t.npz --release 0.3,0.4 --json $O/transfer_$t.json --no-progress
  $PY scripts/fit_promps.py ../shared/seed-data/$t --out $O/model_rec_$t.npz --env $cfg
  $PY scripts/evaluate.py --env $id --agent promp --model $O/model_rec_$t.npz --episodes 45 --release 0.3,0.4 --seed 10000 --json $O/rec2env_$t.json --no-progress
done
echo transfer done
