# The seed paper's cells of the `reach` suite (its third entry: proximity 0.2 m, 8 tries per
# episode, Table I hyperparameters, every Table II encoder / size / T with a DNN twin per size);
# seed 0, short budget. Run after reach-ours.yaml; together they are the whole suite.
#   python -m snn_bench.run --config leaderboards/configs/reach-paper.yaml --publish
name: reach
description: >-
  The arm-reach seed paper's setting and every Table II combination, seed 0, short budget.
budget: short
seeds: [0]
steps:
  short:
    "*": 10000
cells:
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
