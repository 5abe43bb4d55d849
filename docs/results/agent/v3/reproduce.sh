#!/bin/bash
# Regenerates docs/results/agent/v3 (copy results/v3/eval*.json and *.config.json there, without
# the .episodes.json files); about 25 min on 2 cores. Final test evaluations on the v3 envs
# (the v2 person within the recorded ranges) with the promp.yaml v3 sections, which carry the
# v2 validation choices over (seed 10000, 90 episodes, as on v2). Sorting-v3 (the v2 person, no
# sorting person was recorded) is docs/results/agent/v3/reproduce_sorting.sh; the transfer check
# is docs/results/agent/v3/transfer.sh.
set -e
cd "$(dirname "$0")/../../../.."
export MUJOCO_GL=egl OMP_NUM_THREADS=1
PY=${PY:-.venv/bin/python}
O=results/v3
mkdir -p $O
H=icub_collab_env/Heights-v3 F=icub_collab_env/FLT-v3
[ -f $O/demos_heights/run.json ] || $PY scripts/collect_demos.py --env $H --per-task 30 --seed 0 --out $O/demos_heights --no-progress
[ -f $O/demos_FLT/run.json ] || $PY scripts/collect_demos.py --env $F --per-task 30 --seed 0 --out $O/demos_FLT --no-progress
for t in heights FLT; do
  $PY scripts/fit_promps.py $O/demos_$t --out $O/model_$t.npz
done
$PY scripts/evaluate.py --env $H --agent all --model $O/model_heights.npz --episodes 90 \
   --release 0.2,0.3,0.4,0.5,0.6 --seed 10000 --json $O/eval_heights.json --no-progress
$PY scripts/evaluate.py --env $F --agent all --model $O/model_FLT.npz --episodes 90 \
   --release 0.2,0.3,0.4,0.5,0.6 --seed 10000 --json $O/eval_FLT.json --no-progress
# 300 episodes (fifth session; the first 90 are the runs above): about 16 min (heights) and
# 9 min (FLT), run side by side
$PY scripts/evaluate.py --env $H --agent all --model $O/model_heights.npz --episodes 300 \
   --release 0.2,0.3,0.4,0.5,0.6 --seed 10000 --json $O/eval300_heights.json --no-progress
$PY scripts/evaluate.py --env $F --agent all --model $O/model_FLT.npz --episodes 300 \
   --release 0.2,0.3,0.4,0.5,0.6 --seed 10000 --json $O/eval300_FLT.json --no-progress
echo final done
