# The first cells of the `hexapod-alpha` suite in the results issue's order: SAC with and without
# the PopSAN actor at alpha 0.8 and 0.0 (seed 0, short budget).
#   python -m snn_bench.run --config leaderboards/configs/hexapod-alpha-sac.yaml --publish
name: hexapod-alpha
description: SAC vs SAC + PopSAN on the hexapod at alpha 0.8 and 0.0, seed 0, short budget.
budget: short
seeds: [0]
steps:
  short:
    "*": 20000
cells:
  - env: SnnBench/Hexapod-v0
    grid:
      alpha: [0.8, 0.0]
    agents: [popsan-sac, sac]
