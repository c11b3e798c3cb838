"""The ``precision`` option of the spiking networks: fp32 exact, bf16 within the method's bound.

Reference: the fp32 mode, which is bit-for-bit the step-by-step definition
(``tests/agents/test_time_batching.py``), so "against fp32" here is "against the step-by-step
reference".

Derivation of the tolerances (``u = 2^-8``, the unit roundoff of bfloat16's 8 significant
bits; round to nearest even). A bf16 layer computes ``I = f32(bf16(s) @ bf16(W)^T) + b`` with
the products accumulated in float32 and rounded once to bfloat16 (``snn_bench.agents.precision``).
Spikes are exact in bfloat16, each weight is off by at most ``u |w|``, the float32
accumulation of ``n`` terms by at most ``n 2^-24`` of the sum of absolute terms, and the output
rounding by ``u`` of the result, so::

    |I_bf16 - I_fp32| <= ((1 + u)^2 (1 + n 2^-24) - 1) * sum_i s_i |w_i|        (A)

The input gradient ``g @ W`` rounds ``g`` as well (``(1 + u)^3``), the weight gradient
``g^T @ s`` rounds ``g`` and the output (``(1 + u)^2``), each relative to the same sum of
absolute terms. Through a current-based LIF neuron, as long as its spikes agree, a current
error ``e_t`` reaches the membrane as ``E_t = dv (1 - s_{t-1}) E_{t-1} + C_t`` with
``C_t = dc C_{t-1} + e_t`` (the linear part of the recurrence), so the first step at which a
neuron's bf16 spike differs from its fp32 spike must have ``|v_t - vth| <= E_t`` (B). A spike
that differs changes the currents downstream by a whole weight, so beyond the first layer the
bound is statistical: the fraction of differing spikes is that of membranes within the band of
(B), measured on real observations below (< 1 % per layer on the hexapod and the cheetah with
an untrained actor; bound 2 %), and the actions and gradients stay close in proportion
(measured: mean |action difference| 0.006, parameter-gradient cosine >= 0.996; bounds 0.02
and 0.99).
"""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
import snn_bench.envs  # noqa: F401  (registers the SnnBench envs)
import torch
from snn_bench.agents import PopSanActor, RateSNN, SddpgActor, make_model
from snn_bench.agents import precision as precision_mod
from snn_bench.agents.common import CheckedNetwork
from snn_bench.agents.precision import bf16_linear, layer_precision, set_layer_precision
from torch import nn

from snn_bench.scoring.counting import OpCounter

U = 2.0**-8
EPS32 = 2.0**-24
needs_bf16 = pytest.mark.skipif(
    not precision_mod.bf16_supported("cpu"), reason="this CPU has no bfloat16 matrix units"
)


def _rollout(env_id: str, steps: int = 400, seed: int = 0) -> torch.Tensor:
    """Observations of a random-action rollout, standardised and clipped to +-3 as the
    registry's ``VecNormalize`` gives them to an actor."""
    env = gym.make(env_id)
    env.action_space.seed(seed)
    env.reset(seed=seed)
    seen = np.empty((steps, *env.observation_space.shape))
    for t in range(steps):
        seen[t], _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    env.close()
    z = (seen - seen.mean(0)) / (seen.std(0) + 1e-8)
    return torch.tensor(np.clip(z, -3.0, 3.0), dtype=torch.float32)


@pytest.fixture(scope="module")
def observations() -> dict[str, torch.Tensor]:
    generator = torch.Generator().manual_seed(1)
    return {
        "random": torch.randn(256, 17, generator=generator).clamp(-3, 3),
        "hexapod": _rollout("SnnBench/Hexapod-v0")[:256],
        "cheetah": _rollout("SnnBench/HalfCheetah-v0")[:256],
    }


def _twins(obs_dim: int, act_dim: int) -> tuple[PopSanActor, PopSanActor]:
    torch.manual_seed(0)
    exact = PopSanActor(obs_dim, act_dim)
    fast = PopSanActor(obs_dim, act_dim, precision="bf16")
    fast.load_state_dict(exact.state_dict())
    return exact, fast


# ----------------------------------------------------------------------- option and fallback


