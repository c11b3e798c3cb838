"""NIR export of a PopSanActor: read back, check structure and parameters, and run it.

The graph read back is simulated here as a NIR reader would, from the node definitions alone
(forward Euler at the exported ``dt``: ``I += dt / tau_syn * (w_in * x - I)``, then
``v += dt / tau_mem * (v_leak - v + r * I)``, spike when ``v > v_threshold``, then
``v = v_reset``; ``IF``: ``v += dt * r * x``, same spike and reset; ``CubaLI``: as ``CubaLIF``
without spikes, its output is ``v``), and must act like the actor.
"""

from __future__ import annotations

import nir
import numpy as np
import pytest
import snntorch.utils
import torch
from snn_bench.agents import PopSanActor, SddpgActor, export_nir, to_nir
from snn_bench.agents.nir_export import DEFAULT_DT, cuba_lif_parameters
from snntorch.import_nir import import_from_nir


@pytest.fixture
def actor() -> PopSanActor:
    torch.manual_seed(0)
    actor = PopSanActor(3, 2, enc_pop=4, dec_pop=5, hidden=(32, 16)).double()
    with torch.no_grad():  # "trained": perturb the encoder away from its initialisation
        actor.encoder.mean.add_(0.1 * torch.randn_like(actor.encoder.mean))
        actor.encoder.std.mul_(1.2)
    return actor


def _simulate(graph: nir.NIRGraph, spikes: np.ndarray) -> np.ndarray:
    """Run the chain of ``graph`` on inputs ``[T, batch, n]``; the last node's output per step."""
    dt = float(graph.metadata["dt"])
    order, node = [], "input"
    successors = dict(graph.edges)
    while node in successors:
        node = successors[node]
        order.append(graph.nodes[node])
    state = {id(n): None for n in order}
    outputs = []
    for x in spikes:
        for n in order:
            if isinstance(n, nir.Affine):
                x = x @ n.weight.T + n.bias
            elif isinstance(n, nir.CubaLIF | nir.CubaLI):
                if state[id(n)] is None:
                    state[id(n)] = (np.zeros_like(x), np.zeros_like(x))
                current, v = state[id(n)]
                current = current + dt / n.tau_syn * (n.w_in * x - current)
                v = v + dt / n.tau_mem * (n.v_leak - v + n.r * current)
                if isinstance(n, nir.CubaLI):
                    x = v
                else:
                    x = (v > n.v_threshold).astype(x.dtype)
                    v = np.where(x > 0, n.v_reset, v)
                state[id(n)] = (current, v)
            elif isinstance(n, nir.IF):
                v = np.zeros_like(x) if state[id(n)] is None else state[id(n)]
                v = v + dt * n.r * x
                x = (v > n.v_threshold).astype(x.dtype)
                state[id(n)] = np.where(x > 0, n.v_reset, v)
        outputs.append(x)
    return np.stack(outputs)


def test_round_trip_structure_and_parameters(actor, tmp_path):
    export_nir(actor, tmp_path / "popsan.nir")
    graph = nir.read(tmp_path / "popsan.nir")
    assert graph.edges == [
        ("input", "fc0"),
        ("fc0", "lif0"),
        ("lif0", "fc1"),
        ("fc1", "lif1"),
        ("lif1", "fc2"),
        ("fc2", "lif2"),
        ("lif2", "decoder"),
        ("decoder", "output"),
    ]
    assert isinstance(graph.nodes["input"], nir.Input)
    assert list(graph.nodes["input"].input_type["input"]) == [12]
    assert isinstance(graph.nodes["output"], nir.Output)
    for i, (layer, neuron) in enumerate(zip(actor.layers, actor.neurons, strict=True)):
        fc, lif = graph.nodes[f"fc{i}"], graph.nodes[f"lif{i}"]
        assert isinstance(fc, nir.Affine) and isinstance(lif, nir.CubaLIF)
        assert np.array_equal(fc.weight, layer.weight.detach().numpy())
        assert np.array_equal(fc.bias, layer.bias.detach().numpy())
        dt = graph.metadata["dt"]
        # the Euler step reproduces PopSAN's decays and unit input gain exactly
        np.testing.assert_allclose(1 - dt / lif.tau_syn, neuron.dc, rtol=1e-12)
        np.testing.assert_allclose(1 - dt / lif.tau_mem, neuron.dv, rtol=1e-12)
        np.testing.assert_allclose(dt / lif.tau_syn * lif.w_in, 1.0, rtol=1e-12)
        np.testing.assert_allclose(dt / lif.tau_mem * lif.r, 1.0, rtol=1e-12)
        assert np.all(lif.v_threshold == neuron.vth) and np.all(lif.v_reset == 0)
        assert np.all(lif.v_leak == 0) and lif.v_threshold.shape == (layer.out_features,)
    decoder = graph.nodes["decoder"]
    w = actor.decoder.weight.detach().numpy()
    expected = np.zeros((2, 10))
    expected[0, :5], expected[1, 5:] = w[0], w[1]
    assert np.array_equal(decoder.weight, expected)
    assert np.array_equal(decoder.bias, actor.decoder.bias.detach().numpy())
    meta = graph.metadata
    assert np.array_equal(meta["encoder_mean"], actor.encoder.mean.detach().numpy())
    assert np.array_equal(meta["encoder_std"], actor.encoder.std.detach().numpy())
    assert int(meta["timesteps"]) == 5 and meta["encoder_spikes"] == "deterministic"
    assert float(meta["encoder_threshold"]) == 0.999


