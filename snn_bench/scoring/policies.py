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
from .quantize import quantize_weights

SPIKING_NETWORKS = (PopSanActor, SddpgActor, RateSNN)
"""The spiking actors scoring recognises (8-bit evaluation, NIR export, traces)."""


@dataclass(frozen=True)
class Scored:
    """What scoring needs of a trained model or a released policy.

    Attributes:
        act: one raw observation -> one action (:func:`snn_bench.agents.policy_fn`).
        counted: the network whose operations are counted during the evaluation.
        spiking: the spiking actor (PopSAN, SDDPG or rate SNN), None for a DNN.
        act_8bit: ``act`` with the spiking core's weights quantised to 8 bits (spiking only).
        normalize: the observation as the network's input sees it (for the trace).
    """

    act: Callable[[np.ndarray], np.ndarray]
    counted: torch.nn.Module
    spiking: torch.nn.Module | None
    act_8bit: Callable[[np.ndarray], np.ndarray] | None
    normalize: Callable[[np.ndarray], np.ndarray]

    @classmethod
    def of_model(cls, model: BaseAlgorithm) -> Scored:
        """A trained SB3 model (its ``VecNormalize`` applied by ``policy_fn``)."""
        network = spiking_module(model.policy)
        normalizer = model.get_vec_normalize_env()
        low = quantize_weights(model.policy) if network is not None else None
        return cls(
            act=policy_fn(model),
            counted=model.policy,
            spiking=network,
            act_8bit=policy_fn(model, network=low) if low is not None else None,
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
            act_8bit=policy_fn(quantize_weights(policy)) if network is not None else None,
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
