# Training budgets of the harness (python -m snn_bench.run --budget NAME).
#
# Schema (snn_bench/data/budgets.schema.json): each top-level key is a budget name with
#   description       one line for --list
#   steps             env-id glob pattern -> environment steps per cell; the first pattern that
#                     matches the cell's env id wins (put "*" last)
#   max_episodes      optional, pattern -> stop a cell after this many training episodes (the
#                     papers that count episodes, not steps); the steps above stay the cap
#   eval_episodes     deterministic evaluation episodes after training (a suite cell may name
#                     its own, e.g. the navigation test world's 200 pairs)
#   eval_interval     environment steps between learning-curve evaluations
#   eval_curve_episodes  episodes per learning-curve evaluation
#   checkpoint_every  environment steps between mid-cell checkpoints (rounded up to whole
#                     rollouts for on-policy agents)
smoke:
  description: "seconds per cell: checks that every cell trains, scores and writes its files (CI)"
  steps:
    "*": 300
  eval_episodes: 2
  eval_interval: 150
  eval_curve_episodes: 1
  checkpoint_every: 150
short:
  description: "minutes per cell, about an hour per suite on 2 cores: a first comparison"
  steps:
    "SnnBench/MaplessNav-*": 20000
    "SnnBench/ArmReach*": 10000
    "SnnBench/Hexapod*": 50000
    "*": 50000
  eval_episodes: 10
  eval_interval: 5000
  eval_curve_episodes: 3
  checkpoint_every: 5000
paper:
  description: "the seed papers' step counts: 1M locomotion, 500k hexapod, the navigation curriculum, 10k reach episodes"
  # Tang et al., CoRL 2020 (PopSAN): 1M steps per MuJoCo task. Naya et al., IEEE Access 2021:
  # 500k steps on the hexapod. Tang et al., IROS 2020 (SDDPG): the curriculum's 1,000 episodes
  # (100 / 200 / 300 / 400 per stage). The arm-reach seed paper: 10,000 episodes.
  steps:
    "SnnBench/MaplessNav-*": 1000000
    "SnnBench/ArmReach*": 80000
    "SnnBench/Hexapod*": 500000
    "*": 1000000
  max_episodes:
    "SnnBench/MaplessNav-Curriculum-v0": 1000
    "SnnBench/ArmReach*": 10000
  eval_episodes: 10
  eval_interval: 25000
  eval_curve_episodes: 5
  checkpoint_every: 25000
paper-200k:
  description: "200k steps per cell, the hexapod seed paper's first checkpoint: hours per cell on 2 cores"
  # Naya et al., IEEE Access 2021, Tables 1-2: every agent at 200k and at 500k steps; this is the
  # first. The `paper` budget above holds the second. Every env takes the same 200k steps.
  steps:
    "*": 200000
  eval_episodes: 10
  eval_interval: 20000
  eval_curve_episodes: 3
  checkpoint_every: 10000