@pytest.mark.parametrize(
    "build",
    [
        lambda p: PopSanActor(4, 2, precision=p),
        lambda p: SddpgActor(precision=p),
        lambda p: RateSNN(3, 2, low=[-1] * 3, high=[1] * 3, precision=p),
    ],
    ids=["popsan", "sddpg", "rate_snn"],
)
def test_bad_precision_raises_and_default_is_fp32(build) -> None:
    assert build("fp32").precision == "fp32"
    for bad in ("fp16", "BF16", 16, None):
        with pytest.raises(ValueError, match="precision must be one of"):
            build(bad)
    net = build("fp32")
    with pytest.raises(ValueError, match="precision"):
        net.precision = "half"


def test_layers_stay_plain_linear_and_fp32_is_restored_bit_for_bit() -> None:
    torch.manual_seed(0)
    plain, layer = nn.Linear(64, 32), nn.Linear(64, 32)
    layer.load_state_dict(plain.state_dict())
    x = (torch.rand(50, 64) < 0.2).float()
    seen = []
    layer.register_forward_hook(lambda m, i, o: seen.append(i[0]))
    set_layer_precision(layer, "bf16")
    assert type(layer) is nn.Linear and layer_precision(layer) == "bf16"
    assert torch.equal(layer(x), bf16_linear(x, plain)) and seen[-1] is x
    set_layer_precision(layer, "fp32")
    assert layer_precision(layer) == "fp32" and "forward" not in layer.__dict__
    assert torch.equal(layer(x), plain(x))


@needs_bf16
def test_actor_layers_switch_between_bf16_and_fp32() -> None:
    actor = PopSanActor(4, 2, precision="bf16")
    actor(torch.zeros(3, 4))
    assert all(type(m) is nn.Linear and layer_precision(m) == "bf16" for m in actor.layers)
    actor.precision = "fp32"
    assert all(layer_precision(m) == "fp32" for m in actor.layers)


@needs_bf16
def test_operation_counting_sees_bf16_layers_and_restores_them() -> None:
    exact, fast = _twins(6, 2)
    obs = torch.randn(4, 6)
    counts = {}
    for name, net in (("fp32", exact), ("bf16", fast)):
        with OpCounter(net) as counter:
            net(obs)
            counter.end_inference(len(obs))
        counts[name] = counter.result()
    assert counts["bf16"].dense_macs == counts["fp32"].dense_macs > 0
    assert all(layer_precision(layer) == "bf16" for layer in fast.layers)


def test_fallback_without_bf16_units_warns_once_and_computes_fp32(monkeypatch) -> None:
    monkeypatch.setattr(precision_mod, "bf16_supported", lambda device_type: False)
    obs = torch.randn(8, 6)
    with pytest.warns(RuntimeWarning, match="bfloat16 matrix units") as record:
        exact, fast = _twins(6, 2)
        out = fast(obs)
        fast(obs)
    assert len(record) == 1
    assert torch.equal(out, exact(obs))
    assert all(layer_precision(layer) == "fp32" for layer in fast.layers)


def test_policy_fallback_warns_once(monkeypatch) -> None:
    monkeypatch.setattr(precision_mod, "bf16_supported", lambda device_type: False)
    with pytest.warns(RuntimeWarning, match="bfloat16 matrix units") as record:
        model = make_model("popsan-td3", "SnnBench/HalfCheetah-v0", precision="bf16", seed=0)
        model.policy.predict(np.zeros((1, 17), dtype=np.float32))
    assert len(record) == 1
    assert model.policy.precision == "bf16"
    assert model.policy.actor.mu.precision == "fp32"


@needs_bf16
@pytest.mark.parametrize(
    ("agent", "env_id"),
    [
        ("popsan-td3", "SnnBench/HalfCheetah-v0"),
        ("popsan-sac", "SnnBench/Hexapod-v0"),
        ("popsan-ppo", "SnnBench/HalfCheetah-v0"),
        ("snn-td3-poisson", "SnnBench/HalfCheetah-v0"),
        ("snn-a2c-linif", "SnnBench/HalfCheetah-v0"),
    ],
)
def test_make_model_sets_every_spiking_network(agent: str, env_id: str, tmp_path) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        model = make_model(agent, env_id, precision="bf16", seed=0)
    nets = [m for m in model.policy.modules() if isinstance(m, CheckedNetwork)]
    assert nets and all(net.precision == "bf16" for net in nets)
    model.policy.predict(np.zeros((1, *model.observation_space.shape), dtype=np.float32))
    assert all(layer_precision(layer) == "bf16" for net in nets[:1] for layer in net.layers)
    model.save(tmp_path / "m.zip")
    loaded = type(model).load(tmp_path / "m.zip")
    assert loaded.policy.precision == "bf16"


