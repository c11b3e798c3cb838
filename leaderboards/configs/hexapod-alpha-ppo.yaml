# Cells of the `hexapod-alpha` suite in the results issue's order, after SAC: PPO with and
# without the PopSAN actor over all six alphas (seed 0, short budget).
#   python -m snn_bench.run --config leaderboards/configs/hexapod-alpha-ppo.yaml --publish
name: hexapod-alpha
description: PPO vs PPO + PopSAN on the hexapod at every alpha, seed 0, short budget.
budget: short
seeds: [0]
steps:
  short:
    "*": 20000
cells:
  - env: SnnBench/Hexapod-v0
    grid:
      alpha: [0.0, 0.8, 0.2, 0.4, 0.6, 1.0]
    agents: [popsan-ppo, ppo]
