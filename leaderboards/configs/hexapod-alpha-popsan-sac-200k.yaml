# SAC + PopSAN on the hexapod at alpha 0.8, seed 0, at the seed paper's first checkpoint (200k
# steps, Naya et al., IEEE Access 2021, Tables 1-2), in the bf16 fast mode: at fp32 one cell
# takes about 3.3 h on a core of the project's machine, at bf16 about 2.3 h.
#   python -m snn_bench.run --config leaderboards/configs/hexapod-alpha-popsan-sac-200k.yaml --publish --workers 1
name: hexapod-alpha
description: SAC + PopSAN (bf16) on the hexapod at alpha 0.8, seed 0, 200k steps (paper-200k).
budget: paper-200k
seeds: [0]
cells:
  - env: SnnBench/Hexapod-v0
    env_kwargs: {alpha: 0.8}
    agents:
      - {agent: popsan-sac, label: popsan-sac-bf16, overrides: {precision: bf16}}
