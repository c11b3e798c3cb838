# The results issue's first hexapod question at the seed paper's first checkpoint (200k steps,
# Naya et al., IEEE Access 2021, Tables 1-2): SAC without the PopSAN actor at alpha 0.8 and 0.0,
# seed 0. Its PopSAN twin runs from hexapod-alpha-popsan-sac-200k.yaml, beside it.
#   python -m snn_bench.run --config leaderboards/configs/hexapod-alpha-sac-200k.yaml --publish --workers 1
name: hexapod-alpha
description: SAC on the hexapod at alpha 0.8 and 0.0, seed 0, 200k steps (paper-200k).
budget: paper-200k
seeds: [0]
cells:
  - env: SnnBench/Hexapod-v0
    grid:
      alpha: [0.8, 0.0]
    agents: [sac]
