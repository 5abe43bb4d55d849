#!/bin/bash
# Transfer check of the v0 person (docs/agent.md, "Transfer check"), with the v0 sections of
# promp.yaml as the first session ran it (docs/results/agent/transfer.sh uses the Heights-v1
# section for the later persons). Needs the models of docs/results/agent/v0/reproduce.sh; copy
# results/v0/{transfer,rec2env}_*.json (and the .config.json) here afterwards. About 2 min.
set -e
cd "$(dirname "$0")/../../../.."
export MUJOCO_GL=egl OMP_NUM_THREADS=1
PY=${PY:-.venv/bin/python}
O=results/v0
for t in Heights FLT; do
  lt=$([ $t = Heights ] && echo heights || echo FLT)
  $PY scripts/evaluate.py --recordings ../shared/seed-data/$lt --model $O/model_$t.npz \
    --release 0.3,0.4 --json $O/transfer_$lt.json --no-progress
  $PY scripts/fit_promps.py ../shared/seed-data/$lt --out $O/model_rec_$lt.npz --env icub_collab_env/$t-v0
  $PY scripts/evaluate.py --env icub_collab_env/$t-v0 --agent promp --model $O/model_rec_$lt.npz \
    --episodes 45 --release 0.3,0.4 --seed 10000 --json $O/rec2env_$lt.json --no-progress
done
echo v0 transfer done
