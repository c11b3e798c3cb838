"""Stable-Baselines3 policies: PopSAN spiking actors and their DNN baselines.

Extended the SB3 way (subclass the policy, override ``make_actor`` / the action network, keep
``_get_constructor_parameters`` complete so ``save``/``load`` rebuild the same policy). The
critic is SB3's own MLP critic in every case, built by SB3's own code: a spiking policy and its
DNN baseline differ only in the actor.

=====================  ===========  ==========================================================
policy                 algorithms   actor
=====================  ===========  ==========================================================
``DnnTD3Policy``       TD3, DDPG    SB3's MLP actor (``tanh`` output)
``PopSanTD3Policy``    TD3, DDPG    :class:`.popsan.PopSanActor` (decoder, then ``tanh``)
``DnnSACPolicy``       SAC          SB3's MLP squashed Gaussian
``PopSanSACPolicy``    SAC          mean = PopSAN decoder output (no ``tanh``); log-std = DNN
                                    ``obs -> 256 -> 256 -> act`` clamped to ``[-20, 2]``;
                                    SB3's squashed Gaussian
``DnnPPOPolicy``       PPO          SB3's MLP Gaussian, free log-std (init -0.5)
``PopSanPPOPolicy``    PPO          mean = ``tanh`` of the PopSAN decoder; free log-std
                                    initialised to -0.5
=====================  ===========  ==========================================================

(Tang et al., CoRL 2020, for the PopSAN heads.) ``net_arch`` (default ``[256, 256]``, the
paper's) gives the critic's hidden sizes and the actor's: the MLP actor's layers, or PopSAN's
hidden LIF layers. ``popsan_kwargs`` go to :class:`.popsan.PopSanActor` (``enc_pop``,
``dec_pop``, ``timesteps``, ``encoder``, ...).

Separate actor and critic learning rates (the papers use e.g. 1e-4 and 1e-3; SB3 has one
``learning_rate`` that it re-applies to every optimizer before each update): every policy here
takes ``actor_lr_scale``; the actor's parameters step with ``learning_rate * actor_lr_scale``,
the critic's with ``learning_rate``. It is stored as ``lr_scale`` in the optimizer's parameter
groups (so it survives SB3's learning-rate updates and is saved with the optimizer state) and
applied by step hooks, for any ``optimizer_class``. PopSAN SAC's log-std head learns at the
critic's rate, as in Tang et al.'s code (``sac_cuda_norm.py``: ``pi_std_optimizer`` uses
``q_lr``).

Observations: these policies take them as the env gives them. The registry
(:mod:`.registry`) wraps every agent's env, spiking or not, in SB3's ``VecNormalize``
(z-score with running statistics, clipped to +-3), which is what PopSAN's encoder expects.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Iterable
from typing import Any, ClassVar

import torch
from gymnasium import spaces
from stable_baselines3.common.policies import ActorCriticPolicy, BasePolicy
from stable_baselines3.common.preprocessing import get_action_dim
from stable_baselines3.common.torch_layers import MlpExtractor
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from stable_baselines3.sac.policies import LOG_STD_MAX, LOG_STD_MIN, SACPolicy
from stable_baselines3.sac.policies import Actor as SacActor
from stable_baselines3.td3.policies import TD3Policy
from torch import nn

from .popsan import PopSanActor

PAPER_NET_ARCH = [256, 256]
"""Hidden sizes of PopSAN's actor and critic (Tang et al., CoRL 2020)."""

PPO_LOG_STD_INIT = -0.5
"""Initial log-std of the PPO Gaussian (Tang et al.'s PPO code)."""


def _check_scale(value: float) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"actor_lr_scale must be a positive number, got {value}")
    return value


def _scale_lrs(optimizer: torch.optim.Optimizer, args: tuple, kwargs: dict) -> None:
    optimizer.unscaled_lrs = [group["lr"] for group in optimizer.param_groups]
    for group in optimizer.param_groups:
        group["lr"] = group["lr"] * group.get("lr_scale", 1.0)


def _restore_lrs(optimizer: torch.optim.Optimizer, args: tuple, kwargs: dict) -> None:
    for group, lr in zip(optimizer.param_groups, optimizer.unscaled_lrs, strict=True):
        group["lr"] = lr


