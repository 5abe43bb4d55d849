#!/bin/bash
# Regenerates docs/results/agent/v3/eval_sorting.json and .config.json (copy them from
# results/v3, without the .episodes.json file): the sorting evaluation of
# docs/results/agent/v2/reproduce.sh on Sorting-v3 (the orientation reference projected back
# onto its 0.5 rad band instead of locked outside it; the v2 person), with the same commands
# and the promp.yaml Sorting-v3 section (the sorting configuration, unchanged). A few minutes on
# 2 shared cores.
set -e
cd "$(dirname "$0")/../../../.."
export MUJOCO_GL=egl OMP_NUM_THREADS=1
PY=${PY:-.venv/bin/python}
O=results/v3
mkdir -p $O
S=icub_collab_env/Sorting-v3
[ -f $O/demos_sorting/run.json ] || $PY scripts/collect_demos.py --env $S --per-task 20 --seed 0 --out $O/demos_sorting --no-progress
$PY scripts/fit_promps.py $O/demos_sorting --out $O/model_sorting.npz
$PY scripts/evaluate.py --env $S --agent all --model $O/model_sorting.npz --episodes 60 \
   --release 0.3,0.4 --seed 10000 --json $O/eval_sorting.json --no-progress
echo final done
