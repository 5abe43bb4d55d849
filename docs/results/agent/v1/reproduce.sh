#!/bin/bash
# Regenerates docs/results/agent/v1 (copy results/v1/*.json there without the .episodes.json files); about 20 min on 2 cores.
# Final test evaluations on the v1 envs with the validation-chosen promp.yaml (seed 10000, 90 episodes).
set -e
cd "$(dirname "$0")/../../../.."
export MUJOCO_GL=egl OMP_NUM_THREADS=1
O=results/v1
# explicit v1 ids: the short names heights / FLT / sorting mean the latest version (v2 now)
V1() { case $1 in heights) echo icub_collab_env/Heights-v1;; FLT) echo icub_collab_env/FLT-v1;; sorting) echo icub_collab_env/Sorting-v1;; esac; }
for t in heights FLT; do .venv/bin/python scripts/collect_demos.py --env $(V1 $t) --per-task 30 --seed 0 --out $O/demos_$t --no-progress; done
.venv/bin/python scripts/collect_demos.py --env $(V1 sorting) --per-task 20 --seed 0 --out $O/demos_sorting --no-progress
for t in heights FLT sorting; do
  .venv/bin/python scripts/fit_promps.py $O/demos_$t --out $O/model_$t.npz
done
for t in heights FLT; do
  .venv/bin/python scripts/evaluate.py --env $(V1 $t) --agent all --model $O/model_$t.npz --episodes 90 \
     --release 0.2,0.3,0.4,0.5,0.6 --seed 10000 --json $O/eval_$t.json --no-progress
done
.venv/bin/python scripts/evaluate.py --env $(V1 sorting) --agent all --model $O/model_sorting.npz --episodes 60 \
     --release 0.3,0.4 --seed 10000 --json $O/eval_sorting.json --no-progress
# transfer: env (v1) ProMPs on the recorded people, and recorded ProMPs driving the agent in v1
# Both directions use the position-only configuration of the first v1 run: the Heights-v1
# section, and for FLT the FLT-v0 section (the FLT-v1 section of then). The revisited FLT-v1
# section adds the wrench, which the recordings carry only as Gazebo's noisy estimate: with
# it the FLT figures fall to 36.7 / 48.3 % (env ProMPs on the recordings) and 66.7 / 51.1 %
# (recorded ProMPs in the env), against 70.0 / 81.7 and 97.8 / 86.7 % (eighth session).
for t in heights FLT; do
  id=$([ $t = heights ] && echo icub_collab_env/Heights-v1 || echo icub_collab_env/FLT-v1)
  cfg=$([ $t = heights ] && echo icub_collab_env/Heights-v1 || echo icub_collab_env/FLT-v0)
  .venv/bin/python scripts/fit_promps.py $O/demos_$t --out $O/model_transfer_$t.npz --env $cfg
  .venv/bin/python scripts/evaluate.py --recordings ../shared/seed-data/$t --model $O/model_transfer_$t.npz --release 0.3,0.4 --json $O/transfer_$t.json --no-progress
  .venv/bin/python scripts/fit_promps.py ../shared/seed-data/$t --out $O/model_rec_$t.npz --env $cfg
  .venv/bin/python scripts/evaluate.py --env $id --agent promp --model $O/model_rec_$t.npz --episodes 45 --release 0.3,0.4 --seed 10000 --json $O/rec2env_$t.json --no-progress
done
# control: the transfer with the v0 noise (1e-5) instead of the v1 choice (3e-6)
.venv/bin/python scripts/fit_promps.py $O/demos_heights --out $O/model_heights_n1e5.npz --env icub_collab_env/Heights-v0
.venv/bin/python scripts/evaluate.py --recordings ../shared/seed-data/heights --model $O/model_heights_n1e5.npz --release 0.3,0.4 --json $O/transfer_heights_n1e5.json --no-progress
.venv/bin/python scripts/fit_promps.py ../shared/seed-data/heights --out $O/model_rec_heights_n1e5.npz --env icub_collab_env/Heights-v0
.venv/bin/python scripts/evaluate.py --env $(V1 heights) --agent promp --model $O/model_rec_heights_n1e5.npz --episodes 45 --release 0.3,0.4 --seed 10000 --json $O/rec2env_heights_n1e5.json --no-progress
# the true-duration reference on FLT-v1 again, after its arrival-threshold fix (its rows in
# eval_FLT.json are these)
.venv/bin/python scripts/evaluate.py --env icub_collab_env/FLT-v1 --agent promp_true_duration --model $O/model_FLT.npz \
   --episodes 90 --release 0.2,0.3,0.4,0.5,0.6 --seed 10000 --json $O/eval_FLT_true_duration.json --no-progress
echo final done
