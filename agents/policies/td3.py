"""TD3 / DDPG policies: the MLP baseline and the spiking actors (PopSAN, SDDPG, rate SNNs).

=======================  ===========================================================
policy                   actor (and critic)
=======================  ===========================================================
``DnnTD3Policy``         SB3's MLP actor (``tanh`` output) and MLP critic
``PopSanTD3Policy``      :class:`..popsan.PopSanActor` (decoder, then ``tanh``); MLP critic
``SddpgPolicy``          :class:`..sddpg.SddpgActor` (spiking, 256-256-256 LIF, T = 5);
                         MLP critic, ``net_arch["qf"]`` = 3 x 512
``RateSnnTD3Policy``     ``tanh`` of a :class:`..rate_snn.RateSNN` readout; critics
                         :class:`..rate_snn.RateSNN` on ``[obs, action]``
=======================  ===========================================================

One extension point for the spiking actors: a :class:`SpikingTD3Policy` subclass sets the
class attribute ``actor_net`` (a module class mapping features ``[batch, obs_dim]`` to actions
in ``[-1, 1]``) and :meth:`SpikingTD3Policy.actor_net_kwargs`; its actor is a
:class:`NetworkTD3Actor` around ``actor_net(**kwargs)``. A subclass of a policy here may set
another ``actor_net`` taking the same arguments (e.g. a benchmark's dense twin of PopSAN).

Extended the SB3 way (subclass the policy, override ``make_actor`` / ``make_critic``, keep
``_get_constructor_parameters`` complete so ``save``/``load`` rebuild the same policy). The
MLP critic is SB3's own, built by SB3's code: a spiking policy and its DNN baseline differ
only in the actor. ``actor_lr_scale`` and the input checks in ``predict``: :mod:`.common`.
Observations: as the env gives them (the registry wraps the env in ``VecNormalize``).
"""

from __future__ import annotations

from typing import Any, ClassVar

import torch
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy, ContinuousCritic
from stable_baselines3.common.preprocessing import get_action_dim
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from stable_baselines3.td3.policies import TD3Policy
from torch import nn

from ..popsan import PopSanActor
from ..rate_snn import RateSNN
from ..sddpg import NAV_INPUT_SCALES, SddpgActor
from .common import ActorLrScale, CheckedPredict, PopSanOptions, built_by_policy, make_optimizer
from .precision_option import PrecisionOption
from .rate_options import RateSnnOptions

SDDPG_NET_ARCH: dict[str, list[int]] = {"pi": [256, 256, 256], "qf": [512, 512, 512]}
"""SDDPG's actor hidden LIF layers and DNN critic (Tang et al., IROS 2020)."""
SDDPG_OUTPUT_BIAS = 0.26
"""Initial bias of the SDDPG actor's output neurons when trained here (see SddpgPolicy)."""


class DnnTD3Policy(ActorLrScale, TD3Policy):
    """SB3's TD3/DDPG ``MlpPolicy`` with the paper's ``net_arch`` ``[256, 256]`` default and
    ``actor_lr_scale`` (:mod:`.common`); everything else is SB3's."""

    def _build(self, lr_schedule: Schedule) -> None:
        super()._build(lr_schedule)
        self.actor.optimizer = make_optimizer(
            self, [(self.actor.parameters(), self.actor_lr_scale)], lr_schedule
        )


