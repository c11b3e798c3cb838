# Cells of the `hexapod-alpha` suite in the results issue's order, after SAC and PPO: the TD3
# baseline and the DDPG pair at alpha 0.8 (popsan-td3 there has three seeds, from
# hexapod-alpha-bf16.yaml); seed 0, short budget.
#   python -m snn_bench.run --config leaderboards/configs/hexapod-alpha-td3-ddpg.yaml --publish
name: hexapod-alpha
description: TD3, DDPG and DDPG + PopSAN on the hexapod at alpha 0.8, seed 0, short budget.
budget: short
seeds: [0]
steps:
  short:
    "*": 20000
cells:
  - env: SnnBench/Hexapod-v0
    env_kwargs: {alpha: 0.8}
    agents: [popsan-ddpg, td3, ddpg]
