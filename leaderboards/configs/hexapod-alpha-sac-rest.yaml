# The remaining SAC cells of the `hexapod-alpha` suite: SAC with and without the PopSAN actor at
# alpha 0.2, 0.4, 0.6 and 1.0 (0.0 and 0.8 are in hexapod-alpha-sac.yaml); seed 0, short budget.
#   python -m snn_bench.run --config leaderboards/configs/hexapod-alpha-sac-rest.yaml --publish
name: hexapod-alpha
description: SAC vs SAC + PopSAN on the hexapod at alpha 0.2, 0.4, 0.6 and 1.0, seed 0, short.
budget: short
seeds: [0]
steps:
  short:
    "*": 20000
cells:
  - env: SnnBench/Hexapod-v0
    grid:
      alpha: [0.2, 0.4, 0.6, 1.0]
    agents: [popsan-sac, sac]
