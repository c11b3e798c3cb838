# The next cells of the `hexapod-alpha` suite in the results issue's order: the TD3 baseline and
# the DDPG pair at alpha 0.8 (popsan-td3 there has three seeds, from hexapod-alpha-bf16.yaml),
# then PPO with and without PopSAN over all six alphas (seed 0, short budget).
#   python -m snn_bench.run --config leaderboards/configs/hexapod-alpha-td3-ddpg-ppo.yaml --publish
name: hexapod-alpha
description: >-
  TD3, DDPG and DDPG + PopSAN at alpha 0.8; PPO and PPO + PopSAN at every alpha; seed 0, short
  budget.
budget: short
seeds: [0]
steps:
  short:
    "*": 20000
cells:
  - env: SnnBench/Hexapod-v0
    env_kwargs: {alpha: 0.8}
    agents: [td3, popsan-ddpg, ddpg]
  - env: SnnBench/Hexapod-v0
    grid:
      alpha: [0.0, 0.2, 0.4, 0.6, 0.8, 1.0]
    agents: [popsan-ppo, ppo]
