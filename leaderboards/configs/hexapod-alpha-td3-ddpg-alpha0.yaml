# The TD3 and DDPG pairs of the `hexapod-alpha` suite at alpha 0.0 (seed 0, short budget), after
# those at alpha 0.8 (hexapod-alpha-bf16.yaml, hexapod-alpha-td3-ddpg.yaml).
#   python -m snn_bench.run --config leaderboards/configs/hexapod-alpha-td3-ddpg-alpha0.yaml --publish
name: hexapod-alpha
description: TD3 and DDPG, each with and without PopSAN, on the hexapod at alpha 0.0, seed 0.
budget: short
seeds: [0]
steps:
  short:
    "*": 20000
cells:
  - env: SnnBench/Hexapod-v0
    env_kwargs: {alpha: 0.0}
    agents: [popsan-td3, popsan-ddpg, td3, ddpg]
