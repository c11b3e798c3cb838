name: hexapod-alpha
description: >-
  The energy-penalty sweep of Naya, Kutsuzawa, Owaki & Hayashibe, "Spiking Neural Network
  Discovers Energy-Efficient Hexapod Motion in Deep Reinforcement Learning", IEEE Access 9, 2021:
  SAC, TD3, DDPG and PPO with and without a PopSAN actor over alpha in {0, 0.2, ..., 1.0};
  scored on reward without survival, whether the robot walked, and cost of transport.
budget: short
seeds: [0]
steps:
  short:
    "*": 20000
cells:
  - env: SnnBench/Hexapod-v0
    grid:
      alpha: [0.0, 0.2, 0.4, 0.6, 0.8, 1.0]
    agents: [popsan-sac, sac, popsan-td3, td3, popsan-ddpg, ddpg, popsan-ppo, ppo]
