"""Stable-Baselines3 policies of the reference agents, by algorithm.

* :mod:`.td3` (TD3, DDPG): ``DnnTD3Policy``, ``PopSanTD3Policy``, ``SddpgPolicy``,
  ``RateSnnTD3Policy``, all spiking ones built on :class:`.td3.SpikingTD3Policy` (the
  ``actor_net`` extension point) and :class:`.td3.NetworkTD3Actor`;
* :mod:`.sac`: ``DnnSACPolicy``, ``PopSanSACPolicy``;
* :mod:`.on_policy` (PPO, A2C): ``DnnPPOPolicy``, ``PopSanPPOPolicy``, ``RateSnnA2CPolicy``,
  ``DnnA2CPolicy``;
* :mod:`.common`: separate actor/critic learning rates, input checks in ``predict``;
  :mod:`.rate_options`: the rate-SNN policy kwargs.
"""

from .on_policy import DnnA2CPolicy, DnnPPOPolicy, PopSanPPOPolicy, RateSnnA2CPolicy
from .sac import DnnSACPolicy, PopSanSACPolicy
from .td3 import (
    DnnTD3Policy,
    NetworkTD3Actor,
    PopSanTD3Policy,
    RateSnnTD3Policy,
    SddpgPolicy,
    SpikingTD3Policy,
)

__all__ = [
    "DnnA2CPolicy",
    "DnnPPOPolicy",
    "DnnSACPolicy",
    "DnnTD3Policy",
    "NetworkTD3Actor",
    "PopSanPPOPolicy",
    "PopSanSACPolicy",
    "PopSanTD3Policy",
    "RateSnnA2CPolicy",
    "RateSnnTD3Policy",
    "SddpgPolicy",
    "SpikingTD3Policy",
]
