# The first cells of the `reach` suite: our setting (the dense and sparse reach at the env's
# default 5 cm success radius), rate-SNN TD3 and A2C against their DNN twins; seed 0, short.
# The same agents as the suite's first two entries, so the same cell keys.
#   python -m snn_bench.run --config leaderboards/configs/reach-ours.yaml --publish
name: reach
description: >-
  Rate-coded spiking TD3 and A2C (Poisson and Linear+IF encoders) against their DNN twins on
  the dense and sparse arm reach at the default 5 cm radius, seed 0, short budget.
budget: short
seeds: [0]
steps:
  short:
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