def make_optimizer(
    policy: BasePolicy,
    groups: Iterable[tuple[Iterable[nn.Parameter], float]],
    lr_schedule: Schedule,
) -> torch.optim.Optimizer:
    """``policy.optimizer_class`` over parameter groups ``(params, lr_scale)``, whose step
    uses ``lr * lr_scale`` for each group whatever ``lr`` SB3 sets."""
    param_groups = [{"params": list(params), "lr_scale": scale} for params, scale in groups]
    optimizer = policy.optimizer_class(
        [group for group in param_groups if group["params"]],
        lr=lr_schedule(1),
        **policy.optimizer_kwargs,
    )
    optimizer.register_step_pre_hook(_scale_lrs)
    optimizer.register_step_post_hook(_restore_lrs)
    return optimizer


class _ActorLrScale:
    """Policy mixin: ``net_arch`` defaults to :attr:`DEFAULT_NET_ARCH` and ``actor_lr_scale``
    (validated, saved with the policy) is set before SB3's ``__init__`` builds the
    optimizers in ``_build``."""

    DEFAULT_NET_ARCH: ClassVar[list[int] | dict[str, list[int]]] = PAPER_NET_ARCH

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Box,
        lr_schedule: Schedule,
        net_arch: list[int] | dict[str, list[int]] | None = None,
        *,
        actor_lr_scale: float = 1.0,
        **kwargs: Any,
    ):
        self.actor_lr_scale = _check_scale(actor_lr_scale)
        if net_arch is None:
            net_arch = copy.deepcopy(self.DEFAULT_NET_ARCH)
        super().__init__(observation_space, action_space, lr_schedule, net_arch, **kwargs)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(actor_lr_scale=self.actor_lr_scale)
        return data


class _PopSanOptions:
    """Policy mixin: ``popsan_kwargs`` for :class:`.popsan.PopSanActor`, kept (and saved)
    before SB3's ``__init__`` builds the actor."""

    def __init__(self, *args: Any, popsan_kwargs: dict[str, Any] | None = None, **kwargs: Any):
        self.popsan_kwargs = dict(popsan_kwargs or {})
        super().__init__(*args, **kwargs)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(popsan_kwargs=self.popsan_kwargs)
        return data


# ------------------------------------------------------------------------------ TD3 / DDPG


class DnnTD3Policy(_ActorLrScale, TD3Policy):
    """SB3's TD3/DDPG ``MlpPolicy`` with the paper's ``net_arch`` ``[256, 256]`` default and
    ``actor_lr_scale`` (see the module docstring); everything else is SB3's."""

    def _build(self, lr_schedule: Schedule) -> None:
        super()._build(lr_schedule)
        self.actor.optimizer = make_optimizer(
            self, [(self.actor.parameters(), self.actor_lr_scale)], lr_schedule
        )


class SpikingTD3Actor(BasePolicy):
    """TD3/DDPG actor whose network ``mu`` is ``net_class(**net_kwargs)``, a module mapping
    features ``[batch, features_dim]`` to actions in ``[-1, 1]``; deterministic."""

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Box,
        features_extractor: nn.Module,
        features_dim: int,
        normalize_images: bool = True,
        *,
        net_class: type[nn.Module],
        net_kwargs: dict[str, Any],
    ):
        super().__init__(
            observation_space,
            action_space,
            features_extractor=features_extractor,
            normalize_images=normalize_images,
            squash_output=True,
        )
        self.features_dim = features_dim
        self.net_class, self.net_kwargs = net_class, dict(net_kwargs)
        self.mu = net_class(**self.net_kwargs)

    @classmethod
    def from_actor_kwargs(
        cls, kwargs: dict[str, Any], net_class: type[nn.Module], net_kwargs: dict[str, Any]
    ) -> SpikingTD3Actor:
        """The actor a TD3 policy's ``make_actor`` builds from its ``actor_kwargs`` (after
        ``_update_features_extractor``), with network ``net_class(**net_kwargs)``."""
        return cls(
            kwargs["observation_space"],
            kwargs["action_space"],
            kwargs["features_extractor"],
            kwargs["features_dim"],
            kwargs["normalize_images"],
            net_class=net_class,
            net_kwargs=net_kwargs,
        )

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            features_dim=self.features_dim,
            features_extractor=self.features_extractor,
            net_class=self.net_class,
            net_kwargs=self.net_kwargs,
        )
        return data

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.mu(self.extract_features(obs, self.features_extractor))

    def _predict(self, observation: PyTorchObs, deterministic: bool = False) -> torch.Tensor:
        return self(observation)


