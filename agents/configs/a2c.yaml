# A2C hyperparameters of `snn-a2c-poisson`, `snn-a2c-linif` (rate-coded spiking actor and critic)
# and `a2c` (their DNN twin, SB3's MlpPolicy with the same hidden sizes). All three use exactly
# these values, so that only the networks differ. Keys are Stable-Baselines3 A2C arguments plus
# `n_envs`. The seed paper on arm reach ("Spiking neural networks for robotic arm reaching with
# reinforcement learning") does not give its A2C values, so these are chosen: Stable-Baselines3's
# A2C defaults (after Mnih et al.,
# "Asynchronous Methods for Deep Reinforcement Learning", ICML 2016) with 8 parallel envs.
algorithm: A2C
sources:
  - >-
    Mnih et al., "Asynchronous Methods for Deep Reinforcement Learning", ICML 2016, as
    implemented with its defaults by Stable-Baselines3 (stable_baselines3.A2C)
  - >-
    the seed paper on arm reach, "Spiking neural networks for robotic arm reaching with
    reinforcement learning" (venue not given): the networks (Poisson or Linear+IF encoder, IF
    layers of 128, non-firing LIF readout, small/large, T in {4, 8, 16})
hyperparameters:
  learning_rate: 7.0e-4           # chosen: SB3 default (RMSprop, alpha 0.99, eps 1e-5)
  n_steps: 5                      # chosen: SB3 default, per env
  gamma: 0.99                     # chosen: SB3 default
  gae_lambda: 1.0                 # chosen: SB3 default
  ent_coef: 0.0                   # chosen: SB3 default
  vf_coef: 0.5                    # chosen: SB3 default
  max_grad_norm: 0.5              # chosen: SB3 default
  n_envs: 8                       # chosen
  policy_kwargs:
    size: small                   # chosen: one hidden layer of 128 ("large": two)
