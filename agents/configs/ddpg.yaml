# DDPG hyperparameters of `popsan-ddpg` (PopSAN actor) and `ddpg` (its DNN baseline). Both agents
# use exactly these values, so that only the actor differs. Keys are Stable-Baselines3 DDPG
# arguments (SB3's DDPG is TD3 with one critic, no policy delay and no target smoothing), plus
# `action_noise` (Gaussian exploration noise std, fraction of the [-1, 1] range) and `n_envs`.
algorithm: DDPG
sources:
  - >-
    Tang, Kumar, Yoo & Michmizos, "Deep Reinforcement Learning with Population-Coded Spiking
    Neural Network for Continuous Control", CoRL 2020 (PMLR 155), and their code
    (github.com/combra-lab/pop-spiking-deep-rl, popsan_drl/popsan_ddpg/ddpg_cuda_norm.py)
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
  action_noise: 0.1
  n_envs: 1
  policy_kwargs:
    net_arch: [256, 256]
    actor_lr_scale: 0.1           # actor learning rate 1e-4
env_overrides:
  SnnBench/Hexapod-v0: &naya2021  # Naya et al. 2021
    learning_rate: 1.0e-3
    learning_starts: 10000        # replay start
    action_noise: 0.1
    policy_kwargs:
      actor_lr_scale: 1.0
  SnnBench/HexapodTorque-v0: *naya2021  # the same values on the paper's prose robot
