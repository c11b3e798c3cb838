# Cells of the `hexapod-alpha` suite (short budget) run with three seeds, in fp32 and in the bf16
# fast mode: the learning-equivalence study of the PopSAN speed issue on the hexapod.
#   python -m snn_bench.run --config leaderboards/configs/hexapod-alpha-bf16.yaml --publish
name: hexapod-alpha
description: >-
  popsan-td3 on the hexapod at alpha 0.8 in fp32 and in bf16 (precision override), seeds 0-2,
  at the hexapod-alpha suite's short budget (20,000 steps).
budget: short
seeds: [0, 1, 2]
steps:
  short:
    "*": 20000
cells:
  - env: SnnBench/Hexapod-v0
    env_kwargs: {alpha: 0.8}
    agents:
      - popsan-td3
      - {agent: popsan-td3, label: popsan-td3-bf16, overrides: {precision: bf16}}
