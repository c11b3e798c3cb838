"""Registry entries of sddpg, ddpg-nav, snn-td3-*, snn-a2c-* and a2c."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from snn_bench.agents import (
    AGENTS,
    DnnA2CPolicy,
    DnnTD3Policy,
    RateSnnA2CPolicy,
    RateSnnTD3Policy,
    SddpgActor,
    SddpgPolicy,
    agent_spec,
    load_model,
    make_model,
    policy_fn,
    save_model,
)
from stable_baselines3 import A2C, DDPG, TD3
from stable_baselines3.common.vec_env import VecNormalize

NAV = "SnnBench/MaplessNav-Stage1-v0"
ARM = "SnnBench/ArmReachDense-v0"
NEW = {
    "sddpg": (DDPG, SddpgPolicy, True),
    "ddpg-nav": (DDPG, DnnTD3Policy, False),
    "snn-td3-poisson": (TD3, RateSnnTD3Policy, True),
    "snn-td3-linif": (TD3, RateSnnTD3Policy, True),
    "snn-a2c-poisson": (A2C, RateSnnA2CPolicy, True),
    "snn-a2c-linif": (A2C, RateSnnA2CPolicy, True),
    "a2c": (A2C, DnnA2CPolicy, False),
}


@pytest.mark.parametrize("name", sorted(NEW))
def test_registered(name):
    algorithm, policy, spiking = NEW[name]
    spec = agent_spec(name)
    assert (spec.algorithm, spec.policy, spec.spiking) == (algorithm, policy, spiking)
    assert spec.citation and spec.description


def test_sddpg_values_are_tang_et_als():
    hp = agent_spec("sddpg").resolved_hyperparameters(NAV)
    assert hp["learning_rate"] * hp["policy_kwargs"]["actor_lr_scale"] == pytest.approx(1e-5)
    assert (hp["learning_rate"], hp["batch_size"], hp["buffer_size"]) == (1e-4, 256, 100_000)
    assert (hp["tau"], hp["gamma"], hp["normalize_obs"]) == (0.01, 0.99, False)
    assert hp["policy_kwargs"]["net_arch"] == {"pi": [256] * 3, "qf": [512] * 3}
    assert hp == agent_spec("ddpg-nav").resolved_hyperparameters(NAV)  # only the actor differs
    assert "IROS 2020" in agent_spec("sddpg").citation


def test_twins_share_everything_but_the_networks():
    def without_networks(name):
        hp = agent_spec(name).resolved_hyperparameters()
        return hp, hp.pop("policy_kwargs")

    a2c, a2c_kwargs = without_networks("a2c")
    td3, td3_kwargs = without_networks("td3")
    for encoder in ("poisson", "linif"):
        hp, kwargs = without_networks(f"snn-a2c-{encoder}")
        assert hp == a2c and kwargs["size"] == a2c_kwargs["size"] == "small"
        hp, kwargs = without_networks(f"snn-td3-{encoder}")
        assert hp == td3 and kwargs["actor_lr_scale"] == td3_kwargs["actor_lr_scale"]
        assert kwargs["encoder"] == encoder and kwargs["timesteps"] == 8
    assert agent_spec("snn-td3-poisson").resolved_hyperparameters()["policy_kwargs"][
        "obs_bounds"
    ] == [-3.0, 3.0]


def test_sddpg_sees_raw_observations_and_round_trips(tmp_path):
    model = make_model("sddpg", NAV, seed=0, learning_starts=16, batch_size=8)
    assert model.get_vec_normalize_env() is None
    assert isinstance(model.policy.actor.mu, SddpgActor)
    model.learn(32)
    save_model(model, tmp_path / "sddpg.zip")
    loaded = load_model("sddpg", tmp_path / "sddpg.zip", NAV)
    obs = np.stack([model.observation_space.sample() for _ in range(8)])
    torch.manual_seed(0)
    a = model.predict(obs, deterministic=True)[0]
    torch.manual_seed(0)
    assert np.array_equal(a, loaded.predict(obs, deterministic=True)[0])


@pytest.mark.parametrize("name", ["snn-td3-poisson", "snn-a2c-linif", "a2c"])
def test_rate_agents_are_normalised_and_round_trip(tmp_path, name):
    overrides = {"learning_starts": 16, "batch_size": 8} if "td3" in name else {"n_envs": 2}
    kwargs = {} if name == "a2c" else {"policy_kwargs": {"timesteps": 4, "size": "large"}}
    model = make_model(name, ARM, seed=0, **overrides, **kwargs)
    assert isinstance(model.get_env(), VecNormalize)
    model.learn(40)
    save_model(model, tmp_path / "m.zip")
    loaded = load_model(name, tmp_path / "m.zip", ARM)
    raws = [model.observation_space.sample() for _ in range(4)]
    torch.manual_seed(1)
    a = np.stack([policy_fn(model)(o) for o in raws])
    torch.manual_seed(1)
    assert np.array_equal(a, np.stack([policy_fn(loaded)(o) for o in raws]))


def test_all_new_names_are_listed():
    assert set(NEW) <= set(AGENTS)
