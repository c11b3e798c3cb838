# The arm-reach cells of the `quick` suite, re-run to re-publish quick.json after the seed
# paper's published rows gained their setting's env kwargs (proximity 0.2 m, 8 tries).
#   python -m snn_bench.run --config leaderboards/configs/quick-reach.yaml --publish
name: quick
description: The quick suite's arm-reach pair (rate-SNN TD3 and its DNN twin), seed 0.
budget: short
seeds: [0]
steps:
  short:
    "SnnBench/MaplessNav-*": 8000
    "SnnBench/ArmReach*": 5000
    "SnnBench/HalfCheetah-v0": 10000
    "SnnBench/Hexapod-v0": 20000
cells:
  - env: SnnBench/ArmReachDense-v0
    agents:
      - {agent: snn-td3-linif, overrides: {learning_starts: 1000}}
      - {agent: td3, label: td3-128, overrides: {learning_starts: 1000, policy_kwargs: {net_arch: [128]}}}
    eval_episodes: 20