def test_graph_read_back_acts_like_the_actor(actor, tmp_path):
    export_nir(actor, tmp_path / "popsan.nir")
    graph = nir.read(tmp_path / "popsan.nir")
    obs = torch.randn(64, 3, dtype=torch.float64)
    with torch.no_grad():
        spikes = actor.encoder(obs).numpy()
        expected = actor(obs).numpy()
    outputs = _simulate(graph, spikes)
    actions = np.tanh(outputs.mean(axis=0))
    np.testing.assert_allclose(actions, expected, rtol=0, atol=1e-12)


def _snntorch_steps(graph: nir.NIRGraph, spikes: torch.Tensor, lif_layers: int) -> tuple:
    """snnTorch's ``import_from_nir`` of ``graph`` run on ``spikes`` ``[T, batch, n]``: the
    spikes of each ``lif{i}`` ``[T, batch, out]`` and the output ``[T, batch, out]``."""
    net = import_from_nir(graph)
    seen: dict[int, list[torch.Tensor]] = {i: [] for i in range(lif_layers)}
    for i in range(lif_layers):
        getattr(net, f"lif{i}").register_forward_hook(
            lambda m, args, out, i=i: seen[i].append(out.detach().clone())
        )
    snntorch.utils.reset(net)
    with torch.no_grad():
        outputs = torch.stack([net(x)[0] for x in spikes])
    return [torch.stack(seen[i]) for i in range(lif_layers)], outputs


def _per_step_spikes(actor: torch.nn.Module, obs: torch.Tensor) -> list[torch.Tensor]:
    spikes: list[torch.Tensor] = []
    hooks = [n.register_forward_hook(lambda m, a, out: spikes.append(out)) for n in actor.neurons]
    with torch.no_grad():
        actor(obs)
    for hook in hooks:
        hook.remove()
    return spikes


def test_snntorch_reads_the_default_popsan_export_exactly(tmp_path):
    torch.manual_seed(0)
    actor = PopSanActor(3, 2, enc_pop=4, dec_pop=5, hidden=(32, 16))
    export_nir(actor, tmp_path / "popsan.nir")  # default dt
    graph = nir.read(tmp_path / "popsan.nir")
    assert float(graph.metadata["dt"]) == DEFAULT_DT == 1e-4
    obs = torch.randn(32, 3)
    with torch.no_grad():
        inputs, expected = actor.encoder(obs), actor(obs)
    reference = _per_step_spikes(actor, obs)
    spikes, outputs = _snntorch_steps(graph, inputs, len(actor.neurons))
    for ours, theirs in zip(reference, spikes, strict=True):
        assert 0 < ours.mean() < 1 and torch.equal(ours, theirs)  # every spike, every step
    torch.testing.assert_close(torch.tanh(outputs.mean(0)), expected, rtol=0, atol=1e-6)


def test_snntorch_reads_the_default_sddpg_export_exactly():
    torch.manual_seed(0)
    actor = SddpgActor(hidden=(64, 64, 64), output_bias=0.26)
    obs = torch.rand(32, 22)
    torch.manual_seed(1)
    inputs = actor.encoder(obs)
    torch.manual_seed(1)
    reference = _per_step_spikes(actor, obs)
    torch.manual_seed(1)
    with torch.no_grad():
        expected = actor(obs)
    spikes, outputs = _snntorch_steps(to_nir(actor), inputs, len(actor.neurons))
    for ours, theirs in zip(reference, spikes, strict=True):
        assert torch.equal(ours, theirs)
    assert 0 < reference[-1].mean() < 1
    torch.testing.assert_close(outputs.mean(0), expected, rtol=0, atol=1e-6)


def test_mapping_and_errors():
    assert cuba_lif_parameters(0.5, 0.75, dt=1.0) == {
        "tau_syn": 2.0,
        "tau_mem": 4.0,
        "w_in": 2.0,
        "r": 4.0,
    }
    with pytest.raises(ValueError, match="0 <= dv < 1"):
        cuba_lif_parameters(0.5, 1.0)
    with pytest.raises(ValueError, match="dt must be positive"):
        cuba_lif_parameters(0.5, 0.5, dt=0.0)
    with pytest.raises(ValueError, match="PopSanActor, RateSNN or SddpgActor, got Linear"):
        to_nir(torch.nn.Linear(2, 2))
    assert isinstance(to_nir(PopSanActor(2, 1, hidden=(4,))), nir.NIRGraph)