class PopSanTD3Policy(_PopSanOptions, DnnTD3Policy):
    """TD3 (and DDPG) policy with a PopSAN actor and SB3's MLP critic.

    The actor network is ``actor_net(obs_dim=..., act_dim=..., hidden=net_arch,
    **popsan_kwargs)``; a subclass may set another ``actor_net`` taking those arguments."""

    actor_net: ClassVar[type[nn.Module]] = PopSanActor

    def make_actor(self, features_extractor: nn.Module | None = None) -> SpikingTD3Actor:
        kwargs = self._update_features_extractor(self.actor_kwargs, features_extractor)
        net_kwargs = dict(
            obs_dim=kwargs["features_dim"],
            act_dim=get_action_dim(self.action_space),
            hidden=kwargs["net_arch"],
            **self.popsan_kwargs,
        )
        actor = SpikingTD3Actor.from_actor_kwargs(kwargs, self.actor_net, net_kwargs)
        return actor.to(self.device)


# ------------------------------------------------------------------------------------- SAC


class DnnSACPolicy(_ActorLrScale, SACPolicy):
    """SB3's SAC ``MlpPolicy`` (``net_arch`` ``[256, 256]``) with ``actor_lr_scale``."""

    def _actor_groups(self) -> list[tuple[Iterable[nn.Parameter], float]]:
        """The actor's parameter groups with their learning-rate scales."""
        return [(self.actor.parameters(), self.actor_lr_scale)]

    def _build(self, lr_schedule: Schedule) -> None:
        super()._build(lr_schedule)
        self.actor.optimizer = make_optimizer(self, self._actor_groups(), lr_schedule)


class PopSanSACActor(SacActor):
    """SAC actor: Gaussian mean from a :class:`.popsan.PopSanActor` decoder (``mu``, before
    ``tanh``), log-std from SB3's MLP head (``latent_pi`` then ``log_std``, clamped to
    ``[LOG_STD_MIN, LOG_STD_MAX] = [-20, 2]``), squashed by SB3's
    ``SquashedDiagGaussianDistribution``. gSDE is not supported."""

    def __init__(self, *args: Any, popsan_kwargs: dict[str, Any] | None = None, **kwargs: Any):
        super().__init__(*args, **kwargs)
        if self.use_sde:
            raise ValueError("PopSanSACPolicy does not support use_sde=True")
        self.popsan_kwargs = dict(popsan_kwargs or {})
        self.mu = PopSanActor(
            self.features_dim,
            get_action_dim(self.action_space),
            hidden=self.net_arch,
            **self.popsan_kwargs,
        )

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(popsan_kwargs=self.popsan_kwargs)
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


class PopSanSACPolicy(_PopSanOptions, DnnSACPolicy):
    """SAC policy with a PopSAN Gaussian mean, a DNN log-std head and SB3's MLP critics."""

    def make_actor(self, features_extractor: nn.Module | None = None) -> PopSanSACActor:
        kwargs = self._update_features_extractor(self.actor_kwargs, features_extractor)
        return PopSanSACActor(**kwargs, popsan_kwargs=self.popsan_kwargs).to(self.device)

    def _actor_groups(self) -> list[tuple[Iterable[nn.Parameter], float]]:
        std_head = [*self.actor.latent_pi.parameters(), *self.actor.log_std.parameters()]
        return [(self.actor.mu.parameters(), self.actor_lr_scale), (std_head, 1.0)]


# ------------------------------------------------------------------------------------- PPO


class DnnPPOPolicy(_ActorLrScale, ActorCriticPolicy):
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


class PopSanPPOPolicy(_PopSanOptions, DnnPPOPolicy):
    """PPO policy: Gaussian mean ``tanh(PopSAN decoder)`` (the ``action_net``, fed the
    features directly), free log-std (init -0.5), SB3's MLP value network. The ``pi`` part of
    ``net_arch`` gives PopSAN's hidden sizes; SB3's orthogonal init applies to the critic."""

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
        self.action_net = PopSanActor(
            self.features_dim,
            get_action_dim(self.action_space),
            hidden=_branch(self.net_arch, "pi"),
            **self.popsan_kwargs,
        ).to(self.device)
        self.optimizer = self._make_optimizer(lr_schedule)


def _branch(net_arch: list[int] | dict[str, list[int]], key: str) -> list[int]:
    """The ``pi`` or ``vf`` hidden sizes of an SB3 actor-critic ``net_arch``."""
    return list(net_arch[key] if isinstance(net_arch, dict) else net_arch)
