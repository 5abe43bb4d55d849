#!/bin/bash
# Regenerates every committed issue-6 result on icub_collab_env/Heights-v0, one process at a
# time (about 90 minutes on the 2-core development machine, plus about 2.5 hours for the
# aimed-budget runs, 2.5 hours for RecurrentPPO at 10^6 steps and 3 hours for the bounds at
# their aimed budgets). The tables and figures alone are
# regenerated from the committed JSONs in seconds by `python scripts/compare.py`.
set -euo pipefail
cd "$(dirname "$0")/../../.."
export MUJOCO_GL=egl
PY=${PY:-.venv/bin/python}
ENV=icub_collab_env/Heights-v0
R=docs/results/rl/Heights-v0
P=runs/promp
mkdir -p "$P" "$R/promp"

# ProMP agent and the reference agents: 20 demonstrations per target, the evaluate.py episodes.
$PY scripts/collect_demos.py --env $ENV --per-task 20 --seed 0 --out $P/demos_heights --no-progress
$PY scripts/fit_promps.py $P/demos_heights --out $P/model_heights.npz
$PY scripts/evaluate.py --env $ENV --agent all --model $P/model_heights.npz \
    --episodes 30 --release 0.2,0.3,0.4,0.5,0.6 --seed 100 --json $R/promp/eval.json --no-progress
$PY scripts/compare.py --record-promp-cost $P/demos_heights $P/model_heights.npz
cp $P/model_heights.npz $P/model_heights.json $R/promp/
cp $P/demos_heights/run.json $R/promp/demos_run.json

# RL baselines: the budgets of this session (docs/rl.md), evaluated on the same episodes.
for s in 0 1 2; do
  for spec in "ppo 500000" "ppo_nohist 500000" "sac 40000" "recurrent_ppo 150000" "sac_her 40000"; do
    set -- $spec
    $PY scripts/train_rl.py --algo "$1" --env $ENV --timesteps "$2" --seed $s \
        --out $R/$1/seed$s --eval-episodes 30 --no-progress
  done
done

# Budget check: SAC + history at 1e5 steps (seeds 0 and 1).
for s in 0 1; do
  $PY scripts/train_rl.py --algo sac --env $ENV --timesteps 100000 --seed $s \
      --out "$R/sac@100000/seed$s" --eval-episodes 30 --no-progress
done

# The budgets issue 6 aims at: SAC + history 2x10^5 steps and PPO + history 10^6 steps, 3 seeds
# each (about 18 and 20-30 minutes per seed on this machine).
for s in 0 1 2; do
  $PY scripts/train_rl.py --algo sac --env $ENV --timesteps 200000 --seed $s \
      --out "$R/sac@200000/seed$s" --eval-episodes 30 --no-progress
  $PY scripts/train_rl.py --algo ppo --env $ENV --timesteps 1000000 --seed $s \
      --out "$R/ppo@1000000/seed$s" --eval-episodes 30 --no-progress
done

# RecurrentPPO at the PPO budget, 10^6 steps per seed (third session; 40-58 min per seed on the
# shared cores).
for s in 0 1 2; do
  $PY scripts/train_rl.py --algo recurrent_ppo --env $ENV --timesteps 1000000 --seed $s \
      --out "$R/recurrent_ppo@1000000/seed$s" --eval-episodes 30 --no-progress
done

# The lower and upper bounds at the aimed budgets (fourth session): PPO without history at 10^6
# steps and SAC + HER at 2x10^5 steps per seed (16-30 and 35-45 min per seed on the shared
# cores).
for s in 0 1 2; do
  $PY scripts/train_rl.py --algo ppo_nohist --env $ENV --timesteps 1000000 --seed $s \
      --out "$R/ppo_nohist@1000000/seed$s" --eval-episodes 30 --no-progress
  $PY scripts/train_rl.py --algo sac_her --env $ENV --timesteps 200000 --seed $s \
      --out "$R/sac_her@200000/seed$s" --eval-episodes 30 --no-progress
done

$PY scripts/compare.py

# FLT-v0 (started in the second session): the ProMP agent and references on the same 30 episodes
# per release, and SAC + history at 10^5 steps (3 seeds); `compare.py --env` writes its page.
E=icub_collab_env/FLT-v0
RF=docs/results/rl/FLT-v0
mkdir -p runs/promp_flt "$RF/promp"
$PY scripts/collect_demos.py --env $E --per-task 20 --seed 0 --out runs/promp_flt/demos_FLT --no-progress
$PY scripts/fit_promps.py runs/promp_flt/demos_FLT --out runs/promp_flt/model_FLT.npz
$PY scripts/evaluate.py --env $E --agent all --model runs/promp_flt/model_FLT.npz \
    --episodes 30 --release 0.2,0.3,0.4,0.5,0.6 --seed 100 --json $RF/promp/eval.json --no-progress
$PY scripts/compare.py --env $E --record-promp-cost runs/promp_flt/demos_FLT runs/promp_flt/model_FLT.npz
for s in 0 1 2; do
  $PY scripts/train_rl.py --algo sac --env $E --timesteps 100000 --seed $s \
      --out "$RF/sac@100000/seed$s" --eval-episodes 30 --no-progress
  $PY scripts/train_rl.py --algo ppo --env $E --timesteps 500000 --seed $s \
      --out "$RF/ppo/seed$s" --eval-episodes 30 --no-progress
done
$PY scripts/compare.py --env $E --out docs/results_FLT.md --assets assets/FLT
