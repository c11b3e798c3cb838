"""The agent registry: every agent's name, SB3 algorithm, policy and published hyperparameters.

:data:`AGENTS` maps each agent name to an :class:`AgentSpec`; :func:`make_model` builds the
Stable-Baselines3 model for an env::

    from snn_bench.agents import AGENTS, make_model
    sorted(AGENTS)                     # ['a2c', 'ddpg', 'ddpg-nav', 'popsan-ddpg', ...]
    model = make_model("popsan-td3", "SnnBench/HalfCheetah-v0", seed=0, learning_starts=1000)
    model.learn(100_000)

Every built-in agent is one row of :data:`BUILTIN_AGENTS` (this file is the one place to find
an agent):

=====================  =========  =======================  ====================================
agent                  algorithm  policy                   hyperparameters (``configs/``)
=====================  =========  =======================  ====================================
``popsan-td3``         TD3        ``PopSanTD3Policy``      ``td3.yaml`` (Tang et al., CoRL 2020)
``td3``                TD3        ``DnnTD3Policy``         ``td3.yaml``: PopSAN's DNN baseline
``popsan-ddpg``        DDPG       ``PopSanTD3Policy``      ``ddpg.yaml``
``ddpg``               DDPG       ``DnnTD3Policy``         ``ddpg.yaml``
``popsan-sac``         SAC        ``PopSanSACPolicy``      ``sac.yaml``
``sac``                SAC        ``DnnSACPolicy``         ``sac.yaml``
``popsan-ppo``         PPO        ``PopSanPPOPolicy``      ``ppo.yaml``
``ppo``                PPO        ``DnnPPOPolicy``         ``ppo.yaml``
``sddpg``              DDPG       ``SddpgPolicy``          ``sddpg.yaml`` (Tang et al., IROS
                                                           2020); raw observations
``ddpg-nav``           DDPG       ``DnnTD3Policy``, MLP    ``sddpg.yaml``: SDDPG's DNN baseline
                                  actor 256-256-256        on the navigation envs
``snn-td3-poisson``    TD3        ``RateSnnTD3Policy``     ``td3.yaml`` (``td3``'s values), the
``snn-td3-linif``                                          networks' ``policy_kwargs`` below
``snn-a2c-poisson``    A2C        ``RateSnnA2CPolicy``     ``a2c.yaml``
``snn-a2c-linif``
``a2c``                A2C        ``DnnA2CPolicy``         ``a2c.yaml``: the DNN twin of
                                                           ``snn-a2c-*``
=====================  =========  =======================  ====================================

The rate-SNN agents (the seed paper on arm reach, :data:`RATE_SNN_SOURCE`) take
``policy_kwargs`` ``size`` (``"small"`` / ``"large"``), ``timesteps`` (4, 8 or 16; default 8)
and, for Poisson input, ``obs_bounds`` (default ``(-3, 3)``: observations are clipped to
``+-OBS_CLIP``). Their TD3 DNN twin is ``td3`` with ``policy_kwargs={"net_arch": [128]}``
(``[128, 128]`` for ``large``): the same values of ``td3.yaml`` and SB3's MLP actor and critic
of the SNNs' sizes. ``ddpg`` keeps PopSAN's values; ``ddpg-nav`` is the baseline that shares
SDDPG's.

Hyperparameters live in YAML files in ``configs/`` (one per algorithm, shared by a spiking agent
and its DNN baseline so that only the actor differs), each value with its published source.
A file holds ``algorithm`` (the SB3 class name, checked), ``sources`` (citations),
``hyperparameters`` (SB3 keyword arguments of the algorithm, plus the keys of
:data:`EXTRA_KEYS`) and optionally ``env_overrides`` (per env id, merged over the defaults;
e.g. Naya et al.'s hexapod values). Nested dicts (``policy_kwargs``) merge key by key.

Observation normalisation (the same for every agent, spiking or not): :func:`make_model` wraps
the env in SB3's ``VecNormalize`` (z-score with running mean and variance, clipped to
``+-OBS_CLIP`` = 3, rewards untouched), the normalisation PopSAN's encoder expects (Tang et
al.'s code keeps the same running statistics in its replay buffer and normalises at sampling
time, which is what SB3's off-policy algorithms do with ``VecNormalize``). Chosen over a
normaliser inside the policy because it is SB3's maintained implementation, treats actor and
critic, spiking and DNN agents identically, updates its statistics from every env step
(random warm-up steps included) and keeps the policies stateless. The statistics are therefore
not inside the model file: :func:`save_model` / :func:`load_model` save and restore both, and
:func:`.inference.policy_fn` applies them when a trained model acts.
Exception: a config may set ``normalize_obs: false`` (SDDPG and its DNN baseline, whose
encoder has fixed scales for the raw navigation observation, as in Tang et al., IROS 2020).

Adding an agent: ``register_agent(AgentSpec.from_config(name, algorithm, policy, spiking=...,
config="my.yaml", description=...))`` (the YAML beside the agents), or an ``AgentSpec`` built
directly.
"""

