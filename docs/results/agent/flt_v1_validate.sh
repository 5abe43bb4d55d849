#!/bin/bash
# Regenerates docs/results/agent/flt_v1_validation.json: ProMP-agent variants on VALIDATION
# episodes of FLT-v1 (seeds 50000-50299, 300 per release 0.2-0.6; robustness checks on seeds
# 50300-50599 and on demonstrations of seed 1000), never on the test seeds 10000+ / 100+.
# 1. screening: recognition at the release replayed offline on the recorded guided phases
#    (flt_v1_screen.py; on FLT-v1 success = recognition for the ProMP agent), ~20 s per
#    position-only variant, ~90 s with the wrench;
# 2. confirmation: full episodes (scripts/evaluate.py) for the current configuration (with
#    nearest and the true-duration ceiling) and the shortlisted variants.
# About 45 min on 2 shared cores.
set -euo pipefail
cd "$(dirname "$0")/../../.."
export MUJOCO_GL=egl OMP_NUM_THREADS=1
PY=${PY:-.venv/bin/python}
D=docs/results/agent
O=results/flt_v1
mkdir -p $O
$PY scripts/collect_demos.py --env icub_collab_env/FLT-v1 --per-task 30 --seed 0 --out $O/demos --no-progress
$PY scripts/collect_demos.py --env icub_collab_env/FLT-v1 --per-task 30 --seed 1000 --out $O/demos_s1000 --no-progress

# 1. screening
for v in variants_model variants_model2 variants_model3 variants_check2; do
  $PY -W ignore $D/flt_v1_screen.py $O/demos $D/flt_v1/$v.json --out $O/screen.json
done
for v in variants_check variants_check2 variants_check3; do
  $PY -W ignore $D/flt_v1_screen.py $O/demos_s1000 $D/flt_v1/$v.json --out $O/screen_demos1000.json
  $PY -W ignore $D/flt_v1_screen.py $O/demos $D/flt_v1/$v.json --seed 50300 \
      --cache $O/val_blocks_50300.pkl --out $O/screen_seed50300.json
done
# failure analysis of the current configuration (per failing episode: posterior, durations)
$PY scripts/fit_promps.py $O/demos --out $O/model_base.npz
$PY -W ignore $D/flt_v1_diagnose.py $O/model_base.npz --out $O/diag_base.json > $O/diag_base.txt

# 2. confirmation with full episodes
$PY -W ignore scripts/evaluate.py --env icub_collab_env/FLT-v1 --agent promp,nearest,promp_true_duration \
    --model $O/model_base.npz --episodes 300 --release 0.2,0.3,0.4,0.5,0.6 --seed 50000 \
    --json $O/base_val.json --no-progress
confirm() {  # confirm NAME 'python dict of model overrides' 'features list'
  local name=$1 d=$O/confirm_$1
  mkdir -p $d
  $PY - "$d/config.yaml" "$2" "$3" <<'PY'
import ast, sys, yaml
env = "icub_collab_env/FLT-v1"
base = yaml.safe_load(open("scripts/configs/promp.yaml"))[env]
base["model"] = {**base["model"], **ast.literal_eval(sys.argv[2])}
base["features"] = ast.literal_eval(sys.argv[3])
yaml.safe_dump({env: base}, open(sys.argv[1], "w"))
PY
  $PY scripts/fit_promps.py $O/demos --out $d/model.npz --config $d/config.yaml
  $PY -W ignore scripts/evaluate.py --env icub_collab_env/FLT-v1 --agent promp --model $d/model.npz \
      --config $d/config.yaml --episodes 300 --release 0.2,0.3,0.4,0.5,0.6 --seed 50000 \
      --json $d/eval.json --no-progress
}
confirm onset0.003_arrival0.01 "{'onset_threshold': 0.003, 'arrival_threshold': 0.01}" "['position']"
confirm onset0.003_arrival0.01_wrench_f3 \
    "{'onset_threshold': 0.003, 'arrival_threshold': 0.01, 'noise': [1e-5, 1e-5, 1e-5, 3.0, 3.0, 3.0, 0.03, 0.03, 0.03]}" \
    "['position', 'wrench']"

$PY $D/flt_v1_table.py
