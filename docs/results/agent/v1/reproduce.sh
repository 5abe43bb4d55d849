#!/bin/bash
# Regenerates docs/results/agent/v1 (copy results/v1/*.json there without the .episodes.json files); about 20 min on 2 cores.
# Final test evaluations on the v1 envs with the validation-chosen promp.yaml (seed 10000, 90 episodes).
set -e
cd "$(dirname "$0")/../../../.."
export MUJOCO_GL=egl OMP_NUM_THREADS=1
O=results/v1
for t in heights FLT; do .venv/bin/python scripts/collect_demos.py --env $t --per-task 30 --seed 0 --out $O/demos_$t --no-progress; done
.venv/bin/python scripts/collect_demos.py --env sorting --per-task 20 --seed 0 --out $O/demos_sorting --no-progress
for t in heights FLT sorting; do
  .venv/bin/python scripts/fit_promps.py $O/demos_$t --out $O/model_$t.npz
done
for t in heights FLT; do
  .venv/bin/python scripts/evaluate.py --env $t --agent all --model $O/model_$t.npz --episodes 90 \
     --release 0.2,0.3,0.4,0.5,0.6 --seed 10000 --json $O/eval_$t.json --no-progress
done
.venv/bin/python scripts/evaluate.py --env sorting --agent all --model $O/model_sorting.npz --episodes 60 \
     --release 0.3,0.4 --seed 10000 --json $O/eval_sorting.json --no-progress
# transfer: env (v1) ProMPs on the recorded people, and recorded ProMPs driving the agent in v1
for t in heights FLT; do
  .venv/bin/python scripts/evaluate.py --recordings ../shared/seed-data/$t --model $O/model_$t.npz --release 0.3,0.4 --json $O/transfer_$t.json --no-progress
  id=$([ $t = heights ] && echo icub_collab_env/Heights-v1 || echo icub_collab_env/FLT-v1)
  .venv/bin/python scripts/fit_promps.py ../shared/seed-data/$t --out $O/model_rec_$t.npz --env $id
  .venv/bin/python scripts/evaluate.py --env $t --agent promp --model $O/model_rec_$t.npz --episodes 45 --release 0.3,0.4 --seed 10000 --json $O/rec2env_$t.json --no-progress
done
# control: the transfer with the v0 noise (1e-5) instead of the v1 choice (3e-6)
.venv/bin/python scripts/fit_promps.py $O/demos_heights --out $O/model_heights_n1e5.npz --env icub_collab_env/Heights-v0
.venv/bin/python scripts/evaluate.py --recordings ../shared/seed-data/heights --model $O/model_heights_n1e5.npz --release 0.3,0.4 --json $O/transfer_heights_n1e5.json --no-progress
.venv/bin/python scripts/fit_promps.py ../shared/seed-data/heights --out $O/model_rec_heights_n1e5.npz --env icub_collab_env/Heights-v0
.venv/bin/python scripts/evaluate.py --env heights --agent promp --model $O/model_rec_heights_n1e5.npz --episodes 45 --release 0.3,0.4 --seed 10000 --json $O/rec2env_heights_n1e5.json --no-progress
echo final done
