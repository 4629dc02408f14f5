"""A one-off trial (issue 25, session 21): re-fly the tied best checks of a finished run on the
validation conditions with more episodes (env seeds 6,000,000+), and rank them by pooled failures,
then pooled violations, then the run's own key. Usage: python runoff_trial.py RUN_PARENT K N."""
import glob, json, sys, time
sys.path.insert(0, '.')
from callbacks.selection import selection_key
from hgg.evaluation import fly_episodes, build_controller
from hgg.model.episode_summary import summarise_episodes

VAL = ["Val-Range7000", "Val-PV7", "Val-Divert0.7-600", "Val-Range6750", "Val-Range6750-PV7"]
K, N, SEED = int(sys.argv[2]), int(sys.argv[3]), 6_000_000
run = glob.glob(sys.argv[1] + "/hgg-*")[0]
rows = [json.loads(l) for l in open(run + "/evaluations.jsonl")]
keys = [selection_key(r, 0.998, 44.0) for r in rows]
best = max(keys)
tied = [i for i, k in enumerate(keys) if k[:4] == best[:4]]
tied.sort(key=lambda i: (keys[i], -i), reverse=True)
cand = tied[:K]
out = []
for i in cand:
    step = rows[i]["timesteps"]
    ctrl = build_controller("policy", f"{run}/checks/step_{step}")
    t = time.perf_counter()
    fails = viol = 0
    per = {}
    for name in VAL:
        s = summarise_episodes(fly_episodes(ctrl, N, name, seed=SEED))
        f = round((1 - s["success_rate"]) * N); v = round(s["violation_rate"] * N)
        fails += f; viol += v; per[name] = f
    out.append({"step": step, "kept": bool(rows[i].get("best")) and i == max(range(len(rows)), key=lambda j: (keys[j], -j)),
                "fails": fails, "viol": viol, "per": per, "miss": rows[i]["miss_mean_m"], "s": round(time.perf_counter() - t)})
    print(json.dumps(out[-1]), flush=True)
pick = min(range(len(out)), key=lambda j: (out[j]["fails"], out[j]["viol"], j))
print("PICK", json.dumps(out[pick]))
