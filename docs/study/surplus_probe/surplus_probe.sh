#!/bin/bash
# The surplus probe (docs/rounds/round38.md): each of round 34's sixteen kept policies flies
# 1000 Optim episodes at 7000 km with the start 50 m/s faster than Table 1 (7480-7520 m/s),
# user seed 7777 (not a test row's). Results go to $OUT (default /tmp/surplus_probe); the
# committed table7.csv and provenance.json of each seed are in this folder.
set -e
cd "$(dirname "$0")/../../.."
for d in docs/study/round34/seed1? docs/study/round34_seeds18-25/seed??; do
  s=${d##*seed}
  OMP_NUM_THREADS=1 .venv/bin/hgg eval --model $d/best --scenarios Optim --episodes 1000 --seed 7777 --workers 2 --no-progress --trajectory none --set range_m=7000000.0 --set "range_spread_m=[0.0,0.0]" --set "speed_init_mps=[7480.0,7520.0]" --out ${OUT:-/tmp/surplus_probe}/seed$s > /dev/null 2>&1
  echo "seed $s done"
done
