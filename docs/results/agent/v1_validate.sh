#!/bin/bash
# Regenerates docs/results/agent/v1_validation.json: the ProMP agent's hyperparameter variants
# on validation episodes of the v1 envs (seeds 50000+, 300 per release, disjoint from the test
# seeds 10000+ and 100+). Needs the demonstrations of docs/results/agent/v1/reproduce.sh
# (results/v1/demos_<env>). About 1-3 min per variant on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/../../.."
export MUJOCO_GL=egl OMP_NUM_THREADS=1
PY=${PY:-.venv/bin/python}
OUT=results/v1_validation
mkdir -p $OUT

variant() {  # variant NAME ENV 'model overrides as a YAML flow mapping body'
  local name=$1 env=$2 model=$3 d=$OUT/$1
  mkdir -p $d
  $PY - "$d/config.yaml" "$model" <<'PY'
import sys, yaml
base = yaml.safe_load(open("scripts/configs/promp.yaml"))
out, overrides = sys.argv[1], yaml.safe_load("{" + sys.argv[2] + "}")
cfg = {k: v for k, v in base.items() if k != "defaults"}
for v in cfg.values():
    v["model"] = {**v["model"], **overrides}
yaml.safe_dump(cfg, open(out, "w"))
PY
  $PY scripts/fit_promps.py results/v1/demos_$env --out $d/model.npz --config $d/config.yaml > $d/fit.log
  local id  # explicit v1 ids: the short names mean the latest version (v2 now)
  id=$([ "$env" = heights ] && echo icub_collab_env/Heights-v1 || echo icub_collab_env/FLT-v1)
  $PY scripts/evaluate.py --env $id --agent promp --model $d/model.npz --config $d/config.yaml \
      --episodes 300 --release 0.3,0.4 --seed 50000 --json $d/eval.json --no-progress > $d/eval.log 2>&1
}

variant h_m12_tnull_n1.0e-5 heights "n_basis: 12, noise_time_constant: null, noise: 1.0e-5"
variant h_m12_tnull_n1.0e-4 heights "n_basis: 12, noise_time_constant: null, noise: 1.0e-4"
variant h_m12_t0.1_n1.0e-5 heights "n_basis: 12, noise_time_constant: 0.1, noise: 1.0e-5"
variant h_m12_t0.1_n1.0e-4 heights "n_basis: 12, noise_time_constant: 0.1, noise: 1.0e-4"
variant h_m8_tnull_n1.0e-5 heights "n_basis: 8, noise_time_constant: null, noise: 1.0e-5"
variant h_m8_tnull_n1.0e-4 heights "n_basis: 8, noise_time_constant: null, noise: 1.0e-4"
variant h_m12_tnull_n3e-6 heights "n_basis: 12, noise_time_constant: null, noise: 3.0e-6"
variant h_m16_tnull_n1e-5 heights "n_basis: 16, noise_time_constant: null, noise: 1.0e-5"
variant h_m12_tnull_n1e-6 heights "n_basis: 12, noise_time_constant: null, noise: 1.0e-6"
variant f_m12_tnull_n1e-5 FLT "n_basis: 12, noise_time_constant: null, noise: 1.0e-5"
variant f_m12_tnull_n3e-6 FLT "n_basis: 12, noise_time_constant: null, noise: 3.0e-6"
variant f_m16_tnull_n1e-5 FLT "n_basis: 16, noise_time_constant: null, noise: 1.0e-5"
variant f_m12_tnull_n1e-6 FLT "n_basis: 12, noise_time_constant: null, noise: 1.0e-6"
variant f_m12_t0.1_n1e-5 FLT "n_basis: 12, noise_time_constant: 0.1, noise: 1.0e-5"
variant f_m12_t0.05_n1e-5 FLT "n_basis: 12, noise_time_constant: 0.05, noise: 1.0e-5"
variant f_m16_t0.05_n1e-6 FLT "n_basis: 16, noise_time_constant: 0.05, noise: 1.0e-6"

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
doc = "docs/results/agent/v1_validation.json"
data = json.load(open(doc))
data["rows"] = rows
json.dump(data, open(doc, "w"), indent=1)
print(f"wrote {len(rows)} rows to {doc}")
PY
