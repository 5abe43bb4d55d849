#!/bin/bash
# Regenerates docs/results/agent/v2 (copy results/v2/eval_*.json and *.config.json there, without
# the .episodes.json files); about 30 min on 2 cores. Final test evaluations on the v2 envs with
# the validation-chosen promp.yaml (docs/results/agent/v2_validation.json; seed 10000, 90
# episodes). The transfer check is docs/results/agent/v2/transfer.sh.
set -e
cd "$(dirname "$0")/../../../.."
export MUJOCO_GL=egl OMP_NUM_THREADS=1
PY=${PY:-.venv/bin/python}
O=results/v2
mkdir -p $O
H=icub_collab_env/Heights-v2 F=icub_collab_env/FLT-v2 S=icub_collab_env/Sorting-v2
[ -f $O/demos_heights/run.json ] || $PY scripts/collect_demos.py --env $H --per-task 30 --seed 0 --out $O/demos_heights --no-progress
[ -f $O/demos_FLT/run.json ] || $PY scripts/collect_demos.py --env $F --per-task 30 --seed 0 --out $O/demos_FLT --no-progress
[ -f $O/demos_sorting/run.json ] || $PY scripts/collect_demos.py --env $S --per-task 20 --seed 0 --out $O/demos_sorting --no-progress
for t in heights FLT sorting; do
  $PY scripts/fit_promps.py $O/demos_$t --out $O/model_$t.npz
done
$PY scripts/evaluate.py --env $H --agent all --model $O/model_heights.npz --episodes 90 \
   --release 0.2,0.3,0.4,0.5,0.6 --seed 10000 --json $O/eval_heights.json --no-progress
$PY scripts/evaluate.py --env $F --agent all --model $O/model_FLT.npz --episodes 90 \
   --release 0.2,0.3,0.4,0.5,0.6 --seed 10000 --json $O/eval_FLT.json --no-progress
$PY scripts/evaluate.py --env $S --agent all --model $O/model_sorting.npz --episodes 60 \
   --release 0.3,0.4 --seed 10000 --json $O/eval_sorting.json --no-progress
echo final done