class NetworkTD3Actor(BasePolicy):
    """A TD3/DDPG actor around any network: ``mu = net_class(**net_kwargs)``, a module mapping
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
        self.mu = built_by_policy(net_class(**self.net_kwargs))

    @classmethod
    def from_actor_kwargs(
        cls, kwargs: dict[str, Any], net_class: type[nn.Module], net_kwargs: dict[str, Any]
    ) -> NetworkTD3Actor:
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


class SpikingTD3Policy(PrecisionOption, CheckedPredict, DnnTD3Policy):
    """TD3/DDPG policy whose actor is a :class:`NetworkTD3Actor` around
    ``actor_net(**actor_net_kwargs(obs_dim, act_dim, hidden))`` and whose critic is SB3's MLP
    (or what ``make_critic`` builds); ``predict`` validates observations."""

    actor_net: ClassVar[type[nn.Module]]

    def actor_net_kwargs(self, obs_dim: int, act_dim: int, hidden: list[int]) -> dict[str, Any]:
        """Keyword arguments of :attr:`actor_net` for these sizes (``hidden``: the actor's
        ``net_arch``)."""
        raise NotImplementedError

    def make_actor(self, features_extractor: nn.Module | None = None) -> NetworkTD3Actor:
        kwargs = self._update_features_extractor(self.actor_kwargs, features_extractor)
        net_kwargs = self.actor_net_kwargs(
            kwargs["features_dim"], get_action_dim(self.action_space), list(kwargs["net_arch"])
        )
        actor = NetworkTD3Actor.from_actor_kwargs(kwargs, self.actor_net, net_kwargs)
        return actor.to(self.device)

    def _input_network(self) -> tuple[nn.Module, nn.Module]:
        return self.actor.mu, self.actor.features_extractor


class PopSanTD3Policy(PopSanOptions, SpikingTD3Policy):
    """TD3 (and DDPG) policy with a PopSAN actor and SB3's MLP critic (Tang et al., CoRL 2020).

    The actor network is ``actor_net(obs_dim=..., act_dim=..., hidden=net_arch,
    **popsan_kwargs)`` (:class:`..popsan.PopSanActor`: ``enc_pop``, ``dec_pop``,
    ``timesteps``, ``encoder``, ...)."""

    actor_net: ClassVar[type[nn.Module]] = PopSanActor

    def actor_net_kwargs(self, obs_dim: int, act_dim: int, hidden: list[int]) -> dict[str, Any]:
        return dict(obs_dim=obs_dim, act_dim=act_dim, hidden=hidden, **self.popsan_kwargs)


class SddpgPolicy(SpikingTD3Policy):
    """DDPG (or TD3) policy: the SDDPG spiking actor and SB3's MLP critic.

    ``net_arch`` (default :data:`SDDPG_NET_ARCH`): ``pi`` = the actor's hidden LIF widths,
    ``qf`` = the critic's. ``sddpg_kwargs`` go to :class:`..sddpg.SddpgActor` (``timesteps``,
    ``seed``, ``dc``, ``dv``, ``vth``, ``surrogate``, ``scales``, ``signed``,
    ``output_bias``). The observation is the navigation env's, raw (do not normalise it: the
    encoder has fixed scales).

    Initialisation (this project's choice): ``output_bias`` defaults to
    :data:`SDDPG_OUTPUT_BIAS` = 0.26, a constant current that alone makes an output neuron
    fire at 3 of 5 steps, so the actor starts near the middle of the wheel-speed range as a
    ``tanh`` actor does. With PyTorch's default initialisation (Tang et al.'s code) the output
    neurons of most seeds start silent (both wheels at the slowest speed, action -1) and, the
    rectangular surrogate being zero for ``v <= 0``, DDPG's gradient often cannot bring them
    back (the measurements are in the README). ``sddpg_kwargs={"output_bias": None}``
    restores the default.
    """

    actor_net: ClassVar[type[nn.Module]] = SddpgActor
    DEFAULT_NET_ARCH: ClassVar[dict[str, list[int]]] = SDDPG_NET_ARCH

    def __init__(self, *args: Any, sddpg_kwargs: dict[str, Any] | None = None, **kwargs: Any):
        # read by make_actor during __init__
        self.sddpg_kwargs = {"output_bias": SDDPG_OUTPUT_BIAS, **(sddpg_kwargs or {})}
        super().__init__(*args, **kwargs)

    def actor_net_kwargs(self, obs_dim: int, act_dim: int, hidden: list[int]) -> dict[str, Any]:
        inputs = len(self.sddpg_kwargs.get("scales", NAV_INPUT_SCALES))
        if inputs != obs_dim:
            raise ValueError(
                f"SddpgPolicy: the actor's encoder takes {inputs} observations "
                f"(the navigation env's), the env gives {obs_dim}"
            )
        return dict(act_dim=act_dim, hidden=hidden, **self.sddpg_kwargs)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(sddpg_kwargs=self.sddpg_kwargs)
        return data


class TanhRateSNN(RateSNN):
    """A :class:`..rate_snn.RateSNN` whose readout goes through ``tanh``: actions in ``[-1, 1]``."""

    def forward_batch(self, x: torch.Tensor) -> torch.Tensor:
        return torch.tanh(super().forward_batch(x))


class SpikingQCritic(ContinuousCritic):
    """SB3's ``ContinuousCritic`` (forward, ``q1_forward``) with spiking Q-networks: each
    ``qf{i}`` a :class:`..rate_snn.RateSNN` on ``[features, action]`` with one readout neuron."""

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Box,
        features_extractor: nn.Module,
        features_dim: int,
        normalize_images: bool = True,
        n_critics: int = 2,
        share_features_extractor: bool = True,
        *,
        net_kwargs: dict[str, Any],
    ):
        super().__init__(
            observation_space,
            action_space,
            net_arch=[],
            features_extractor=features_extractor,
            features_dim=features_dim,
            normalize_images=normalize_images,
            n_critics=0,
            share_features_extractor=share_features_extractor,
        )
        self.n_critics = n_critics
        in_features = features_dim + get_action_dim(action_space)
        for idx in range(n_critics):
            q_net = built_by_policy(RateSNN(in_features, 1, **net_kwargs))
            self.add_module(f"qf{idx}", q_net)
            self.q_networks.append(q_net)


class RateSnnTD3Policy(RateSnnOptions, SpikingTD3Policy):
    """TD3 (or DDPG) policy with a rate-coded spiking actor (``tanh`` of its readout) and
    rate-coded spiking critics on ``[obs, action]``; options in :mod:`.rate_options`."""

    actor_net: ClassVar[type[nn.Module]] = TanhRateSNN

    def actor_net_kwargs(self, obs_dim: int, act_dim: int, hidden: list[int]) -> dict[str, Any]:
        return dict(in_features=obs_dim, out_features=act_dim, **self._net_kwargs())

    def make_critic(self, features_extractor: nn.Module | None = None) -> SpikingQCritic:
        kwargs = self._update_features_extractor(self.critic_kwargs, features_extractor)
        act_dim = get_action_dim(self.action_space)
        return SpikingQCritic(
            self.observation_space,
            self.action_space,
            kwargs["features_extractor"],
            kwargs["features_dim"],
            kwargs["normalize_images"],
            kwargs["n_critics"],
            kwargs["share_features_extractor"],
            net_kwargs=self._net_kwargs([-1.0] * act_dim, [1.0] * act_dim),
        ).to(self.device)
