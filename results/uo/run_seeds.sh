#!/bin/bash
# Runs the unknown-objects campaign one seed at a time (one process, --workers 1) from this
# worktree: results/uo/run_seeds.sh OUTDIR SEED...
out=$1; shift
for s in "$@"; do
  [ -f "$out/s$s/trials.jsonl" ] && continue
  PYTHONPATH=$(pwd) /work/main/.venv/bin/python -m diagrams.campaign --experiment unknown-objects \
    --seed "$s" --trials 1 --workers 1 --parts 6 --no-progress --out "$out/s$s" > "$out/s$s.log" 2>&1
  echo "$(date +%T) seed $s rc $?" >> "$out/progress.txt"
done
