#!/bin/bash
# prints scenario sample iterations c2 converged
cd "$(dirname "$0")/../../.."
for scn in linear_pour tree_mug divergent_tree milk_mug; do
  for s in 0 1 2 3 4 5 6 7 8 9; do
    out=$(timeout 60 target/release/tcc-solver --calibration calibration solve --scenario $scn --sample $s 2>&1)
    last=$(echo "$out" | grep -E '^ *[0-9]+  merit' | tail -1)
    it=$(echo "$last" | awk '{print $1}')
    c2=$(echo "$last" | sed -E 's/.* c2 ([0-9.e+-]+).*/\1/')
    conv=$(echo "$out" | tail -1)
    echo "$scn $s $it $c2 $conv"
  done
done
