"""NIR export of the rate-coded SNNs (:func:`snn_bench.agents.nir_export.rate_snn_to_nir`).

Written, read back, checked node by node against the network, then simulated from the NIR
nodes alone (``test_nir_export._simulate``) on the same inputs: the Linear+IF network's raw
input at every step, or the Poisson network's own spikes drawn with a fixed seed; the value
of the output node at the last step must be the network's readout.
"""

from __future__ import annotations

import nir
import numpy as np
import pytest
import torch
from snn_bench.agents import RateSNN, SddpgActor, export_nir, sddpg_to_nir, to_nir
from snn_bench.agents.nir_export import rate_snn_to_nir
from snn_bench.agents.rate_snn import SIZES
from test_nir_export import _simulate

LOW, HIGH = [-1.0, -1.0, -8.0], [1.0, 1.0, 8.0]
DT = 1e-3


def _net(encoder: str, dc: float = 0.5, timesteps: int = 8) -> RateSNN:
    torch.manual_seed(0)
    net = RateSNN(
        3,
        2,
        SIZES["large"],
        timesteps,
        encoder=encoder,
        low=LOW,
        high=HIGH,
        seed=7,
        reset="zero",
        dc=dc,
        dv=0.75,
    ).double()
    with torch.no_grad():  # "trained": stronger weights, so that every layer fires
        for layer in net.connection_layers():
            layer.weight.mul_(3.0)
    return net


@pytest.mark.parametrize("encoder", ["poisson", "linif"])
def test_round_trip_structure_and_parameters(encoder, tmp_path):
    net = _net(encoder)
    export_nir(net, tmp_path / "rate.nir", dt=DT)
    graph = nir.read(tmp_path / "rate.nir")
    names = ["input", "fc0", "if0", "fc1", "if1", "fc2", "readout", "output"]
    assert graph.edges == list(zip(names, names[1:], strict=False))
    assert list(graph.nodes["input"].input_type["input"]) == [3]
    assert list(graph.nodes["output"].output_type["output"]) == [2]
    layers = net.connection_layers()
    neurons = [*([net.encoder.neuron] if encoder == "linif" else []), *net.neurons]
    assert len(layers) == 3 and len(neurons) == 2
    for i, layer in enumerate(layers):
        fc = graph.nodes[f"fc{i}"]
        assert isinstance(fc, nir.Affine)
        assert np.array_equal(fc.weight, layer.weight.detach().numpy())
        assert np.array_equal(fc.bias, layer.bias.detach().numpy())
    for i, neuron in enumerate(neurons):
        node = graph.nodes[f"if{i}"]
        assert isinstance(node, nir.IF) and node.r.shape == (128,)
        assert np.all(DT * node.r == 1.0)  # Euler: v += x, the network's unit input gain
        assert np.all(node.v_threshold == neuron.vth) and np.all(node.v_reset == 0)
    readout = graph.nodes["readout"]
    assert isinstance(readout, nir.CubaLI) and readout.tau_mem.shape == (2,)
    np.testing.assert_allclose(1 - DT / readout.tau_syn, net.readout.dc, rtol=1e-12)
    np.testing.assert_allclose(1 - DT / readout.tau_mem, net.readout.dv, rtol=1e-12)
    np.testing.assert_allclose(DT / readout.tau_syn * readout.w_in, 1.0, rtol=1e-12)
    np.testing.assert_allclose(DT / readout.tau_mem * readout.r, 1.0, rtol=1e-12)
    assert np.all(readout.v_leak == 0)
    meta = graph.metadata
    assert float(meta["dt"]) == DT and int(meta["timesteps"]) == 8
    assert meta["encoder"] == encoder
    if encoder == "poisson":
        np.testing.assert_allclose(meta["encoder_low"], LOW, rtol=1e-6)
        np.testing.assert_allclose(meta["encoder_high"], HIGH, rtol=1e-6)
    else:
        assert "encoder_low" not in meta


@pytest.mark.parametrize(("encoder", "dc"), [("poisson", 0.5), ("linif", 0.5), ("linif", 0.0)])
def test_graph_read_back_computes_the_readout(encoder, dc, tmp_path):
    net = _net(encoder, dc)
    export_nir(net, tmp_path / "rate.nir")
    graph = nir.read(tmp_path / "rate.nir")
    obs = torch.rand(64, 3, dtype=torch.float64) * 2 - 1
    obs[:, 2] *= 8
    if encoder == "poisson":
        with torch.no_grad():
            inputs = net.encoder(obs).numpy()
        net.encoder.manual_seed(7)  # the forward pass below draws the same spikes again
    else:
        inputs = np.broadcast_to(obs.numpy(), (8, 64, 3))
    rates = []
    net.neurons[-1].register_forward_hook(lambda m, args, out: rates.append(out.mean().item()))
    with torch.no_grad():
        expected = net(obs).numpy()
    assert 0.05 < rates[0] < 0.95  # the last IF layer fires, but not always
    outputs = _simulate(graph, inputs)
    np.testing.assert_allclose(outputs[-1], expected, rtol=0, atol=1e-12)
    assert np.abs(expected).max() > 1.0


def test_reset_by_subtraction_and_other_errors_are_refused():
    default = RateSNN(3, 1, encoder="linif")  # reset="subtract", the default
    for export in (to_nir, rate_snn_to_nir):
        with pytest.raises(ValueError, match="no reset by subtraction"):
            export(default)
    hidden_only = RateSNN(3, 1, encoder="poisson", low=LOW, high=HIGH, reset="subtract")
    with pytest.raises(ValueError, match="reset='zero'"):
        to_nir(hidden_only)
    with pytest.raises(ValueError, match="0 <= dv < 1"):
        to_nir(RateSNN(3, 1, encoder="linif", reset="zero", dv=1.0))
    with pytest.raises(ValueError, match="dt must be positive"):
        to_nir(RateSNN(3, 1, encoder="linif", reset="zero"), dt=0.0)
    with pytest.raises(ValueError, match="exports a RateSNN, got Linear"):
        rate_snn_to_nir(torch.nn.Linear(2, 2))


def test_to_nir_dispatches_to_the_sddpg_export():
    torch.manual_seed(0)
    actor = SddpgActor(hidden=(8,))
    graph, reference = to_nir(actor, dt=0.01), sddpg_to_nir(actor, dt=0.01)
    assert graph.edges == reference.edges
    assert graph.metadata["source"] == reference.metadata["source"]
    for name, node in reference.nodes.items():
        if isinstance(node, nir.Affine):
            assert np.array_equal(graph.nodes[name].weight, node.weight)
