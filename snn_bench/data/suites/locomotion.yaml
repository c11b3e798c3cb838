name: locomotion
description: >-
  PopSAN with TD3, DDPG, SAC and PPO against the same algorithms with an MLP actor on the four
  MuJoCo tasks of Tang et al., "Deep Reinforcement Learning with Population-Coded Spiking Neural
  Network for Continuous Control", CoRL 2020 (1M steps each at the paper budget).
budget: short
seeds: [0]
steps:
  short:
    "*": 20000
cells:
  - env: SnnBench/HalfCheetah-v0
    agents: &all [popsan-td3, td3, popsan-ddpg, ddpg, popsan-sac, sac, popsan-ppo, ppo]
  - env: SnnBench/Hopper-v0
    agents: *all
  - env: SnnBench/Walker2d-v0
    agents: *all
  - env: SnnBench/Ant-v0
    agents: *all
  - env: SnnBench/HalfCheetah-v0
    agents: [published-popsan-td3]   # the authors' released actor, scored (snn_bench.reference)
