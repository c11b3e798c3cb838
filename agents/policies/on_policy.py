"""On-policy (PPO / A2C) policies: PopSAN, the rate-coded SNNs and their MLP baselines.

=======================  ==========  ===========================================================
policy                   algorithms  networks
=======================  ==========  ===========================================================
``DnnPPOPolicy``         PPO         SB3's MLP Gaussian, free log-std (init -0.5)
``PopSanPPOPolicy``      PPO         mean = ``tanh`` of the PopSAN decoder; free log-std
                                     initialised to -0.5 (Tang et al., CoRL 2020)
``RateSnnA2CPolicy``     A2C, PPO    Gaussian mean (or logits) and state value each the readout
                                     of a :class:`..rate_snn.RateSNN` on the observation; free
                                     log-std as SB3's
``DnnA2CPolicy``         A2C, PPO    SB3's ``MlpPolicy`` with the rate SNNs' hidden sizes
=======================  ==========  ===========================================================

Rate-SNN A2C design: :class:`SpikingMlpExtractor` replaces SB3's ``mlp_extractor``; its policy
and value networks are the spiking nets, whose readouts *are* the Gaussian mean (one readout
neuron per action dim; logits for ``Discrete``) and the value, so SB3's ``action_net`` and
``value_net`` heads are identities (a linear layer after a linear readout would add nothing).
SB3's orthogonal init is off by default (``ortho_init=False``), the nets keep PyTorch's
initialisation. ``actor_lr_scale`` (the PPO policies) and the input checks in ``predict``:
:mod:`.common`.
"""

from __future__ import annotations

from typing import Any, ClassVar

import torch
from stable_baselines3.common.distributions import (
    CategoricalDistribution,
    DiagGaussianDistribution,
)
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.preprocessing import get_action_dim
from stable_baselines3.common.torch_layers import MlpExtractor
from stable_baselines3.common.type_aliases import Schedule
from torch import nn

from ..popsan import PopSanActor
from ..rate_snn import SIZES, RateSNN
from .common import (
    PAPER_NET_ARCH,
    ActorLrScale,
    CheckedPredict,
    PopSanOptions,
    built_by_policy,
    make_optimizer,
)
from .precision_option import PrecisionOption
from .rate_options import RateSnnOptions

PPO_LOG_STD_INIT = -0.5
"""Initial log-std of the PPO Gaussian (Tang et al.'s PPO code)."""


class DnnPPOPolicy(ActorLrScale, ActorCriticPolicy):
    """SB3's PPO ``MlpPolicy`` with the paper's ``net_arch`` (``pi`` and ``vf`` ``[256, 256]``),
    ``log_std_init = -0.5`` and ``actor_lr_scale`` (actor: policy network, action net and
    log-std; critic: value network and value head)."""

    DEFAULT_NET_ARCH = {"pi": PAPER_NET_ARCH, "vf": PAPER_NET_ARCH}

    def __init__(self, *args: Any, log_std_init: float = PPO_LOG_STD_INIT, **kwargs: Any):
        super().__init__(*args, log_std_init=log_std_init, **kwargs)

    def _build(self, lr_schedule: Schedule) -> None:
        super()._build(lr_schedule)
        self.optimizer = self._make_optimizer(lr_schedule)

    def _make_optimizer(self, lr_schedule: Schedule) -> torch.optim.Optimizer:
        critic = [*self.mlp_extractor.value_net.parameters(), *self.value_net.parameters()]
        if not self.share_features_extractor:
            critic += list(self.vf_features_extractor.parameters())
        critic_ids = {id(p) for p in critic}
        actor = [p for p in self.parameters() if id(p) not in critic_ids]
        return make_optimizer(self, [(actor, self.actor_lr_scale), (critic, 1.0)], lr_schedule)


class PopSanPPOPolicy(PrecisionOption, CheckedPredict, PopSanOptions, DnnPPOPolicy):
    """PPO policy: Gaussian mean ``tanh(PopSAN decoder)`` (the ``action_net``, an
    ``actor_net``, default :class:`..popsan.PopSanActor`, fed the features directly), free
    log-std (init -0.5), SB3's MLP value network. The ``pi`` part of ``net_arch`` gives
    PopSAN's hidden sizes; SB3's orthogonal init applies to the critic."""

    actor_net: ClassVar[type[nn.Module]] = PopSanActor

    def _build_mlp_extractor(self) -> None:
        # empty policy branch: PopSAN takes the features themselves
        self.mlp_extractor = MlpExtractor(
            self.features_dim,
            net_arch=dict(pi=[], vf=_branch(self.net_arch, "vf")),
            activation_fn=self.activation_fn,
            device=self.device,
        )

    def _build(self, lr_schedule: Schedule) -> None:
        super()._build(lr_schedule)
        self.action_net = built_by_policy(
            self.actor_net(
                self.features_dim,
                get_action_dim(self.action_space),
                hidden=_branch(self.net_arch, "pi"),
                **self.popsan_kwargs,
            )
        ).to(self.device)
        self.optimizer = self._make_optimizer(lr_schedule)

    def _input_network(self) -> tuple[nn.Module, nn.Module]:
        return self.action_net, self.pi_features_extractor


