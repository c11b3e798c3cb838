"""PopSAN's fused batch path in bf16 mode (``agents/fused_batch.py``, ``agents/precision.py``).

Where the CPU's bfloat16 products do not run on AMX tiles, a bf16 actor's training batches take
:func:`snn_bench.agents.fused_batch.pre_tanh` with ``bf16=True``: the spike products over the
weights rounded to bfloat16, the dense input gradients in bfloat16, the weight gradients the
float32 sums over the spikes. Its values are not the module path's bf16 values bit for bit, so
it is checked against both references, the dense bf16 module path and fp32, with the network
bounds of ``tests/agents/test_precision.py`` (mean action difference <= 0.02,
parameter-gradient cosine >= 0.99). The bf16 units are declared
present (``bf16_supported`` patched), so this runs on any CPU: without them torch computes the
bfloat16 products emulated, the same values.
"""

from __future__ import annotations

import pytest
import torch
from snn_bench.agents import PopSanActor, fused_batch, popsan
from snn_bench.agents import precision as precision_mod
from snn_bench.agents.precision import layer_precision
from torch import nn

pytestmark = pytest.mark.usefixtures("one_thread")


@pytest.fixture
def bf16_units(monkeypatch):
    """bfloat16 units declared present, not on AMX tiles unless the test sets ``tiles``."""
    monkeypatch.setattr(precision_mod, "bf16_supported", lambda device_type: True)
    state = {"tiles": False}
    monkeypatch.setattr(popsan, "bf16_on_tiles", lambda: state["tiles"])
    return state


@pytest.fixture
def fused_calls(monkeypatch) -> list[bool]:
    """The ``bf16`` flag of every call of :func:`fused_batch.pre_tanh`."""
    seen: list[bool] = []
    fast = fused_batch.pre_tanh

    def spy(obs, *modules, bf16=False):
        seen.append(bf16)
        return fast(obs, *modules, bf16=bf16)

    monkeypatch.setattr(fused_batch, "pre_tanh", spy)
    return seen


def _pair(obs_dim: int, act_dim: int) -> tuple[PopSanActor, PopSanActor]:
    torch.manual_seed(0)
    exact = PopSanActor(obs_dim, act_dim)
    fast = PopSanActor(obs_dim, act_dim, precision="bf16")
    fast.load_state_dict(exact.state_dict())
    assert all(layer_precision(layer) == "bf16" for layer in fast.layers)
    return exact, fast


def _run(actor: PopSanActor, obs: torch.Tensor, module_path: bool = False):
    """The actor's action and every parameter's gradient of a fixed function of it; through
    the module path where ``module_path`` (a forward hook on the decoder, which changes
    nothing)."""
    hook = actor.decoder.register_forward_hook(lambda m, i, o: None) if module_path else None
    actor.zero_grad(set_to_none=True)
    out = actor(obs)
    (out * torch.linspace(-1, 1, out.shape[-1])).square().sum().backward()
    if hook is not None:
        hook.remove()
    return out.detach(), {name: p.grad.clone() for name, p in actor.named_parameters()}


def test_bf16_batches_take_the_fused_path_except_on_amx_tiles(bf16_units, fused_calls):
    _, fast = _pair(17, 6)
    fast(torch.randn(100, 17)).sum().backward()
    assert fused_calls == [True]
    assert type(fast(torch.randn(100, 17)).grad_fn).__name__ == "TanhBackward0"
    assert type(fast.pre_tanh(torch.randn(100, 17)).grad_fn).__name__ == "_WholeBackward"
    fast(torch.randn(2, 17))  # a few observations: the module path (no batch-1 path in bf16)
    assert fused_calls == [True, True, True]
    bf16_units["tiles"] = True  # AMX: the dense bf16 products of the module path
    fast(torch.randn(100, 17))
    assert fused_calls == [True, True, True]
    fast.precision = "fp32"
    fast(torch.randn(100, 17))
    assert fused_calls == [True, True, True, False]


@pytest.mark.parametrize(("obs_dim", "act_dim", "batch"), [(17, 6, 100), (112, 18, 256)])
def test_fused_bf16_within_the_bounds_of_the_dense_bf16_path_and_of_fp32(
    bf16_units, fused_calls, obs_dim, act_dim, batch
):
    exact, fast = _pair(obs_dim, act_dim)
    obs = torch.randn(batch, obs_dim, generator=torch.Generator().manual_seed(1)).clamp(-3, 3)
    a16, g16 = _run(fast, obs)
    assert fused_calls == [True]
    references = {"dense bf16": _run(fast, obs, module_path=True), "fp32": _run(exact, obs)}
    assert fused_calls == [True, False]
    for name, (a, grads) in references.items():
        assert (a16 - a).abs().mean() <= 0.02, name
        for param, grad in grads.items():
            cos = nn.functional.cosine_similarity(g16[param].flatten(), grad.flatten(), dim=0)
            assert cos >= 0.99, (name, param)
    # not vacuous: the input gradients were rounded (the encoder's gradients come through
    # all three of them), far beyond float32's rounding
    _, g32 = references["fp32"]
    for param in ("encoder.mean", "encoder.std"):
        error = (g16[param] - g32[param]).abs().max()
        assert error > 1e-4 * g32[param].abs().max(), param
