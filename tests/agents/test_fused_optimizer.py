"""The off-policy policies' fused Adam (:data:`snn_bench.agents.policies.common.FUSED_ADAM`)
is SB3's Adam update within float32 rounding.

PyTorch's fused Adam computes the same update as its per-parameter loop in one kernel, with
its operations in another order; a short SB3 training run (the same seed, so the same data
until the policies' actions drift apart by rounding) ends with the same weights within a few
float32 ulps of their size per step.
"""

from __future__ import annotations

import gymnasium as gym
import pytest
import torch
from snn_bench.agents import DnnSACPolicy, DnnTD3Policy, PopSanSACPolicy, PopSanTD3Policy
from snn_bench.agents.policies.common import FUSED_ADAM, InputMajorAdam
from snn_bench.agents.policies.on_policy import DnnPPOPolicy
from stable_baselines3 import PPO, SAC, TD3

CASES = {
    "td3": (TD3, DnnTD3Policy),
    "popsan-td3": (TD3, PopSanTD3Policy),
    "sac": (SAC, DnnSACPolicy),
    "popsan-sac": (SAC, PopSanSACPolicy),
}


def _model(name: str, **policy_kwargs):
    algorithm, policy = CASES[name]
    kwargs = {"net_arch": [32, 32], **policy_kwargs}
    return algorithm(
        policy,
        gym.make("Pendulum-v1"),
        seed=0,
        learning_starts=40,
        batch_size=32,
        policy_kwargs=kwargs,
    )


def _optimizers(model) -> list[torch.optim.Optimizer]:
    return [model.actor.optimizer, model.critic.optimizer]


@pytest.mark.parametrize("name", sorted(CASES))
def test_off_policy_policies_default_to_fused_adam(name: str) -> None:
    model = _model(name)
    assert model.policy.optimizer_kwargs == FUSED_ADAM
    assert all(opt.defaults["fused"] for opt in _optimizers(model))
    assert type(model.actor.optimizer) is InputMajorAdam
    explicit = _model(name, optimizer_kwargs={})
    assert not any(opt.defaults["fused"] for opt in _optimizers(explicit))


def test_on_policy_policies_keep_sb3s_adam() -> None:
    model = PPO(DnnPPOPolicy, gym.make("Pendulum-v1"), n_steps=64, batch_size=32, seed=0)
    assert model.policy.optimizer_kwargs == {"eps": 1e-5}
    assert not model.policy.optimizer.defaults["fused"]


@pytest.mark.parametrize("name", ["sac", "popsan-td3"])
def test_fused_adam_learns_as_sb3s_within_rounding(name: str, one_thread) -> None:
    """100 gradient steps: every weight within 1e-6 of its tensor's largest (measured on a
    2-core AMD EPYC: 1.4e-7 for ``sac``, 1.6e-7 for ``popsan-td3``)."""
    fused, plain = _model(name), _model(name, optimizer_kwargs={})
    for model in (fused, plain):
        model.set_random_seed(0)  # the same exploration noise for both
        model.learn(140)
    for (key, a), (_, b) in zip(
        fused.policy.state_dict().items(), plain.policy.state_dict().items(), strict=True
    ):
        scale = float(b.abs().max()) or 1.0
        torch.testing.assert_close(a, b, rtol=0, atol=1e-6 * scale, msg=key)


@pytest.mark.parametrize("fused", [True, False])
@pytest.mark.parametrize("amsgrad", [False, True])
def test_input_major_adam_is_adams_update_without_a_gradient_copy(fused, amsgrad) -> None:
    """:class:`InputMajorAdam` steps an input-major weight (strides ``(1, rows)``) as torch's
    Adam steps the same weight stored contiguously, bit for bit, its moments in the weight's
    layout, and (fused) without copying the gradient, as torch's fused kernel does."""
    gen = torch.Generator().manual_seed(0)
    start = torch.randn(6, 40, generator=gen)
    grads = [torch.randn(6, 40, generator=gen) for _ in range(3)]
    kwargs = {"lr": 1e-2, "fused": fused, "amsgrad": amsgrad, "weight_decay": 0.1}
    contiguous = torch.nn.Parameter(start.clone())
    input_major = torch.nn.Parameter(start.t().contiguous().t())
    reference = torch.optim.Adam([contiguous], **kwargs)
    optimizer = InputMajorAdam([input_major], **kwargs)
    for grad in grads:
        contiguous.grad = grad.clone()
        input_major.grad = grad.t().contiguous().t()
        reference.step()
        with torch.profiler.profile() as prof:
            optimizer.step()
        copies = [e.name for e in prof.events() if e.name == "aten::clone"]
        assert not (fused and copies), copies  # torch's Adam: a clone of the gradient
    assert input_major.stride() == (1, 6) and torch.equal(input_major, contiguous)
    for key, value in optimizer.state[input_major].items():
        assert torch.equal(value, reference.state[contiguous][key]), key
        assert value.dim() < 2 or value.stride() == (1, 6), key
    mixed, plain = torch.nn.Parameter(start.t().contiguous().t()), torch.nn.Parameter(start)
    mixed.grad, plain.grad = grads[0].clone(), grads[0].clone()  # not in the weight's layout
    InputMajorAdam([mixed], lr=1e-2).step()  # left to torch's loop as it is
    torch.optim.Adam([plain], lr=1e-2).step()
    assert mixed.stride() == (1, 6) and torch.equal(mixed, plain)
