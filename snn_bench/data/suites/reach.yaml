name: reach
description: >-
  Rate-coded spiking TD3 and A2C agents (Poisson and Linear+IF encoders) against their DNN twins
  on the arm reach, in two settings. Ours: the dense and sparse reach at the env's default 5 cm
  success radius, the agents' own configs (TD3 starting to learn after 2,500 random reaches).
  The seed paper's ("Spiking neural networks for robotic arm reaching with reinforcement
  learning", Table I): success within 0.2 m, 10,000 steps, learning rate 15e-5, batch 256,
  2,500 start steps, discount 0.99, 8 tries per episode, and every encoder / size / T
  combination of its Table II beside a DNN twin of each size (MLP 128, or 128-128 for "large").
budget: short
seeds: [0]
steps:
  short:
    "*": 10000
  paper:
    "*": 10000
cells:
  - env: SnnBench/ArmReachDense-v0
    agents: &ours
      - {agent: snn-td3-poisson, overrides: {learning_starts: 2500}}
      - {agent: snn-td3-linif, overrides: {learning_starts: 2500}}
      - {agent: td3, label: td3-128, overrides: {learning_starts: 2500, policy_kwargs: {net_arch: [128]}}}
      - snn-a2c-poisson
      - snn-a2c-linif
      - a2c
    eval_episodes: 50
  - env: SnnBench/ArmReachSparse-v0
    agents: *ours
    eval_episodes: 50
  # The seed paper's setting (Table I hyperparameters; Table II combinations).
  - env: SnnBench/ArmReachDense-v0
    env_kwargs: {proximity: 0.2, tries_per_episode: 8}
    agents:
      - {agent: snn-td3-poisson, label: td3-poisson-small-T8, overrides: {learning_rate: 1.5e-4, batch_size: 256, learning_starts: 2500, gamma: 0.99, policy_kwargs: {size: small, timesteps: 8}}}
      - {agent: snn-td3-poisson, label: td3-poisson-small-T16, overrides: {learning_rate: 1.5e-4, batch_size: 256, learning_starts: 2500, gamma: 0.99, policy_kwargs: {size: small, timesteps: 16}}}
      - {agent: snn-td3-poisson, label: td3-poisson-large-T8, overrides: {learning_rate: 1.5e-4, batch_size: 256, learning_starts: 2500, gamma: 0.99, policy_kwargs: {size: large, timesteps: 8}}}
      - {agent: snn-td3-poisson, label: td3-poisson-large-T16, overrides: {learning_rate: 1.5e-4, batch_size: 256, learning_starts: 2500, gamma: 0.99, policy_kwargs: {size: large, timesteps: 16}}}
      - {agent: snn-td3-linif, label: td3-linif-small-T4, overrides: {learning_rate: 1.5e-4, batch_size: 256, learning_starts: 2500, gamma: 0.99, policy_kwargs: {size: small, timesteps: 4}}}
      - {agent: snn-td3-linif, label: td3-linif-small-T8, overrides: {learning_rate: 1.5e-4, batch_size: 256, learning_starts: 2500, gamma: 0.99, policy_kwargs: {size: small, timesteps: 8}}}
      - {agent: snn-td3-linif, label: td3-linif-large-T4, overrides: {learning_rate: 1.5e-4, batch_size: 256, learning_starts: 2500, gamma: 0.99, policy_kwargs: {size: large, timesteps: 4}}}
      - {agent: snn-td3-linif, label: td3-linif-large-T8, overrides: {learning_rate: 1.5e-4, batch_size: 256, learning_starts: 2500, gamma: 0.99, policy_kwargs: {size: large, timesteps: 8}}}
      - {agent: td3, label: td3-mlp-128, overrides: {learning_rate: 1.5e-4, batch_size: 256, learning_starts: 2500, gamma: 0.99, policy_kwargs: {net_arch: [128]}}}
      - {agent: td3, label: td3-mlp-128-128, overrides: {learning_rate: 1.5e-4, batch_size: 256, learning_starts: 2500, gamma: 0.99, policy_kwargs: {net_arch: [128, 128]}}}
      - {agent: snn-a2c-poisson, label: a2c-poisson-small-T8, overrides: {learning_rate: 1.5e-4, gamma: 0.99, policy_kwargs: {size: small, timesteps: 8}}}
      - {agent: snn-a2c-poisson, label: a2c-poisson-small-T16, overrides: {learning_rate: 1.5e-4, gamma: 0.99, policy_kwargs: {size: small, timesteps: 16}}}
      - {agent: snn-a2c-poisson, label: a2c-poisson-large-T8, overrides: {learning_rate: 1.5e-4, gamma: 0.99, policy_kwargs: {size: large, timesteps: 8}}}
      - {agent: snn-a2c-poisson, label: a2c-poisson-large-T16, overrides: {learning_rate: 1.5e-4, gamma: 0.99, policy_kwargs: {size: large, timesteps: 16}}}
      - {agent: snn-a2c-linif, label: a2c-linif-small-T4, overrides: {learning_rate: 1.5e-4, gamma: 0.99, policy_kwargs: {size: small, timesteps: 4}}}
      - {agent: snn-a2c-linif, label: a2c-linif-small-T8, overrides: {learning_rate: 1.5e-4, gamma: 0.99, policy_kwargs: {size: small, timesteps: 8}}}
      - {agent: snn-a2c-linif, label: a2c-linif-large-T4, overrides: {learning_rate: 1.5e-4, gamma: 0.99, policy_kwargs: {size: large, timesteps: 4}}}
      - {agent: snn-a2c-linif, label: a2c-linif-large-T8, overrides: {learning_rate: 1.5e-4, gamma: 0.99, policy_kwargs: {size: large, timesteps: 8}}}
      - {agent: a2c, label: a2c-mlp-small, overrides: {learning_rate: 1.5e-4, gamma: 0.99, policy_kwargs: {size: small}}}
      - {agent: a2c, label: a2c-mlp-large, overrides: {learning_rate: 1.5e-4, gamma: 0.99, policy_kwargs: {size: large}}}
    eval_episodes: 50
