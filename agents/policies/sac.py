"""SAC policies: the MLP baseline and the PopSAN Gaussian actor (Tang et al., CoRL 2020).

=====================  ==========================================================
policy                 actor
=====================  ==========================================================
``DnnSACPolicy``       SB3's MLP squashed Gaussian
``PopSanSACPolicy``    mean = PopSAN decoder output (no ``tanh``); log-std = DNN
                       ``obs -> 256 -> 256 -> act`` clamped to ``[-20, 2]``;
                       SB3's squashed Gaussian
=====================  ==========================================================

The critics are SB3's MLP critics in both. ``net_arch`` (default ``[256, 256]``) gives the
critics' hidden sizes and the actor's (the MLP's layers, or PopSAN's hidden LIF layers and its
log-std head). PopSAN SAC's log-std head learns at the critic's rate, as in Tang et al.'s
code (``sac_cuda_norm.py``: ``pi_std_optimizer`` uses ``q_lr``). ``actor_lr_scale`` and the
input checks in ``predict``: :mod:`.common`.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any, ClassVar

import torch
from stable_baselines3.common.preprocessing import get_action_dim
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from stable_baselines3.sac.policies import LOG_STD_MAX, LOG_STD_MIN, SACPolicy
from stable_baselines3.sac.policies import Actor as SacActor
from torch import nn

from ..popsan import PopSanActor
from .common import ActorLrScale, CheckedPredict, PopSanOptions, built_by_policy, make_optimizer
from .precision_option import PrecisionOption


class DnnSACPolicy(ActorLrScale, SACPolicy):
    """SB3's SAC ``MlpPolicy`` (``net_arch`` ``[256, 256]``) with ``actor_lr_scale``."""

    def _actor_groups(self) -> list[tuple[Iterable[nn.Parameter], float]]:
        """The actor's parameter groups with their learning-rate scales."""
        return [(self.actor.parameters(), self.actor_lr_scale)]

    def _build(self, lr_schedule: Schedule) -> None:
        super()._build(lr_schedule)
        self.actor.optimizer = make_optimizer(self, self._actor_groups(), lr_schedule)


class PopSanSACActor(SacActor):
    """SAC actor: Gaussian mean from a PopSAN decoder (``mu``, ``net_class(features_dim,
    act_dim, hidden=net_arch, **popsan_kwargs)``, before ``tanh``), log-std from SB3's MLP
    head (``latent_pi`` then ``log_std``, clamped to ``[LOG_STD_MIN, LOG_STD_MAX] = [-20, 2]``),
    squashed by SB3's ``SquashedDiagGaussianDistribution``. gSDE is not supported."""

    def __init__(
        self,
        *args: Any,
        popsan_kwargs: dict[str, Any] | None = None,
        net_class: type[PopSanActor] = PopSanActor,
        **kwargs: Any,
    ):
        super().__init__(*args, **kwargs)
        if self.use_sde:
            raise ValueError("PopSanSACPolicy does not support use_sde=True")
        self.popsan_kwargs = dict(popsan_kwargs or {})
        self.net_class = net_class
        self.mu = built_by_policy(
            net_class(
                self.features_dim,
                get_action_dim(self.action_space),
                hidden=self.net_arch,
                **self.popsan_kwargs,
            )
        )

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(popsan_kwargs=self.popsan_kwargs, net_class=self.net_class)
        return data

    def get_action_dist_params(
        self, obs: PyTorchObs
    ) -> tuple[torch.Tensor, torch.Tensor, dict[str, torch.Tensor]]:
        features = self.extract_features(obs, self.features_extractor)
        log_std = torch.clamp(self.log_std(self.latent_pi(features)), LOG_STD_MIN, LOG_STD_MAX)
        return self.mu.pre_tanh(features), log_std, {}

    def forward(self, obs: PyTorchObs, deterministic: bool = False) -> torch.Tensor:
        if deterministic:  # tanh of the mean: the log-std head is not needed (nor counted)
            return self.mu(self.extract_features(obs, self.features_extractor))
        return super().forward(obs, deterministic=False)


class PopSanSACPolicy(PrecisionOption, CheckedPredict, PopSanOptions, DnnSACPolicy):
    """SAC policy with a PopSAN Gaussian mean (``actor_net``, default
    :class:`..popsan.PopSanActor`), a DNN log-std head and SB3's MLP critics."""

    actor_net: ClassVar[type[PopSanActor]] = PopSanActor

    def make_actor(self, features_extractor: nn.Module | None = None) -> PopSanSACActor:
        kwargs = self._update_features_extractor(self.actor_kwargs, features_extractor)
        actor = PopSanSACActor(**kwargs, popsan_kwargs=self.popsan_kwargs, net_class=self.actor_net)
        return actor.to(self.device)

    def _actor_groups(self) -> list[tuple[Iterable[nn.Parameter], float]]:
        std_head = [*self.actor.latent_pi.parameters(), *self.actor.log_std.parameters()]
        return [(self.actor.mu.parameters(), self.actor_lr_scale), (std_head, 1.0)]

    def _input_network(self) -> tuple[nn.Module, nn.Module]:
        return self.actor.mu, self.actor.features_extractor
