#!/bin/sh
# Tactile SLAM: 600 s runs, 100 particles, seed 0, arena 0, at most 2 processes (--jobs 2).
# fast = ground truth + the chain's calibrated noise; full = synthesised signals → trained estimators.
# obstacles = walls and obstacles known; walls = only the outer walls known.
set -e
for spec in "fast obstacles 20" "full obstacles 5" "fast walls 5"; do
  set -- $spec
  feeler sim slam --seconds 600 --particles 100 --seed 0 --jobs 2 --no-progress --runs "$3" \
    --observations "$1" --known "$2" --json "docs/results/slam/$1_$2.json"
done
