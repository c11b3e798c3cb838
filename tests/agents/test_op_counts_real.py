"""Operation counts of the real spiking agents equal an independent count from recorded tensors.

``snn_bench.scoring.counting.OpCounter`` observes ``PopSanActor``, ``SddpgActor`` and ``RateSNN``
(Poisson and Linear+IF encoders), and an SB3 ``TD3`` ``popsan-td3`` model through
``model.predict``, while they run. In the same run, plain PyTorch forward hooks written here
record every ``nn.Linear``'s input and every spiking neuron module's output, and the counts of
``shared/spec/energy.md`` are recomputed from those recordings alone:

* a core layer's effective count: for every non-zero input element, the number of non-zero
  weights in its column (its fan-out), summed over all calls; it is ``synops`` when every
  input element of the call is 0 or 1, else ``macs``; ``dense_macs``: rows x in x out;
* ``neuron_updates``: output elements of the spiking neuron modules (a non-firing readout:
  one per neuron per sample, times ``T``); ``spikes``: their non-zero elements;
* ``encoder_ops``/``decoder_ops``: from the architecture, per sample: PopSAN's population
  encoder ``T x obs_dim x enc_pop`` (one op per spike-train element), its decoder
  ``act_dim x dec_pop`` (one MAC per output neuron's rate), the Bernoulli encoders
  ``T x channels``, SDDPG's rate decoder ``act_dim``.

Some weights are zeroed so that fan-out differs from the layer width, and the networks are
checked to really spike (non-zero synops and spikes), so an all-zero count cannot pass.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np
import pytest
import torch
from snn_bench.agents import PopSanActor, RateSNN, SddpgActor, make_model
from torch import nn

import snn_bench  # noqa: F401  (registers SnnBench/*)
from snn_bench.scoring.counting import OpCounter

BATCH = 4
INFERENCES = 3


@dataclass
class Recorded:
    """What the hooks of :func:`recording` saw."""

    synops: int = 0
    macs: int = 0
    dense_macs: int = 0
    neuron_updates: int = 0
    spikes: int = 0
    calls: dict[str, int] = field(default_factory=dict)


def _layer_input(record: Recorded, name: str, layer: nn.Linear, args: tuple) -> None:
    x = args[0].detach().reshape(-1, layer.in_features)
    fanout = (layer.weight.detach() != 0).sum(0).to(torch.int64)
    effective = int(((x != 0).to(torch.int64) * fanout).sum())
    if bool(((x == 0) | (x == 1)).all()):
        record.synops += effective
    else:
        record.macs += effective
    record.dense_macs += x.shape[0] * layer.in_features * layer.out_features
    record.calls[name] = record.calls.get(name, 0) + 1


def _neuron_output(record: Recorded, timesteps: int, module: nn.Module, output) -> None:
    out = output.detach()
    if getattr(module, "fires", True) is False:
        record.neuron_updates += out.numel() * timesteps
    else:
        record.neuron_updates += out.numel()
        record.spikes += int(torch.count_nonzero(out))


def recording(core: nn.Module, timesteps: int, record: Recorded) -> list:
    """Forward hooks on every ``nn.Linear`` and spiking neuron module of ``core``, except the
    ones inside the encoder/decoder modules (``op_role``), feeding ``record``."""
    host = [m for m in core.modules() if getattr(m, "op_role", None) is not None]
    on_host = {id(sub) for m in host for sub in m.modules()}
    handles = []
    for name, module in core.named_modules():
        if id(module) in on_host:
            continue
        if isinstance(module, nn.Linear):
            handles.append(
                module.register_forward_pre_hook(
                    lambda m, args, name=name: _layer_input(record, name, m, args)
                )
            )
        if getattr(module, "is_spiking_neuron", False):
            handles.append(
                module.register_forward_hook(
                    lambda m, args, out: _neuron_output(record, timesteps, m, out)
                )
            )
    return handles


def count_both(counted: nn.Module, core: nn.Module, timesteps: int, run) -> tuple:
    """Run ``run(i)`` for ``INFERENCES`` inferences of ``BATCH`` samples under the
    ``OpCounter`` of ``counted`` and the hooks on ``core``; both counts per sample."""
    record = Recorded()
    handles = recording(core, timesteps, record)
    try:
        with OpCounter(counted) as counter:
            for i in range(INFERENCES):
                run(i)
                counter.end_inference(samples=BATCH)
    finally:
        for handle in handles:
            handle.remove()
    return counter.result(), record


def assert_core_counts(counts, record: Recorded, samples: int) -> None:
    assert record.synops > 0 and record.spikes > 0, "the network never spiked"
    assert counts.synops == record.synops / samples
    assert counts.macs == record.macs / samples
    assert counts.dense_macs == record.dense_macs / samples
    assert counts.neuron_updates == record.neuron_updates / samples
    assert counts.spikes == record.spikes / samples
    assert counts.activation_sparsity == pytest.approx(1 - record.spikes / record.neuron_updates)
    assert counts.inferences == samples


def sparsify(layers, seed: int) -> None:
    """Zero about a third of every layer's weights (so fan-out != width)."""
    generator = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for layer in layers:
            mask = torch.rand(layer.weight.shape, generator=generator) < 0.3
            layer.weight[mask] = 0.0


