name: quick
description: >-
  The default run: one spiking agent beside its DNN baseline on each env family, small enough to
  finish in minutes on a 2-core laptop CPU (python -m snn_bench.run). Off-policy agents start
  learning after 1,000 random steps instead of their papers' 10,000, and PPO collects smaller
  rollouts (4 envs x 500 steps, 10 epochs), so that something is learnt in these few steps; the
  navigation agents replay batches of 64 instead of their paper's 256 (a quarter of the 3 x 512
  critic's work per step, the default run's longest cells; both still reach every stage-1 goal);
  the other suites keep the papers' hyperparameters.
budget: short
seeds: [0]
steps:
  short:
    "SnnBench/MaplessNav-*": 8000
    "SnnBench/ArmReach*": 5000
    "SnnBench/HalfCheetah-v0": 10000
    "SnnBench/Hexapod-v0": 20000
cells:
  - env: SnnBench/MaplessNav-Stage1-v0
    agents:
      - {agent: sddpg, overrides: {batch_size: 64}}
      - {agent: ddpg-nav, overrides: {batch_size: 64}}
    eval_episodes: 10
  - env: SnnBench/ArmReachDense-v0
    agents:
      - {agent: snn-td3-linif, overrides: {learning_starts: 1000}}
      - {agent: td3, label: td3-128, overrides: {learning_starts: 1000, policy_kwargs: {net_arch: [128]}}}
    eval_episodes: 20
  - env: SnnBench/HalfCheetah-v0
    agents:
      - {agent: popsan-td3, overrides: {learning_starts: 1000}}
      - {agent: td3, overrides: {learning_starts: 1000}}
    eval_episodes: 3
  - env: SnnBench/Hexapod-v0
    env_kwargs: {alpha: 0.8}
    agents:
      - {agent: popsan-ppo, overrides: {n_envs: 4, n_steps: 500, n_epochs: 10}}
      - {agent: ppo, overrides: {n_envs: 4, n_steps: 500, n_epochs: 10}}
    eval_episodes: 3
