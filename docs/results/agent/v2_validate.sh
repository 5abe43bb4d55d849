#!/bin/bash
# Regenerates docs/results/agent/v2_validation.json: the ProMP agent's hyperparameter variants
# on validation episodes of the v2 envs (seeds 50000+, 300 per release, disjoint from the test
# seeds 10000+ and 100+). Demonstrations as in docs/results/agent/v2/reproduce.sh
# (collect_demos.py --per-task 30 --seed 0, into results/v2/demos_<task>). Choice: the highest
# mean success over the two releases per env; ties keep the v1 choice.
set -euo pipefail
cd "$(dirname "$0")/../../.."
export MUJOCO_GL=egl OMP_NUM_THREADS=1
PY=${PY:-.venv/bin/python}
OUT=results/v2_validation
mkdir -p $OUT
for t in heights FLT; do
  id=$([ $t = heights ] && echo icub_collab_env/Heights-v2 || echo icub_collab_env/FLT-v2)
  [ -f results/v2/demos_$t/run.json ] || \
    $PY scripts/collect_demos.py --env $id --per-task 30 --seed 0 --out results/v2/demos_$t --no-progress
done

variant() {  # variant NAME TASK ENV_ID 'model overrides as a YAML flow mapping body'
  local name=$1 task=$2 env=$3 model=$4 d=$OUT/$1
  mkdir -p $d
  [ -f $d/eval.json ] && return 0
  $PY - "$d/config.yaml" "$model" <<'PY'
import sys, yaml
base = yaml.safe_load(open("scripts/configs/promp.yaml"))
out, overrides = sys.argv[1], yaml.safe_load("{" + sys.argv[2] + "}")
cfg = {k: v for k, v in base.items() if k != "defaults"}
for k, v in cfg.items():
    v["model"] = {**v["model"], **overrides}
    if k in ("icub_collab_env/Heights-v2", "icub_collab_env/FLT-v2"):
        v["features"] = ["position"]  # these variants observe the hand position only
yaml.safe_dump(cfg, open(out, "w"))
PY
  $PY scripts/fit_promps.py results/v2/demos_$task --out $d/model.npz --config $d/config.yaml > $d/fit.log
  $PY scripts/evaluate.py --env $env --agent promp --model $d/model.npz --config $d/config.yaml \
      --episodes 300 --release 0.3,0.4 --seed 50000 --json $d/eval.json --no-progress > $d/eval.log 2>&1
}

H=icub_collab_env/Heights-v2
variant h_m12_n3e-6 heights $H "n_basis: 12, noise_time_constant: null, noise: 3.0e-6"
variant h_m12_n1e-5 heights $H "n_basis: 12, noise_time_constant: null, noise: 1.0e-5"
variant h_m12_n1e-6 heights $H "n_basis: 12, noise_time_constant: null, noise: 1.0e-6"
variant h_m16_n3e-6 heights $H "n_basis: 16, noise_time_constant: null, noise: 3.0e-6"
variant h_m8_n3e-6 heights $H "n_basis: 8, noise_time_constant: null, noise: 3.0e-6"
variant h_m16_n1e-5 heights $H "n_basis: 16, noise_time_constant: null, noise: 1.0e-5"
variant h_m20_n3e-6 heights $H "n_basis: 20, noise_time_constant: null, noise: 3.0e-6"
variant h_m24_n3e-6 heights $H "n_basis: 24, noise_time_constant: null, noise: 3.0e-6"
# the chosen heights model with the wrist wrench as well (as FLT-v1's revisited configuration)
d=$OUT/h_m20_n3e-6_wrench
if [ ! -f $d/eval.json ]; then
  mkdir -p $d
  $PY - "$d/config.yaml" <<'PY'
import sys, yaml
base = yaml.safe_load(open("scripts/configs/promp.yaml"))
cfg = {k: v for k, v in base.items() if k != "defaults"}
h = cfg["icub_collab_env/Heights-v2"]
h["features"] = ["position", "wrench"]
h["model"] = {**h["model"], "n_basis": 20,
              "noise": [3e-6, 3e-6, 3e-6, 3.0, 3.0, 3.0, 0.03, 0.03, 0.03]}
yaml.safe_dump(cfg, open(sys.argv[1], "w"))
PY
  $PY scripts/fit_promps.py results/v2/demos_heights --out $d/model.npz --config $d/config.yaml > $d/fit.log
  $PY scripts/evaluate.py --env $H --agent promp --model $d/model.npz --config $d/config.yaml \
      --episodes 300 --release 0.3,0.4 --seed 50000 --json $d/eval.json --no-progress > $d/eval.log 2>&1
fi
F=icub_collab_env/FLT-v2
variant f_m12_n1e-5 FLT $F "n_basis: 12, noise_time_constant: null, noise: 1.0e-5"
variant f_m12_n3e-6 FLT $F "n_basis: 12, noise_time_constant: null, noise: 3.0e-6"
variant f_m16_n1e-5 FLT $F "n_basis: 16, noise_time_constant: null, noise: 1.0e-5"

$PY - $OUT <<'PY'
import glob, json, os, sys
import yaml
out = sys.argv[1]
rows = []
for path in sorted(glob.glob(f"{out}/*/eval.json")):
    res = json.load(open(path))
    cfg = yaml.safe_load(open(os.path.join(os.path.dirname(path), "config.yaml")))
    model = cfg[res[0]["env"]]["model"]
    for r in res:
        rows.append({"variant": path.split("/")[-2], "env": r["env"], "release": r["release"],
                     "episodes": r["episodes"], "success_pct": r["success_pct"],
                     "goal_err_median_mm": r["goal_err_median_mm"],
                     "recognition_pct": r["recognition_pct"], "n_basis": model["n_basis"],
                     "noise": model["noise"], "noise_time_constant": model.get("noise_time_constant")})
best = {}
for r in rows:
    best.setdefault(r["env"], {}).setdefault(r["variant"], []).append(r["success_pct"])
# Position-only variants compete; the wrench variant (9 dimensions) is measured but excluded:
# it makes the main job (make demo, 10-minute budget) several times slower (1 episode/s against
# about 5 with the position alone, on a busier machine).
EXCLUDED = {"h_m20_n3e-6_wrench": "main job several times slower, past its 10-minute budget"}
chosen = {}
for env, variants in best.items():
    name = max(sorted(v for v in variants if v not in EXCLUDED),
               key=lambda v: (sum(variants[v]) / len(variants[v])))
    row = next(r for r in rows if r["variant"] == name)
    chosen[env] = {"variant": name, "n_basis": row["n_basis"], "noise": row["noise"],
                   "mean_success_pct": sum(variants[name]) / len(variants[name])}
doc = {"protocol": "ProMP agent, demonstrations results/v2/demos_<task> (collect_demos.py "
       "--per-task 30 --seed 0), validation episodes evaluate.py --episodes 300 --release 0.3,0.4 "
       "--seed 50000 (disjoint from the test seeds 10000+ and 100+); choice: highest mean "
       "success over the two releases per env among the position-only variants",
       "excluded": EXCLUDED, "chosen": chosen, "rows": rows}
json.dump(doc, open("docs/results/agent/v2_validation.json", "w"), indent=1)
print(json.dumps(chosen, indent=1))
PY