from __future__ import annotations

import copy
import inspect
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import yaml
from stable_baselines3 import A2C, DDPG, PPO, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv, VecNormalize

from . import cpu_gemm
from .common import CheckedNetwork
from .policies import (
    DnnA2CPolicy,
    DnnPPOPolicy,
    DnnSACPolicy,
    DnnTD3Policy,
    PopSanPPOPolicy,
    PopSanSACPolicy,
    PopSanTD3Policy,
    RateSnnA2CPolicy,
    RateSnnTD3Policy,
    SddpgPolicy,
)
from .precision import check_precision
from .rate_snn import SIZES

CONFIG_DIR = Path(__file__).resolve().parent / "configs"
OBS_CLIP = 3.0
"""Normalised observations are clipped to ``[-OBS_CLIP, OBS_CLIP]`` (Tang et al.)."""

EXTRA_KEYS = {
    "action_noise": "std of Gaussian exploration noise (off-policy), fraction of the [-1, 1] range",
    "n_envs": "number of parallel envs when the env is given by id",
    "normalize_obs": "wrap the env in VecNormalize (default true); false for fixed-scale encoders",
    "precision": "spike x weight products of a spiking agent: fp32 (default, exact) or bf16",
}
"""Hyperparameter keys that are not SB3 algorithm arguments."""

TOP_LEVEL_KEYS = {"algorithm", "sources", "hyperparameters", "env_overrides"}


