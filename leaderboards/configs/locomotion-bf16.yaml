# Cells of the `locomotion` suite (short budget) run with three seeds, in fp32 and in the bf16
# fast mode: the learning-equivalence study of the PopSAN speed issue on HalfCheetah.
#   python -m snn_bench.run --config leaderboards/configs/locomotion-bf16.yaml --publish
name: locomotion
description: >-
  popsan-td3 on HalfCheetah in fp32 and in bf16 (precision override), seeds 0-2, at the
  locomotion suite's short budget (20,000 steps).
budget: short
seeds: [0, 1, 2]
steps:
  short:
    "*": 20000
cells:
  - env: SnnBench/HalfCheetah-v0
    agents:
      - popsan-td3
      - {agent: popsan-td3, label: popsan-td3-bf16, overrides: {precision: bf16}}
