"""The agent registry: names, published hyperparameters, fair baselines, building, errors."""

from __future__ import annotations

import numpy as np
import pytest
from snn_bench.agents import (
    AGENTS,
    AgentSpec,
    DnnTD3Policy,
    PopSanPPOPolicy,
    PopSanSACPolicy,
    PopSanTD3Policy,
    agent_spec,
    load_model,
    make_model,
    policy_fn,
    register_agent,
    registry,
    save_model,
)
from stable_baselines3 import DDPG, PPO, SAC, TD3
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.vec_env import VecNormalize

PAIRS = {"popsan-td3": "td3", "popsan-ddpg": "ddpg", "popsan-sac": "sac", "popsan-ppo": "ppo"}


pytestmark = pytest.mark.usefixtures("one_thread")


def test_registered_agents():
    for spiking, baseline in PAIRS.items():
        s, b = AGENTS[spiking], AGENTS[baseline]
        assert s.spiking and not b.spiking
        assert s.algorithm is b.algorithm
        assert s.name == spiking and b.name == baseline
        # identical hyperparameters: only the actor differs
        assert s.hyperparameters == b.hyperparameters
        assert s.env_overrides == b.env_overrides
        assert "Tang" in s.citation and "CoRL 2020" in s.citation
        assert s.description and b.description
    assert AGENTS["popsan-td3"].policy is PopSanTD3Policy
    assert AGENTS["popsan-ddpg"].policy is PopSanTD3Policy
    assert AGENTS["popsan-sac"].policy is PopSanSACPolicy
    assert AGENTS["popsan-ppo"].policy is PopSanPPOPolicy
    assert AGENTS["ddpg"].algorithm is DDPG and AGENTS["td3"].policy is DnnTD3Policy


def test_published_values():
    td3 = AGENTS["td3"].hyperparameters
    assert td3["learning_rate"] == 1e-3
    assert td3["learning_rate"] * td3["policy_kwargs"]["actor_lr_scale"] == pytest.approx(1e-4)
    assert (td3["batch_size"], td3["learning_starts"], td3["policy_delay"]) == (100, 10000, 2)
    assert (td3["action_noise"], td3["target_policy_noise"], td3["target_noise_clip"]) == (
        0.1,
        0.2,
        0.5,
    )
    assert (td3["gamma"], td3["tau"]) == (0.99, 0.005)
    assert td3["policy_kwargs"]["net_arch"] == [256, 256]
    sac = AGENTS["sac"].hyperparameters
    assert sac["ent_coef"] == 0.2
    assert sac["learning_rate"] * sac["policy_kwargs"]["actor_lr_scale"] == pytest.approx(1e-4)
    ppo = AGENTS["ppo"].hyperparameters
    assert ppo["learning_rate"] == 1e-4
    assert ppo["learning_rate"] * ppo["policy_kwargs"]["actor_lr_scale"] == pytest.approx(1e-5)
    assert (ppo["n_epochs"], ppo["n_envs"], ppo["n_steps"]) == (25, 10, 1000)
    assert (ppo["gae_lambda"], ppo["clip_range"], ppo["ent_coef"]) == (0.95, 0.2, 0.001)
    assert ppo["policy_kwargs"]["log_std_init"] == -0.5
    assert "Naya" in AGENTS["sac"].citation


def test_hexapod_overrides_naya_et_al():
    sac = AGENTS["popsan-sac"].resolved_hyperparameters("SnnBench/Hexapod-v0")
    assert (sac["batch_size"], sac["learning_rate"]) == (256, 3e-4)
    assert sac["policy_kwargs"] == {"net_arch": [256, 256], "actor_lr_scale": 1.0}
    td3 = AGENTS["td3"].resolved_hyperparameters("SnnBench/Hexapod-v0")
    assert (td3["batch_size"], td3["learning_rate"]) == (100, 5e-4)
    ddpg = AGENTS["ddpg"].resolved_hyperparameters("SnnBench/Hexapod-v0")
    assert (ddpg["learning_rate"], ddpg["learning_starts"], ddpg["action_noise"]) == (
        1e-3,
        10000,
        0.1,
    )
    # other envs get the defaults, and resolving never changes the spec
    assert AGENTS["sac"].resolved_hyperparameters("Pendulum-v1")["batch_size"] == 100
    assert AGENTS["sac"].hyperparameters["batch_size"] == 100


def test_overrides_merge_and_do_not_leak():
    spec = AGENTS["popsan-td3"]
    hp = spec.resolved_hyperparameters(None, {"policy_kwargs": {"popsan_kwargs": {"timesteps": 8}}})
    assert hp["policy_kwargs"] == {
        "net_arch": [256, 256],
        "actor_lr_scale": 0.1,
        "popsan_kwargs": {"timesteps": 8},
    }
    hp["policy_kwargs"]["net_arch"].append(1)
    assert spec.hyperparameters["policy_kwargs"]["net_arch"] == [256, 256]