@dataclass(frozen=True)
class AgentSpec:
    """One registered agent.

    Attributes:
        name: registry name, e.g. ``"popsan-td3"``.
        algorithm: the SB3 algorithm class (``TD3``, ``DDPG``, ``SAC``, ``PPO``, ...).
        policy: the SB3 policy class.
        spiking: whether the actor is a spiking network.
        hyperparameters: default algorithm keyword arguments (plus :data:`EXTRA_KEYS`).
        env_overrides: per env id, values merged over ``hyperparameters``.
        description: one line for listings.
        citation: where the network and the values come from.
    """

    name: str
    algorithm: type[BaseAlgorithm]
    policy: type[BasePolicy]
    spiking: bool
    hyperparameters: Mapping[str, Any]
    env_overrides: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    description: str = ""
    citation: str = ""

    @classmethod
    def from_config(
        cls,
        name: str,
        algorithm: type[BaseAlgorithm],
        policy: type[BasePolicy],
        *,
        spiking: bool,
        config: str,
        description: str = "",
        policy_kwargs: Mapping[str, Any] | None = None,
        citation: str | None = None,
    ) -> AgentSpec:
        """A spec whose hyperparameters and citation come from ``configs/<config>``.

        ``policy_kwargs`` (if given) replace the config's, all but its ``actor_lr_scale``
        (the one learning-rate setting a network variant shares with its config);
        ``citation`` (if given) is appended to the config's sources.

        Raises:
            ValueError: the config's ``algorithm`` is not ``algorithm``, or a bad config.
        """
        data = load_config(config)
        if data["algorithm"] != algorithm.__name__:
            raise ValueError(
                f"{config}: algorithm {data['algorithm']!r} does not match {algorithm.__name__}"
            )
        hyperparameters = data["hyperparameters"]
        if policy_kwargs is not None:
            shared = hyperparameters.get("policy_kwargs", {})
            kept = {k: v for k, v in shared.items() if k == "actor_lr_scale"}
            hyperparameters["policy_kwargs"] = kept | copy.deepcopy(dict(policy_kwargs))
        sources = [*data["sources"], *([citation] if citation else [])]
        return cls(
            name=name,
            algorithm=algorithm,
            policy=policy,
            spiking=spiking,
            hyperparameters=hyperparameters,
            env_overrides=data.get("env_overrides", {}),
            description=description,
            citation="; ".join(sources),
        )

    def resolved_hyperparameters(
        self, env_id: str | None = None, overrides: Mapping[str, Any] | None = None
    ) -> dict[str, Any]:
        """Defaults, then the overrides for ``env_id``, then ``overrides`` (a new dict).

        Raises:
            ValueError: an override key that is neither an argument of the algorithm nor in
                :data:`EXTRA_KEYS`.
        """
        allowed = _algorithm_arguments(self.algorithm) | set(EXTRA_KEYS)
        unknown = sorted(set(overrides or {}) - allowed)
        if unknown:
            raise ValueError(
                f"agent {self.name!r}: unknown hyperparameter(s) {unknown}; "
                f"{self.algorithm.__name__} takes {sorted(allowed)}"
            )
        merged = _merge(self.hyperparameters, self.env_overrides.get(env_id or "", {}))
        return _merge(merged, overrides or {})

    def make_model(self, env: str | gym.Env | VecEnv, **overrides: Any) -> BaseAlgorithm:
        """The SB3 model of this agent on ``env`` (an env id, an env or a VecEnv), its
        observations normalised by ``VecNormalize``; ``overrides`` as
        :meth:`resolved_hyperparameters` (e.g. ``seed=0``, ``learning_starts=100``,
        ``policy_kwargs={"popsan_kwargs": {"timesteps": 8}}``)."""
        hp = self.resolved_hyperparameters(_env_id(env), overrides)
        self._apply_precision(hp)
        n_envs = hp.pop("n_envs", 1)
        venv = _vectorized(env, n_envs, hp.get("seed"))
        if hp.pop("normalize_obs", True):
            venv = _normalized(venv, hp.get("gamma", 0.99))
        sigma = hp.pop("action_noise", None)
        if sigma is not None:
            act_dim = int(np.prod(venv.action_space.shape))
            hp["action_noise"] = NormalActionNoise(np.zeros(act_dim), np.full(act_dim, sigma))
        return routed_products(self.algorithm(self.policy, venv, **hp))

    def _apply_precision(self, hp: dict[str, Any]) -> None:
        """Move the ``precision`` hyperparameter into a spiking agent's ``policy_kwargs``.

        Raises:
            ValueError: a value not in :data:`.precision.PRECISIONS`, or ``"bf16"`` for an
                agent without a spiking network (``"fp32"`` is accepted and changes nothing).
        """
        precision = hp.pop("precision", None)
        if precision is None:
            return
        check_precision(precision, f"agent {self.name!r}")
        if self.spiking:
            hp["policy_kwargs"] = {**hp.get("policy_kwargs", {}), "precision": precision}
        elif precision != "fp32":
            raise ValueError(
                f"agent {self.name!r}: precision={precision!r} applies to spiking agents only; "
                "this one has no spiking network (use fp32 or leave it unset)"
            )


AGENTS: dict[str, AgentSpec] = {}
"""Every registered agent by name (add with :func:`register_agent`)."""


def register_agent(spec: AgentSpec) -> AgentSpec:
    """Add ``spec`` to :data:`AGENTS`.

    Raises:
        ValueError: the name is taken.
    """
    if spec.name in AGENTS:
        raise ValueError(f"agent {spec.name!r} is already registered")
    AGENTS[spec.name] = spec
    return spec


def agent_spec(name: str) -> AgentSpec:
    """The spec registered as ``name``.

    Raises:
        ValueError: unknown name (the message lists the known ones).
    """
    if name not in AGENTS:
        raise ValueError(f"unknown agent {name!r}; known agents: {sorted(AGENTS)}")
    return AGENTS[name]


def make_model(name: str, env: str | gym.Env | VecEnv, **overrides: Any) -> BaseAlgorithm:
    """``agent_spec(name).make_model(env, **overrides)``: the SB3 model of agent ``name``."""
    return agent_spec(name).make_model(env, **overrides)