def _branch(net_arch: list[int] | dict[str, list[int]], key: str) -> list[int]:
    """The ``pi`` or ``vf`` hidden sizes of an SB3 actor-critic ``net_arch``."""
    return list(net_arch[key] if isinstance(net_arch, dict) else net_arch)


# ------------------------------------------------------------------------------------- A2C


class SpikingMlpExtractor(nn.Module):
    """Stands in for SB3's ``MlpExtractor``: ``policy_net`` and ``value_net`` are
    :class:`..rate_snn.RateSNN` s on the features whose readouts are the policy's distribution
    parameters (``latent_dim_pi`` of them) and the value (``latent_dim_vf = 1``)."""

    def __init__(self, latent_dim_pi: int, policy_kwargs: dict, value_kwargs: dict):
        super().__init__()
        self.latent_dim_pi, self.latent_dim_vf = latent_dim_pi, 1
        self.policy_net = built_by_policy(RateSNN(out_features=latent_dim_pi, **policy_kwargs))
        self.value_net = built_by_policy(RateSNN(out_features=1, **value_kwargs))

    def forward(self, features: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        return self.forward_actor(features), self.forward_critic(features)

    def forward_actor(self, features: torch.Tensor) -> torch.Tensor:
        return self.policy_net(features)

    def forward_critic(self, features: torch.Tensor) -> torch.Tensor:
        return self.value_net(features)


class RateSnnA2CPolicy(PrecisionOption, CheckedPredict, RateSnnOptions, ActorCriticPolicy):
    """A2C (or PPO) policy whose actor and critic are rate-coded SNNs (module docstring;
    options in :mod:`.rate_options`).

    Supports ``Box`` actions (diagonal Gaussian, mean = readout) and ``Discrete`` ones
    (logits = readout); no gSDE.
    """

    def __init__(self, *args: Any, ortho_init: bool = False, **kwargs: Any):
        if kwargs.get("use_sde"):
            raise ValueError("RateSnnA2CPolicy does not support use_sde=True")
        super().__init__(*args, ortho_init=ortho_init, **kwargs)

    @staticmethod
    def arch_of(hidden: list[int]) -> dict[str, list[int]]:
        return {"pi": list(hidden), "vf": list(hidden)}

    def _build_mlp_extractor(self) -> None:
        if isinstance(self.action_dist, DiagGaussianDistribution):
            latent = get_action_dim(self.action_space)
        elif isinstance(self.action_dist, CategoricalDistribution):
            latent = int(self.action_space.n)
        else:
            raise ValueError(
                f"RateSnnA2CPolicy supports Box and Discrete actions, got {self.action_space}"
            )
        net_kwargs = dict(in_features=self.features_dim, **self._net_kwargs())
        self.mlp_extractor = SpikingMlpExtractor(latent, net_kwargs, net_kwargs).to(self.device)

    def _build(self, lr_schedule: Schedule) -> None:
        super()._build(lr_schedule)
        self.action_net = nn.Identity()
        self.value_net = nn.Identity()
        self.optimizer = self.optimizer_class(
            self.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs
        )

    def _input_network(self) -> tuple[nn.Module, nn.Module]:
        return self.mlp_extractor.policy_net, self.pi_features_extractor


class DnnA2CPolicy(ActorCriticPolicy):
    """SB3's A2C/PPO ``MlpPolicy`` sized like a rate SNN: ``net_arch`` ``pi`` and ``vf`` =
    :data:`..rate_snn.SIZES` ``[size]`` (default ``"small"``, one layer of 128); everything
    else is SB3's. The DNN twin of :class:`RateSnnA2CPolicy`."""

    def __init__(
        self,
        *args: Any,
        size: str = "small",
        net_arch: list[int] | dict[str, list[int]] | None = None,
        **kwargs: Any,
    ):
        if size not in SIZES:
            raise ValueError(f"DnnA2CPolicy: size must be one of {sorted(SIZES)}, got {size!r}")
        self.size = size
        if net_arch is None:
            net_arch = RateSnnA2CPolicy.arch_of(list(SIZES[size]))
        super().__init__(*args, net_arch=net_arch, **kwargs)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(size=self.size)
        return data