def test_make_model_builds_normalised_models():
    model = make_model("popsan-td3", "Pendulum-v1", seed=0, learning_starts=10)
    assert isinstance(model, TD3) and isinstance(model.policy, PopSanTD3Policy)
    normalizer = model.get_vec_normalize_env()
    assert isinstance(normalizer, VecNormalize)
    assert normalizer.norm_obs and not normalizer.norm_reward and normalizer.clip_obs == 3.0
    assert isinstance(model.action_noise, NormalActionNoise)
    assert np.array_equal(model.action_noise._sigma, [0.1])
    assert model.batch_size == 100 and model.learning_starts == 10
    assert model.actor.optimizer.param_groups[0]["lr_scale"] == 0.1
    ppo = make_model("ppo", "Pendulum-v1", seed=0)
    assert isinstance(ppo, PPO) and ppo.n_envs == 10 and ppo.n_steps == 1000
    sac = make_model("sac", "Pendulum-v1", seed=0)
    assert isinstance(sac, SAC) and sac.ent_coef == 0.2


def test_spiking_and_dnn_critics_are_identical():
    for spiking, baseline in PAIRS.items():
        nets = [make_model(n, "Pendulum-v1", seed=0, n_envs=1).policy for n in (spiking, baseline)]
        critics = [
            {
                k: v.shape
                for k, v in p.state_dict().items()
                if k.startswith(("critic.", "value_net", "mlp_extractor.value"))
            }
            for p in nets
        ]
        assert critics[0] and critics[0] == critics[1], spiking


def test_save_and_load_with_normalisation(tmp_path):
    model = make_model("popsan-sac", "Pendulum-v1", seed=0, learning_starts=32, batch_size=32)
    model.learn(64)
    raws = np.random.default_rng(0).normal(size=(8, 3)).astype(np.float32)
    expected = np.stack([policy_fn(model)(o) for o in raws])
    save_model(model, tmp_path / "agent.zip")
    loaded = load_model("popsan-sac", tmp_path / "agent.zip", "Pendulum-v1")
    assert not loaded.get_vec_normalize_env().training
    assert np.array_equal(np.stack([policy_fn(loaded)(o) for o in raws]), expected)


def test_unknown_names_and_keys():
    with pytest.raises(ValueError, match=r"unknown agent 'popsan-a3c'.*'popsan-td3'"):
        make_model("popsan-a3c", "Pendulum-v1")
    with pytest.raises(ValueError, match="unknown agent"):
        agent_spec("TD3")
    with pytest.raises(ValueError, match=r"unknown hyperparameter\(s\) \['learning_rte'\]"):
        make_model("td3", "Pendulum-v1", learning_rte=1e-3)


def test_register_custom_agent():
    spec = AgentSpec(
        "test-custom-td3",
        TD3,
        DnnTD3Policy,
        spiking=False,
        hyperparameters={"learning_starts": 5, "policy_kwargs": {"net_arch": [8]}},
    )
    register_agent(spec)
    try:
        assert agent_spec("test-custom-td3") is spec
        with pytest.raises(ValueError, match="already registered"):
            register_agent(spec)
        model = make_model("test-custom-td3", "Pendulum-v1", seed=0)
        assert model.learning_starts == 5
    finally:
        del AGENTS["test-custom-td3"]


def test_bad_config_files(tmp_path, monkeypatch):
    monkeypatch.setattr(registry, "CONFIG_DIR", tmp_path)
    registry._read_config.cache_clear()
    try:
        (tmp_path / "broken.yaml").write_text("algorithm: TD3\nhyperparameters: [1, 2\n")
        with pytest.raises(ValueError, match="cannot read agent config"):
            registry.load_config("broken.yaml")
        (tmp_path / "extra.yaml").write_text(
            "algorithm: TD3\nsources: [x]\nhyperparameters: {}\nbatch: 3\n"
        )
        with pytest.raises(ValueError, match=r"unknown keys \['batch'\]"):
            registry.load_config("extra.yaml")
        (tmp_path / "sac.yaml").write_text("algorithm: SAC\nsources: [x]\nhyperparameters: {}\n")
        with pytest.raises(ValueError, match="does not match TD3"):
            AgentSpec.from_config("x", TD3, DnnTD3Policy, spiking=False, config="sac.yaml")
        with pytest.raises(ValueError, match="cannot read"):
            registry.load_config("missing.yaml")
    finally:
        registry._read_config.cache_clear()
