# SAC hyperparameters of `popsan-sac` (PopSAN Gaussian mean, DNN log-std) and `sac` (its DNN
# baseline). Both agents use exactly these values, so that only the actor differs. Keys are
# Stable-Baselines3 SAC arguments, plus `n_envs`.
algorithm: SAC
sources:
  - >-
    Tang, Kumar, Yoo & Michmizos, "Deep Reinforcement Learning with Population-Coded Spiking
    Neural Network for Continuous Control", CoRL 2020 (PMLR 155), and their code
    (github.com/combra-lab/pop-spiking-deep-rl, popsan_drl/popsan_sac/sac_cuda_norm.py)
  - >-
    Naya, Kutsuzawa, Owaki & Hayashibe, "Spiking Neural Network Discovers Energy-Efficient
    Hexapod Motion in Deep Reinforcement Learning", IEEE Access 9, 150345-150354, 2021
hyperparameters:                  # Tang et al. 2020
  learning_rate: 1.0e-3           # critic learning rate
  buffer_size: 1000000
  learning_starts: 10000
  batch_size: 100
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  ent_coef: 0.2                   # fixed temperature alpha
  n_envs: 1
  policy_kwargs:
    net_arch: [256, 256]
    actor_lr_scale: 0.1           # actor learning rate 1e-4
env_overrides:
  SnnBench/Hexapod-v0: &naya2021  # Naya et al. 2021
    learning_rate: 3.0e-4
    batch_size: 256
    policy_kwargs:
      actor_lr_scale: 1.0
  SnnBench/HexapodTorque-v0: *naya2021  # the same values on the paper's prose robot
