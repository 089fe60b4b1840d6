#!/bin/bash
# Session 28: the default cell with and without its Meshcat recording, alternating, 3 runs each.
cd "$(dirname "$0")/../../.." || exit 1
for i in 1 2 3; do
  for v in rec norec; do
    flag=""; [ "$v" = norec ] && flag="--no-recording"
    /usr/bin/time -f "%e s wall %U s user" .venv/bin/python -m diagrams.cell $flag \
        --out /tmp/s28_$v > results/session28/recording/${v}_run$i.log 2>&1
    tail -2 results/session28/recording/${v}_run$i.log
  done
done
