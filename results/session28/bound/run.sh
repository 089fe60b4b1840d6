#!/bin/bash
# Session 28: the benchmark and the plant-only ceiling, alternating in fresh processes.
cd "$(dirname "$0")/../../.." || exit 1
for i in 1 2 3; do
  .venv/bin/python -m benchmarks.cell > results/session28/bound/bench_run$i.json 2>/dev/null
  .venv/bin/python -m benchmarks.step_cost --mode both --chunks \
      > results/session28/bound/step_cost_run$i.json 2>/dev/null
done
