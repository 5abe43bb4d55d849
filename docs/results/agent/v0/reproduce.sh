#!/bin/bash
# Regenerates the v0 rows of docs/agent.md ("v0 envs", "Sorting") and the README: 30 demonstrations per
# target (seed 0), 90 test episodes per agent and release fraction (seeds 10000+), the
# promp.yaml v0 sections. Copy results/v0/eval_*.json and *.config.json here afterwards
# (without the .episodes.json files). About 15 min on 2 cores.
set -e
cd "$(dirname "$0")/../../../.."
export MUJOCO_GL=egl OMP_NUM_THREADS=1
PY=${PY:-.venv/bin/python}
O=results/v0
mkdir -p $O
for t in Heights FLT; do
  E=icub_collab_env/$t-v0
  [ -f $O/demos_$t/run.json ] || $PY scripts/collect_demos.py --env $E --per-task 30 --seed 0 \
    --out $O/demos_$t --no-progress
  $PY scripts/fit_promps.py $O/demos_$t --env $E --out $O/model_$t.npz
  $PY scripts/evaluate.py --env $E --agent all --model $O/model_$t.npz --episodes 90 \
    --release 0.2,0.3,0.4,0.5,0.6 --seed 10000 --json $O/eval_$t.json --no-progress
done
# Sorting-v0 (docs/agent.md, "Sorting"): 20 demonstrations per bin, 60 episodes, 30 / 40 %
E=icub_collab_env/Sorting-v0
[ -f $O/demos_sorting/run.json ] || $PY scripts/collect_demos.py --env $E --per-task 20 --seed 0 \
  --out $O/demos_sorting --no-progress
$PY scripts/fit_promps.py $O/demos_sorting --env $E --out $O/model_sorting.npz
$PY scripts/evaluate.py --env $E --agent all --model $O/model_sorting.npz --episodes 60 \
  --release 0.3,0.4 --seed 10000 --json $O/eval_sorting.json --no-progress
echo v0 done
