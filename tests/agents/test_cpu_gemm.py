"""Float32 CPU products through oneDNN or MKL (:mod:`snn_bench.agents.cpu_gemm`): the rule that
picks the library, the products within float32 rounding of torch's, and the SB3 policies'
layers routed so that training stays within rounding of torch's products."""

from __future__ import annotations

import copy

import gymnasium as gym
import pytest
import torch
import torch.nn.functional as F
from snn_bench.agents import DnnTD3Policy, PopSanActor, cpu_gemm, routed_products
from stable_baselines3 import TD3
from torch import nn

U = 2.0**-24
"""float32's unit roundoff."""


@pytest.fixture
def onednn(monkeypatch):
    """oneDNN chosen, at the usual sizes."""
    monkeypatch.setattr(cpu_gemm, "onednn_chosen", lambda: True)


def _onednn_calls(fn) -> int:
    """How many oneDNN products ``fn()`` ran (``torch.profiler``)."""
    with torch.profiler.profile() as prof:
        fn()
    return sum(e.name == "mkldnn::_linear_pointwise" for e in prof.events())


def _bound(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """The float32 error bound of ``a @ b`` summed in any order: ``2 K u (|a| @ |b|)``."""
    return 2 * a.shape[-1] * U * (a.abs() @ b.abs()) + 1e-30


@pytest.mark.parametrize(
    ("env", "vendor", "capability", "chosen"),
    [
        ("auto", "AuthenticAMD", "AVX512", True),
        ("auto", "AuthenticAMD", "AVX2", False),
        ("auto", "GenuineIntel", "AVX512", False),
        ("", "AuthenticAMD", "AVX512", True),
        ("mkl", "AuthenticAMD", "AVX512", False),
        ("onednn", "GenuineIntel", "AVX2", True),
    ],
)
def test_the_rule_picks_onednn_on_amd_with_avx512_or_as_told(
    monkeypatch, env, vendor, capability, chosen
):
    monkeypatch.setenv(cpu_gemm.GEMM_ENV, env)
    monkeypatch.setattr(cpu_gemm, "_cpu_vendor", lambda: vendor)
    monkeypatch.setattr(torch.backends.cpu, "get_cpu_capability", lambda: capability)
    cpu_gemm.onednn_chosen.cache_clear()
    try:
        assert cpu_gemm.onednn_chosen() is chosen
    finally:
        cpu_gemm.onednn_chosen.cache_clear()


def test_a_bad_library_name_is_refused(monkeypatch):
    monkeypatch.setenv(cpu_gemm.GEMM_ENV, "openblas")
    cpu_gemm.onednn_chosen.cache_clear()
    try:
        with pytest.raises(ValueError, match="SNN_BENCH_GEMM='openblas'.*'onednn'"):
            cpu_gemm.onednn_chosen()
    finally:
        cpu_gemm.onednn_chosen.cache_clear()


@pytest.mark.parametrize(("env", "expected"), [("auto", False), ("onednn", ValueError)])
def test_a_build_without_a_working_onednn_product_keeps_mkl(monkeypatch, env, expected):
    monkeypatch.setenv(cpu_gemm.GEMM_ENV, env)
    monkeypatch.setattr(cpu_gemm, "_cpu_vendor", lambda: "AuthenticAMD")
    monkeypatch.setattr(torch.backends.cpu, "get_cpu_capability", lambda: "AVX512")
    monkeypatch.setattr(cpu_gemm, "_onednn_works", lambda: False)
    cpu_gemm.onednn_chosen.cache_clear()
    try:
        if expected is ValueError:
            with pytest.raises(ValueError, match="SNN_BENCH_GEMM=onednn: .*no working oneDNN"):
                cpu_gemm.onednn_chosen()
        else:
            assert cpu_gemm.onednn_chosen() is expected
    finally:
        cpu_gemm.onednn_chosen.cache_clear()


def test_this_torch_builds_onednn_product_works():
    assert cpu_gemm._onednn_works()


def test_this_machines_vendor_is_read():
    assert cpu_gemm._cpu_vendor() in ("AuthenticAMD", "GenuineIntel", "")


def test_mm_is_torchs_product_within_rounding(onednn):
    gen = torch.Generator().manual_seed(0)
    a = torch.randn(500, 256, generator=gen)
    b = torch.randn(256, 300, generator=gen).t().contiguous().t()  # input-major, as PopSAN's
    assert _onednn_calls(lambda: cpu_gemm.mm(a, b)) == 1
    out = cpu_gemm.mm(a, b)
    assert out.shape == (500, 300) and out.dtype == torch.float32
    assert ((out - a.mm(b)).abs() <= _bound(a, b)).all()
    assert torch.equal(out, cpu_gemm.mm(a, b))  # each library repeats itself


@pytest.mark.parametrize("shape", [(100, 400), (4, 50, 400)])
@pytest.mark.parametrize("bias", [True, False])
def test_linear_and_its_gradients_are_torchs_within_rounding(onednn, shape, bias):
    gen = torch.Generator().manual_seed(1)
    x = torch.randn(*shape, generator=gen, requires_grad=True)
    layer = nn.Linear(400, 300, bias=bias)
    g = torch.randn(*shape[:-1], 300, generator=gen)
    assert _onednn_calls(lambda: cpu_gemm.linear(x, layer.weight, layer.bias).backward(g)) == 3
    grads = []
    for fn in (cpu_gemm.linear, F.linear):
        x.grad = None
        layer.zero_grad(set_to_none=True)
        out = fn(x, layer.weight, layer.bias)
        out.backward(g)
        grads.append((out.detach(), x.grad, layer.weight.grad, layer.bias))
    (out, gx, gw, _), (ref, rgx, rgw, _) = grads
    rows, g_rows = x.detach().reshape(-1, 400), g.reshape(-1, 300)
    b = layer.bias.detach().abs() if bias else 0.0
    assert out.shape == ref.shape
    weight = layer.weight.detach()
    assert ((out - ref).abs().reshape(-1, 300) <= _bound(rows, weight.t()) + 2 * U * b).all()
    assert ((gx - rgx).abs().reshape(-1, 400) <= _bound(g_rows, weight)).all()
    assert ((gw - rgw).abs() <= _bound(g_rows.t(), rows)).all()
    if bias:
        assert torch.equal(layer.bias.grad, g_rows.sum(0))


def test_small_float64_and_unchosen_products_stay_torchs_bit_for_bit(monkeypatch):
    gen = torch.Generator().manual_seed(2)
    small, w = torch.randn(1, 17, generator=gen), torch.randn(400, 17, generator=gen)
    monkeypatch.setattr(cpu_gemm, "onednn_chosen", lambda: True)
    assert _onednn_calls(lambda: cpu_gemm.linear(small, w)) == 0  # batch 1: below MIN_MACS
    assert torch.equal(cpu_gemm.linear(small, w), F.linear(small, w))
    a, b = torch.randn(300, 300, dtype=torch.float64), torch.randn(300, 300, dtype=torch.float64)
    assert _onednn_calls(lambda: cpu_gemm.mm(a, b)) == 0
    monkeypatch.setattr(cpu_gemm, "onednn_chosen", lambda: False)
    a, b = a.float(), b.float()
    assert _onednn_calls(lambda: cpu_gemm.mm(a, b)) == 0
    assert torch.equal(cpu_gemm.mm(a, b), a.mm(b))


class _Net(nn.Module):
    def __init__(self):
        super().__init__()
        self.head = nn.Sequential(nn.Linear(8, 8), nn.ReLU(), nn.Linear(8, 3))
        self.spiking = PopSanActor(3, 2, hidden=(16,))
        self.own = nn.Linear(3, 3)
        self.own.forward = lambda x: x


def test_route_linears_routes_plain_layers_only(monkeypatch):
    net = _Net()
    keys = list(net.state_dict())
    monkeypatch.setattr(cpu_gemm, "onednn_chosen", lambda: False)
    assert cpu_gemm.route_linears(net, skip=(PopSanActor,)) == 0
    assert all("forward" not in m.__dict__ for m in net.head)
    monkeypatch.setattr(cpu_gemm, "onednn_chosen", lambda: True)
    assert cpu_gemm.route_linears(net, skip=(PopSanActor,)) == 2
    routed = [m for m in net.modules() if isinstance(m.forward, cpu_gemm.LinearForward)]
    assert routed == [net.head[0], net.head[2]]  # not the spiking network's, nor ``own``
    assert all(type(m) is nn.Linear for m in routed)
    assert list(net.state_dict()) == keys
    copied = copy.deepcopy(net)
    assert copied.head[0].forward.layer is copied.head[0]  # the copy multiplies its own weights
    x = torch.randn(5, 8)
    assert torch.equal(copied.head(x), net.head(x))


def _td3(routed: bool, monkeypatch) -> TD3:
    monkeypatch.setattr(cpu_gemm, "onednn_chosen", lambda: routed)
    model = TD3(
        DnnTD3Policy,
        gym.make("Pendulum-v1"),
        seed=0,
        learning_starts=40,
        batch_size=100,
        policy_kwargs={"net_arch": [256, 256]},
    )
    return routed_products(model)


def test_sb3_td3_with_routed_layers_learns_as_with_torchs_within_rounding(monkeypatch, one_thread):
    """100 gradient steps of SB3's TD3 (the registry's routing, critics and actor 256-256 at
    batch 100): every weight within 1e-5 of its tensor's largest (measured on an AMD EPYC Zen
    5: at most 3.7e-6), and oneDNN really ran."""
    routed, plain = _td3(True, monkeypatch), _td3(False, monkeypatch)
    layers = [m for m in routed.policy.modules() if "forward" in m.__dict__]
    assert len(layers) == 18 and not any("forward" in m.__dict__ for m in plain.policy.modules())
    monkeypatch.setattr(cpu_gemm, "onednn_chosen", lambda: True)
    for model in (routed, plain):
        model.set_random_seed(0)
        model.learn(140)
    for (key, a), (_, b) in zip(
        routed.policy.state_dict().items(), plain.policy.state_dict().items(), strict=True
    ):
        scale = float(b.abs().max()) or 1.0
        torch.testing.assert_close(a, b, rtol=0, atol=1e-5 * scale, msg=key)
    assert _onednn_calls(lambda: routed.train(gradient_steps=1, batch_size=100)) > 0
    assert _onednn_calls(lambda: plain.train(gradient_steps=1, batch_size=100)) == 0
