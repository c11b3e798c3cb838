name: reach
description: >-
  Rate-coded spiking TD3 and A2C agents (Poisson and Linear+IF encoders) against their DNN twins
  on the dense and sparse arm reach, after the arm-reach seed paper (the HoLLiE arm in the
  Neurorobotics Platform); the TD3 twin is an MLP of the same hidden size (128).
budget: short
seeds: [0]
cells:
  - env: SnnBench/ArmReachDense-v0
    agents: &reach
      - snn-td3-poisson
      - snn-td3-linif
      - {agent: td3, label: td3-128, overrides: {policy_kwargs: {net_arch: [128]}}}
      - snn-a2c-poisson
      - snn-a2c-linif
      - a2c
    eval_episodes: 50
  - env: SnnBench/ArmReachSparse-v0
    agents: *reach
    eval_episodes: 50
