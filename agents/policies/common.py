"""What the policies share: the paper's layer sizes, separate actor and critic learning rates,
and input validation in ``predict`` only.

Separate actor and critic learning rates (the papers use e.g. 1e-4 and 1e-3; SB3 has one
``learning_rate`` that it re-applies to every optimizer before each update): every policy
takes ``actor_lr_scale``; the actor's parameters step with ``learning_rate * actor_lr_scale``,
the critic's with ``learning_rate``. It is stored as ``lr_scale`` in the optimizer's parameter
groups (so it survives SB3's learning-rate updates and is saved with the optimizer state) and
applied by step hooks, for any ``optimizer_class``.

Optimiser: off-policy policies default to PyTorch's fused Adam (:data:`FUSED_ADAM`), the
same update as SB3's default Adam within float32 rounding, several times faster a step; torch's
Adam runs as :class:`InputMajorAdam` (no copy of an input-major weight's gradient).

Input checks. The spiking networks validate what a user feeds them
(:class:`..common.CheckedNetwork`); inside a policy that check belongs to ``predict``, not to
every training forward pass. The policies mark the networks they build with
:func:`built_by_policy` and, through :class:`CheckedPredict`, validate each observation batch
``predict`` gets, with the same errors.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Iterable
from typing import Any, ClassVar

import torch
from gymnasium import spaces
from stable_baselines3.common.policies import ActorCriticPolicy, BaseModel, BasePolicy
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from torch import nn

from ..common import CheckedNetwork

PAPER_NET_ARCH = [256, 256]
"""Hidden sizes of PopSAN's actor and critic (Tang et al., CoRL 2020)."""


def built_by_policy(net: nn.Module) -> nn.Module:
    """``net``, its per-call input check turned off if it is a :class:`..common.CheckedNetwork`
    (the policy checks observations in ``predict`` instead)."""
    if isinstance(net, CheckedNetwork):
        net.check_inputs = False
    return net


class CheckedPredict:
    """Policy mixin: ``predict`` validates each observation batch with the
    :meth:`..common.CheckedNetwork.check` of the network that first sees it (ValueError for
    a wrong shape or dtype or NaN/inf); training forward passes skip it."""

    def _input_network(self) -> tuple[nn.Module, nn.Module]:
        """The network the observation features reach first and the features extractor."""
        raise NotImplementedError

    def _predict(self, observation: PyTorchObs, deterministic: bool = False) -> torch.Tensor:
        net, extractor = self._input_network()
        if isinstance(net, CheckedNetwork):
            net.check(BaseModel.extract_features(self, observation, extractor))
        return super()._predict(observation, deterministic)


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
    uses ``lr * lr_scale`` for each group whatever ``lr`` SB3 sets; torch's Adam (SB3's
    default) as :class:`InputMajorAdam`, the same update."""
    param_groups = [{"params": list(params), "lr_scale": scale} for params, scale in groups]
    cls = policy.optimizer_class
    optimizer = (InputMajorAdam if cls is torch.optim.Adam else cls)(
        [group for group in param_groups if group["params"]],
        lr=lr_schedule(1),
        **policy.optimizer_kwargs,
    )
    optimizer.register_step_pre_hook(_scale_lrs)
    optimizer.register_step_post_hook(_restore_lrs)
    return optimizer


class InputMajorAdam(torch.optim.Adam):
    """torch's Adam, stepping each 2-D parameter laid out input-major (the memory of a
    contiguous transpose, as PopSAN's layer weights are: strides ``(1, rows)``) through the
    transposed views of it, its gradient and its moments, which are contiguous: the same
    elementwise update on the same memory, bit for bit (tested). torch's fused CPU kernel
    (2.13) copies every non-contiguous gradient into a contiguous tensor it then leaves unused:
    0.29 ms of a 0.56 ms actor step for PopSAN SAC on the hexapod (a 2-core AMD EPYC). It
    rewrites the lists torch's private ``Adam._init_group`` fills (so a torch that changes that
    method shows in ``tests/agents/test_fused_optimizer.py``)."""

    def _init_group(self, group, params, grads, exp_avgs, exp_avg_sqs, *rest):
        has_complex = super()._init_group(group, params, grads, exp_avgs, exp_avg_sqs, *rest)
        lists = [params, grads, exp_avgs, exp_avg_sqs]
        if group["amsgrad"]:
            lists.append(rest[0])  # max_exp_avg_sqs
        for i, p in enumerate(params):
            input_major = p.dim() == 2 and not p.is_contiguous() and p.t().is_contiguous()
            if input_major and all(values[i].stride() == p.stride() for values in lists):
                for values in lists:
                    values[i] = values[i].t()
        return has_complex


FUSED_ADAM: dict[str, Any] = {"fused": True}
"""The off-policy policies' default ``optimizer_kwargs`` (with SB3's default Adam): PyTorch's
fused Adam, one kernel over all parameters instead of a dozen small ops per parameter (on a
2-core AMD EPYC: 0.47 ms instead of 2.95 ms a step for PopSAN SAC's actor, 0.15 instead of
0.51 ms for the MLP's). The same update up to float32 rounding (tested)."""


class ActorLrScale:
    """Policy mixin: ``net_arch`` defaults to :attr:`DEFAULT_NET_ARCH` and ``actor_lr_scale``
    (validated, saved with the policy) is set before SB3's ``__init__`` builds the
    optimizers in ``_build``. Off-policy (TD3/DDPG/SAC) policies left with SB3's Adam and no
    ``optimizer_kwargs`` get :data:`FUSED_ADAM`; on-policy ones keep SB3's (its Adam
    ``eps``)."""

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
        if (
            kwargs.get("optimizer_kwargs") is None
            and kwargs.get("optimizer_class", torch.optim.Adam) is torch.optim.Adam
            and not isinstance(self, ActorCriticPolicy)
        ):
            kwargs["optimizer_kwargs"] = dict(FUSED_ADAM)
        super().__init__(observation_space, action_space, lr_schedule, net_arch, **kwargs)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(actor_lr_scale=self.actor_lr_scale)
        return data


class PopSanOptions:
    """Policy mixin: ``popsan_kwargs`` for the PopSAN actor network, kept (and saved) before
    SB3's ``__init__`` builds the actor."""

    def __init__(self, *args: Any, popsan_kwargs: dict[str, Any] | None = None, **kwargs: Any):
        self.popsan_kwargs = dict(popsan_kwargs or {})
        super().__init__(*args, **kwargs)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(popsan_kwargs=self.popsan_kwargs)
        return data
