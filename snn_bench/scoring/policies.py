"""What scoring needs of a policy: how it acts, which network to count, its spiking core.

:class:`Scored` is built from a trained SB3 model (:meth:`Scored.of_model`, its saved
``VecNormalize`` applied as in training) or from an authors' released policy
(:meth:`Scored.of_released`, which applies its own input transformation).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import torch
from stable_baselines3.common.base_class import BaseAlgorithm

from ..agents import PopSanActor, RateSNN, SddpgActor, policy_fn

SPIKING_NETWORKS = (PopSanActor, SddpgActor, RateSNN)
"""The spiking actors scoring recognises (8-bit evaluation, NIR export, traces)."""


@dataclass(frozen=True)
class Scored:
    """What scoring needs of a trained model or a released policy.

    Attributes:
        act: one raw observation -> one action (:func:`snn_bench.agents.policy_fn`).
        counted: the network whose operations are counted during the evaluation.
        spiking: the spiking actor (PopSAN, SDDPG or rate SNN), None for a DNN.
        quantizable: the network whose spiking-core weights the 8-bit evaluation quantises
            (:func:`snn_bench.scoring.quantize.evaluate_quantized`); None for a DNN.
        act_with: ``act_with(network, obs)``: ``act`` with ``network`` (e.g. the 8-bit copy
            of ``quantizable``) in its place, the same input transformation applied.
        normalize: the observation as the network's input sees it (for the trace).
    """

    act: Callable[[np.ndarray], np.ndarray]
    counted: torch.nn.Module
    spiking: torch.nn.Module | None
    quantizable: torch.nn.Module | None
    act_with: Callable[[torch.nn.Module, np.ndarray], np.ndarray]
    normalize: Callable[[np.ndarray], np.ndarray]

    @classmethod
    def of_model(cls, model: BaseAlgorithm) -> Scored:
        """A trained SB3 model (its ``VecNormalize`` applied by ``policy_fn``)."""
        network = spiking_module(model.policy)
        normalizer = model.get_vec_normalize_env()
        return cls(
            act=policy_fn(model),
            counted=model.policy,
            spiking=network,
            quantizable=model.policy if network is not None else None,
            act_with=lambda policy, obs: policy_fn(model, network=policy)(obs),
            normalize=normalizer.normalize_obs if normalizer is not None else _identity,
        )

    @classmethod
    def of_released(cls, policy: torch.nn.Module) -> Scored:
        """A released policy (it applies its own input transformation)."""
        network = spiking_module(policy)
        return cls(
            act=policy_fn(policy),
            counted=policy,
            spiking=network,
            quantizable=policy if network is not None else None,
            act_with=lambda released, obs: policy_fn(released)(obs),
            normalize=_identity,
        )


def _identity(obs: np.ndarray) -> np.ndarray:
    return obs


def spiking_module(network: torch.nn.Module) -> torch.nn.Module | None:
    """The spiking actor inside ``network`` (PopSAN, SDDPG or rate SNN), None for a DNN."""
    for module in network.modules():
        if isinstance(module, SPIKING_NETWORKS):
            return module
    return None