def save_model(model: BaseAlgorithm, path: str | Path) -> None:
    """Save ``model`` to ``path`` (SB3 zip) and its ``VecNormalize`` statistics beside it
    (``<path>.vecnormalize.pkl``)."""
    path = Path(path)
    model.save(path)
    normalizer = model.get_vec_normalize_env()
    if normalizer is not None:
        normalizer.save(_stats_path(path))


def load_model(name: str, path: str | Path, env: str | gym.Env | VecEnv) -> BaseAlgorithm:
    """Load what :func:`save_model` wrote for agent ``name``, on ``env`` (wrapped in the saved
    ``VecNormalize``, frozen: ``training=False``)."""
    spec = agent_spec(name)
    path = Path(path)
    venv = _vectorized(env, 1, None)
    stats = _stats_path(path)
    if stats.exists():
        venv = VecNormalize.load(str(stats), venv)
        venv.training = False
    return routed_products(spec.algorithm.load(path, env=venv))


def routed_products(model: BaseAlgorithm) -> BaseAlgorithm:
    """``model``, the plain ``nn.Linear`` layers of its policy multiplying through
    :func:`.cpu_gemm.route_linears` (oneDNN on CPUs where MKL runs below the core's
    instructions; else unchanged). Its spiking networks pick their own products."""
    cpu_gemm.route_linears(model.policy, skip=(CheckedNetwork,))
    return model


def load_config(filename: str) -> dict[str, Any]:
    """The validated content of ``configs/<filename>`` (a fresh copy).

    Raises:
        ValueError: missing file, malformed YAML, or a bad top-level structure.
    """
    return _merge(_read_config(filename), {})


@cache
def _read_config(filename: str) -> dict[str, Any]:
    path = CONFIG_DIR / filename
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ValueError(f"cannot read agent config {path}: {exc}") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a mapping at the top level")
    missing = {"algorithm", "sources", "hyperparameters"} - set(data)
    extra = set(data) - TOP_LEVEL_KEYS
    if missing or extra:
        raise ValueError(f"{path}: missing keys {sorted(missing)}, unknown keys {sorted(extra)}")
    if not isinstance(data["hyperparameters"], dict):
        raise ValueError(f"{path}: hyperparameters must be a mapping")
    if not all(isinstance(v, dict) for v in data.get("env_overrides", {}).values()):
        raise ValueError(f"{path}: each env_overrides entry must be a mapping")
    return data


def _merge(base: Mapping[str, Any], update: Mapping[str, Any]) -> dict[str, Any]:
    """Deep copy of ``base`` with ``update`` merged in (dicts key by key)."""
    out = copy.deepcopy(dict(base))
    for key, value in update.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


@cache
def _algorithm_arguments(algorithm: type[BaseAlgorithm]) -> frozenset[str]:
    params = inspect.signature(algorithm.__init__).parameters
    return frozenset(params) - {"self", "policy", "env", "_init_setup_model"}


def _env_id(env: str | gym.Env | VecEnv) -> str | None:
    if isinstance(env, str):
        return env
    spec = env.get_attr("spec", indices=[0])[0] if isinstance(env, VecEnv) else env.spec
    return spec.id if spec is not None else None


def _vectorized(env: str | gym.Env | VecEnv, n_envs: int, seed: int | None) -> VecEnv:
    if isinstance(env, VecEnv):
        return env
    if isinstance(env, str):
        return make_vec_env(env, n_envs=n_envs, seed=seed)
    return DummyVecEnv([lambda: env])


def _normalized(venv: VecEnv, gamma: float) -> VecEnv:
    if isinstance(venv, VecNormalize):
        return venv
    return VecNormalize(venv, norm_obs=True, norm_reward=False, clip_obs=OBS_CLIP, gamma=gamma)


def _stats_path(path: Path) -> Path:
    return path.with_name(path.name + ".vecnormalize.pkl")


RATE_SNN_SOURCE = (
    'the seed paper on arm reach, "Spiking neural networks for robotic arm reaching with '
    'reinforcement learning" (venue not given)'
)
"""Citation of the rate-coded SNN agents' networks (the paper's title; its venue is unknown),
added to the TD3 variants (``a2c.yaml`` cites it already)."""

_POPSAN = "PopSAN actor (population-coded spiking, T=5) with an MLP critic"
_DNN = "MLP actor and critic, the DNN baseline of"
_LINIF = {"encoder": "linif", "size": "small", "timesteps": 8}
_POISSON = {**_LINIF, "encoder": "poisson", "obs_bounds": [-OBS_CLIP, OBS_CLIP]}
_RATE = "encoder, IF layers of 128, non-firing LIF readout"