def test_registry_rejects_bad_and_non_spiking_precision() -> None:
    with pytest.raises(ValueError, match="precision must be one of"):
        make_model("popsan-td3", "SnnBench/HalfCheetah-v0", precision="fp16")
    with pytest.raises(ValueError, match="spiking agents only"):
        make_model("td3", "SnnBench/HalfCheetah-v0", precision="bf16")
    assert make_model("td3", "SnnBench/HalfCheetah-v0", precision="fp32", seed=0)


# ------------------------------------------------------------------------ bound (A): a layer


def test_bf16_weight_gradient_comes_in_the_weights_layout() -> None:
    """An input-major weight (PopSAN's layers) gets its bf16 gradient input-major, a contiguous
    one contiguous (autograd keeps either without a copy), the same values within bfloat16's
    rounding. Runs on any CPU: without bf16 units torch computes the products emulated."""
    torch.manual_seed(1)
    contiguous, input_major = nn.Linear(96, 40), nn.Linear(96, 40)
    input_major.weight = nn.Parameter(contiguous.weight.detach().t().contiguous().t())
    input_major.bias = nn.Parameter(contiguous.bias.detach().clone())
    x = (torch.rand(70, 96) < 0.2).float()
    g = torch.randn(70, 40)
    for layer in (contiguous, input_major):
        made = []  # the gradient as the product makes it, before autograd stores it
        layer.weight.register_hook(lambda grad, made=made: made.append(grad.stride()))
        bf16_linear(x, layer).backward(g)
        assert made == [layer.weight.stride()]
    torch.testing.assert_close(
        input_major.weight.grad, contiguous.weight.grad, rtol=2e-2, atol=2e-2
    )


@needs_bf16
@pytest.mark.parametrize("density", [0.05, 0.16, 0.5])
def test_layer_currents_and_gradients_within_rounding_bound(density: float) -> None:
    torch.manual_seed(0)
    layer = nn.Linear(1120, 256)
    s = (torch.rand(1280, 1120) < density).float().requires_grad_()
    g = torch.randn(1280, 256) * 1e-3
    s64 = s.detach().double()
    exact = nn.functional.linear(s64, layer.weight.double(), layer.bias.double())
    fast = bf16_linear(s, layer)
    fast.backward(g)
    absw = layer.weight.detach().abs().double()
    gamma = (1 + U) ** 2 * (1 + 1120 * EPS32) - 1
    assert ((fast.double() - exact).abs() <= gamma * (s64 @ absw.t())).all()
    g64 = g.double()
    gx_bound = ((1 + U) ** 3 * (1 + 256 * EPS32) - 1) * (g64.abs() @ absw)
    assert ((s.grad.double() - g64 @ layer.weight.double()).abs() <= gx_bound).all()
    gw_exact = g64.t() @ s64
    gw_bound = ((1 + U) ** 2 * (1 + 1280 * EPS32) - 1) * (g64.abs().t() @ s64)
    assert ((layer.weight.grad.double() - gw_exact).abs() <= gw_bound).all()
    assert torch.allclose(layer.bias.grad, g.sum(0))
    # the bound is not vacuous: bf16 is really used (errors far above float32's)
    assert (fast.double() - exact).abs().max() > 1e3 * EPS32 * exact.abs().max()


# ------------------------------------------------------- bound (B) and fractions: the network


def _lif_trace(x: torch.Tensor, dc: float, dv: float, vth: float):
    """Step-by-step spikes and potentials ``[T, ...]`` of current-based LIF neurons."""
    c = v = s = torch.zeros_like(x[0])
    spikes, volts = [], []
    for t in range(x.shape[0]):
        c = dc * c + x[t]
        v = dv * v * (1 - s) + c
        s = (v - vth > 0).to(x.dtype)
        spikes.append(s)
        volts.append(v)
    return torch.stack(spikes), torch.stack(volts)


