#!/usr/bin/env bash
# Regenerate every figure and table under docs/ with the shipped weights (≈ 60 min on 2 CPU cores).
# Needs data/val.npz for the sample-quality section: simplan dataset --n 1000 --seed 1 --out data/val.npz
set -euo pipefail
cd "$(dirname "$0")/.."
python scripts/model/sample_quality.py --data data/val.npz --n 256 --steps 100 --out docs/sample_quality.md
python scripts/paper/table1.py --seeds 0-9 --preset default --out docs/table1
python scripts/paper/table1.py --seeds 0-9 --preset fast --out docs/table1-fast
python scripts/paper/table1.py --seeds 0-2 --preset paper --out docs/table1-paper
simplan bench --scenarios swap-4,swap-6,swap-8,swap-10,swap-16,swap-32,obstacle-swap-4,obstacle-swap-6,field-4-s0,field-6-s0,field-8-s0,field-6-s1 \
  --planners "straight;orca;orca-bias;cost-only;astar;prioritized-astar;diffusion" --seeds 0-2 --out docs/bench
simplan bench --scenarios obstacle-swap-4,obstacle-swap-6 --planners diffusion --seeds 0-9 --out docs/bench-obstacles
simplan bench --scenarios field-8-s1,field-8-s2,field-10-s3,field-6-s2 --planners "orca-bias;prioritized-astar;diffusion" --seeds 0-3 --out docs/bench-fields
python scripts/bench/planner_speed.py --seeds 0-4 --out docs/speed
python scripts/paper/figures.py --out docs/figures
python scripts/bench/scaling.py --out docs/scaling.md
python scripts/closed_loop/disturbance_bench.py --seeds 0-9 --out docs/closed_loop.md
python scripts/closed_loop/warm_start.py --seeds 0-4 --out docs/warm_start.md
python scripts/bench/safety_filter.py
python scripts/bench/pictures.py --out docs/pictures.md
python scripts/bench/mapf.py --out docs/mapf/bench.json
# docs/mapf/bench/: the three `simplan bench` runs in scripts/bench/mapf.py's docstring, then
#   python scripts/bench/mapf.py --table runs/bench-mapf,runs/bench-mapf-16,runs/bench-mapf-pymapf --out docs/mapf/bench
python scripts/make_results.py