BUILTIN_AGENTS: tuple[dict[str, Any], ...] = (
    # PopSAN (Tang et al., CoRL 2020) and its DNN baselines: one config per algorithm
    dict(name="popsan-td3", algorithm=TD3, policy=PopSanTD3Policy, spiking=True,
         config="td3.yaml", description=f"TD3: {_POPSAN}"),
    dict(name="td3", algorithm=TD3, policy=DnnTD3Policy, spiking=False,
         config="td3.yaml", description=f"TD3: {_DNN} popsan-td3"),
    dict(name="popsan-ddpg", algorithm=DDPG, policy=PopSanTD3Policy, spiking=True,
         config="ddpg.yaml", description=f"DDPG: {_POPSAN}"),
    dict(name="ddpg", algorithm=DDPG, policy=DnnTD3Policy, spiking=False,
         config="ddpg.yaml", description=f"DDPG: {_DNN} popsan-ddpg"),
    dict(name="popsan-sac", algorithm=SAC, policy=PopSanSACPolicy, spiking=True,
         config="sac.yaml", description=f"SAC: {_POPSAN}"),
    dict(name="sac", algorithm=SAC, policy=DnnSACPolicy, spiking=False,
         config="sac.yaml", description=f"SAC: {_DNN} popsan-sac"),
    dict(name="popsan-ppo", algorithm=PPO, policy=PopSanPPOPolicy, spiking=True,
         config="ppo.yaml", description=f"PPO: {_POPSAN}"),
    dict(name="ppo", algorithm=PPO, policy=DnnPPOPolicy, spiking=False,
         config="ppo.yaml", description=f"PPO: {_DNN} popsan-ppo"),
    # SDDPG (Tang et al., IROS 2020) and its DNN baseline, on raw navigation observations
    dict(name="sddpg", algorithm=DDPG, policy=SddpgPolicy, spiking=True, config="sddpg.yaml",
         description="DDPG: SDDPG spiking actor (signed-rate Bernoulli input, 256-256-256 "
         "LIF, T=5), MLP critic 3 x 512"),
    dict(name="ddpg-nav", algorithm=DDPG, policy=DnnTD3Policy, spiking=False,
         config="sddpg.yaml",
         description="DDPG: MLP actor 256-256-256 and critic 3 x 512, the DNN baseline of sddpg"),
    # rate-coded SNNs (the seed paper on arm reach): actor and critic spiking
    dict(name="snn-td3-poisson", algorithm=TD3, policy=RateSnnTD3Policy, spiking=True,
         config="td3.yaml", description=f"TD3: spiking actor and critics (Poisson {_RATE})",
         policy_kwargs=_POISSON, citation=RATE_SNN_SOURCE),
    dict(name="snn-a2c-poisson", algorithm=A2C, policy=RateSnnA2CPolicy, spiking=True,
         config="a2c.yaml", description=f"A2C: spiking actor and critic (Poisson {_RATE})",
         policy_kwargs=_POISSON),
    dict(name="snn-td3-linif", algorithm=TD3, policy=RateSnnTD3Policy, spiking=True,
         config="td3.yaml", description=f"TD3: spiking actor and critics (Linear+IF {_RATE})",
         policy_kwargs=_LINIF, citation=RATE_SNN_SOURCE),
    dict(name="snn-a2c-linif", algorithm=A2C, policy=RateSnnA2CPolicy, spiking=True,
         config="a2c.yaml", description=f"A2C: spiking actor and critic (Linear+IF {_RATE})",
         policy_kwargs=_LINIF),
    dict(name="a2c", algorithm=A2C, policy=DnnA2CPolicy, spiking=False, config="a2c.yaml",
         description=f"A2C: MLP actor and critic of {list(SIZES['small'])}, the DNN twin of "
         "snn-a2c-*"),
)  # fmt: skip
"""The built-in agents: :meth:`AgentSpec.from_config` arguments, one row per agent."""


def _register_builtin() -> None:
    for row in BUILTIN_AGENTS:
        register_agent(AgentSpec.from_config(**row))


_register_builtin()
