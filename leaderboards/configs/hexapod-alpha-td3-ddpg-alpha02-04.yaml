# The TD3 and DDPG pairs of the `hexapod-alpha` suite at alpha 0.2 and 0.4 (seed 0, short
# budget), after those at 0.0 and 0.8.
#   python -m snn_bench.run --config leaderboards/configs/hexapod-alpha-td3-ddpg-alpha02-04.yaml --publish
name: hexapod-alpha
description: TD3 and DDPG, each with and without PopSAN, on the hexapod at alpha 0.2 and 0.4.
budget: short
seeds: [0]
steps:
  short:
    "*": 20000
cells:
  - env: SnnBench/Hexapod-v0
    grid:
      alpha: [0.2, 0.4]
    agents: [popsan-td3, popsan-ddpg, td3, ddpg]