def test_popsan_actor_counts(one_thread):
    """PopSAN (obs 17 x 10 encoder -> 64 -> 64 -> act 6 x 10, T = 5): every layer is fed
    binary spikes (synops only), encoder and decoder ops apart, each layer called once per
    inference (time batching)."""
    torch.manual_seed(0)
    actor = PopSanActor(17, 6, hidden=(64, 64))
    sparsify(actor.layers, 0)
    obs = torch.randn(INFERENCES, BATCH, 17)
    counts, record = count_both(actor, actor, 5, lambda i: actor(obs[i]))
    samples = INFERENCES * BATCH
    assert_core_counts(counts, record, samples)
    assert record.macs == 0  # PopSAN's core never sees a real value
    assert set(record.calls.values()) == {INFERENCES} and len(record.calls) == 3
    assert counts.dense_macs == 5 * (170 * 64 + 64 * 64 + 64 * 60)
    assert counts.encoder_ops == 5 * 17 * 10
    assert counts.decoder_ops == 6 * 10
    assert counts.neurons == 64 + 64 + 60


def test_sddpg_actor_counts(one_thread):
    """SDDPG (24 signed-rate channels -> 256 -> 256 -> 256 -> 2, T = 5) on observations shaped
    like the navigation env's."""
    torch.manual_seed(1)
    actor = SddpgActor(seed=3)
    sparsify(actor.layers, 1)
    obs = torch.rand(INFERENCES, BATCH, 22)
    obs[..., 0] = (obs[..., 0] - 0.5) * 2 * np.pi  # goal direction, signed
    obs[..., 3] = obs[..., 3] * 3.6 - 1.8  # angular velocity, signed
    counts, record = count_both(actor, actor, 5, lambda i: actor(obs[i]))
    assert_core_counts(counts, record, INFERENCES * BATCH)
    assert record.macs == 0
    assert counts.encoder_ops == 5 * 24
    assert counts.decoder_ops == 2
    assert counts.neurons == 256 * 3 + 2


@pytest.mark.parametrize("encoder", ["poisson", "linif"])
def test_rate_snn_counts(encoder, one_thread):
    """A rate-coded SNN (11 inputs -> IF 128 -> IF 128 -> non-firing readout 3, T = 8): the
    Poisson encoder runs on the host (``encoder_ops``), the Linear+IF encoder is core and its
    layer sees real values (``macs``); the readout counts T updates per neuron, no spikes."""
    torch.manual_seed(2)
    low, high = -torch.ones(11), torch.ones(11)
    net = RateSNN(11, 3, (128, 128), 8, encoder=encoder, low=low, high=high, seed=4)
    sparsify(net.connection_layers(), 2)
    x = torch.rand(INFERENCES, BATCH, 11) * 2 - 1
    counts, record = count_both(net, net, 8, lambda i: net(x[i]))
    assert_core_counts(counts, record, INFERENCES * BATCH)
    if encoder == "poisson":
        assert record.macs == 0 and counts.encoder_ops == 8 * 11
    else:
        assert record.macs > 0 and counts.encoder_ops == 0
    assert counts.decoder_ops == 0
    assert counts.neurons == 128 + 128 + 3


def test_popsan_td3_counts_through_sb3_predict(one_thread):
    """``make_model("popsan-td3", ...)`` counted on its SB3 policy while ``model.predict``
    acts on a batch of observations: only the actor runs (not the critics), with the counts of
    the hooks on the actor's PopSAN network."""
    env = gym.make("SnnBench/Hopper-v0")
    model = make_model("popsan-td3", env, seed=0, policy_kwargs={"net_arch": [64, 64]})
    network = next(m for m in model.policy.actor.modules() if isinstance(m, PopSanActor))
    obs = np.random.default_rng(0).normal(size=(INFERENCES, BATCH, 11)).astype(np.float32)

    def act(i: int) -> None:
        action, _ = model.predict(obs[i], deterministic=True)
        assert action.shape == (BATCH, 3)

    counts, record = count_both(model.policy, network, 5, act)
    assert_core_counts(counts, record, INFERENCES * BATCH)
    assert counts.dense_macs == 5 * (110 * 64 + 64 * 64 + 64 * 30)  # no critic layer ran
    assert counts.encoder_ops == 5 * 11 * 10 and counts.decoder_ops == 3 * 10
