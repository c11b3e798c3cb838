# TD3 hyperparameters of `popsan-td3` (PopSAN actor) and `td3` (its DNN baseline). Both agents
# use exactly these values, so that only the actor differs. Keys are Stable-Baselines3 TD3
# arguments, plus `action_noise` (std of the Gaussian exploration noise, as a fraction of the
# [-1, 1] action range) and `n_envs` (parallel envs when the env is given by id).
algorithm: TD3
sources:
  - >-
    Tang, Kumar, Yoo & Michmizos, "Deep Reinforcement Learning with Population-Coded Spiking
    Neural Network for Continuous Control", CoRL 2020 (PMLR 155), and their code
    (github.com/combra-lab/pop-spiking-deep-rl, popsan_drl/popsan_td3/td3_cuda_norm.py)
  - >-
    Naya, Kutsuzawa, Owaki & Hayashibe, "Spiking Neural Network Discovers Energy-Efficient
    Hexapod Motion in Deep Reinforcement Learning", IEEE Access 9, 150345-150354, 2021
hyperparameters:                  # Tang et al. 2020
  learning_rate: 1.0e-3           # critic learning rate
  buffer_size: 1000000
  learning_starts: 10000          # uniform random actions before learning
  batch_size: 100
  tau: 0.005                      # polyak 0.995
  gamma: 0.99
  train_freq: 1                   # one gradient step per env step
  gradient_steps: 1
  policy_delay: 2
  target_policy_noise: 0.2
  target_noise_clip: 0.5
  action_noise: 0.1
  n_envs: 1
  policy_kwargs:
    net_arch: [256, 256]          # actor and critic hidden sizes
    actor_lr_scale: 0.1           # actor learning rate 1e-4 = 0.1 x critic's 1e-3
env_overrides:
  SnnBench/Hexapod-v0: &naya2021  # Naya et al. 2021
    learning_rate: 5.0e-4
    batch_size: 100
    policy_kwargs:
      actor_lr_scale: 1.0         # one learning rate for actor and critic
  SnnBench/HexapodTorque-v0: *naya2021  # the same values on the paper's prose robot