@needs_bf16
@pytest.mark.parametrize("which", ["random", "hexapod", "cheetah"])
def test_first_layer_spikes_differ_only_within_the_rounding_band(observations, which) -> None:
    obs = observations[which]
    exact, fast = _twins(obs.shape[1], 6)
    neuron = exact.neurons[0]
    with torch.no_grad():
        spikes_in = exact.encoder(obs)
        flat = spikes_in.reshape(-1, spikes_in.shape[-1])
        shape = (exact.timesteps, len(obs), -1)
        i_fast = fast.layers[0](flat).view(shape)
        s32, v32 = _lif_trace(exact.layers[0](flat).view(shape), neuron.dc, neuron.dv, neuron.vth)
        s16, _ = _lif_trace(i_fast, neuron.dc, neuron.dv, neuron.vth)
        gamma = (1 + U) ** 2 * (1 + flat.shape[1] * EPS32) - 1
        e = gamma * (flat @ exact.layers[0].weight.abs().t()).view(shape)
        e = e + EPS32 * 8 * v32.abs()  # the reference's own float32 rounding of c and v
        band = torch.empty_like(e)
        c_err = v_err = torch.zeros_like(e[0])
        for t in range(e.shape[0]):
            c_err = neuron.dc * c_err + e[t]
            v_err = neuron.dv * (1 - (s32[t - 1] if t else 0)) * v_err + c_err
            band[t] = v_err
    differ = s32 != s16
    first = differ & (differ.cumsum(0) == 1)
    assert ((v32 - neuron.vth).abs()[first] <= band[first]).all()
    assert differ.float().mean() <= 0.02


@needs_bf16
@pytest.mark.parametrize("which", ["random", "hexapod", "cheetah"])
def test_actor_forward_and_gradients_close_to_fp32(observations, which) -> None:
    obs = observations[which]
    exact, fast = _twins(obs.shape[1], 6)
    trains = {}
    for name, net in (("fp32", exact), ("bf16", fast)):
        seen = []
        hooks = [
            n.register_forward_hook(lambda m, i, o, seen=seen: seen.append(o)) for n in net.neurons
        ]
        out = net(obs)
        for hook in hooks:
            hook.remove()
        (out**2).sum().backward()
        trains[name] = (out.detach(), seen)
    (a32, spikes32), (a16, spikes16) = trains["fp32"], trains["bf16"]
    assert (a32 - a16).abs().mean() <= 0.02
    for p, q in zip(spikes32, spikes16, strict=True):
        assert (p != q).float().mean() <= 0.02
    for (name, p), q in zip(exact.named_parameters(), fast.parameters(), strict=True):
        cos = nn.functional.cosine_similarity(p.grad.flatten(), q.grad.flatten(), dim=0)
        assert cos >= 0.99, name


@needs_bf16
def test_rate_snn_and_sddpg_bf16_close_to_fp32() -> None:
    torch.manual_seed(0)
    for build in (
        lambda p: RateSNN(17, 6, (128, 128), 8, encoder="linif", precision=p),
        lambda p: SddpgActor(precision=p, seed=0),
    ):
        torch.manual_seed(0)
        exact = build("fp32")
        torch.manual_seed(0)
        fast = build("bf16")
        fast.load_state_dict(exact.state_dict())
        obs = torch.rand(256, exact.input_size)  # SDDPG: both encoders seeded alike
        a32, a16 = exact(obs), fast(obs)
        assert (a32 - a16).abs().mean() <= 0.05 * a32.abs().mean() + 0.02
        if isinstance(fast, RateSNN):  # the Linear+IF encoder reads real values: fp32
            assert layer_precision(fast.encoder.linear) == "fp32"
            assert all(layer_precision(layer) == "bf16" for layer in fast.layers)


def test_no_bf16_environment_variable_turns_the_units_off(monkeypatch) -> None:
    monkeypatch.setenv(precision_mod.NO_BF16_ENV, "1")
    precision_mod.bf16_supported.cache_clear()
    try:
        assert not precision_mod.bf16_supported("cpu")
        assert not precision_mod.bf16_supported("cuda")
    finally:
        monkeypatch.delenv(precision_mod.NO_BF16_ENV)
        precision_mod.bf16_supported.cache_clear()
