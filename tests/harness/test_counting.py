"""Operation counts of small networks fed known patterns equal hand-computed numbers."""

from __future__ import annotations

import gymnasium as gym
import pytest
import torch
from torch import nn

from snn_bench.scoring.counting import OpCounter, core_connection_layers, declared_timesteps


class Threshold(nn.Module):
    """A toy spiking neuron layer (stateless Heaviside at 0.5) following the protocol."""

    is_spiking_neuron = True

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return (x > 0.5).to(x.dtype)


class Readout(nn.Module):
    """A toy non-firing readout: one value per neuron per sample after T steps."""

    is_spiking_neuron = True
    fires = False

    def __init__(self, timesteps: int):
        super().__init__()
        self.timesteps = timesteps

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return x.reshape(self.timesteps, -1, x.shape[-1]).mean(0)


class ToySNN(nn.Module):
    """Real-valued input -> Linear -> Threshold -> Linear -> Threshold, time batched."""

    def __init__(self, w1: torch.Tensor, w2: torch.Tensor, timesteps: int = 1):
        super().__init__()
        self.timesteps = timesteps
        self.fc1 = nn.Linear(w1.shape[1], w1.shape[0], bias=False)
        self.fc2 = nn.Linear(w2.shape[1], w2.shape[0], bias=False)
        with torch.no_grad():
            self.fc1.weight.copy_(w1)
            self.fc2.weight.copy_(w2)
        self.spike1, self.spike2 = Threshold(), Threshold()

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.spike2(self.fc2(self.spike1(self.fc1(x))))


def count(model: nn.Module, *inputs: torch.Tensor, samples: int = 1, **kwargs):
    with OpCounter(model, **kwargs) as counter:
        model(*inputs)
        counter.end_inference(samples)
    return counter.result()


def linear(weight, dtype=torch.float32) -> nn.Linear:
    weight = torch.as_tensor(weight, dtype=torch.float32)
    layer = nn.Linear(weight.shape[1], weight.shape[0])
    with torch.no_grad():
        layer.weight.copy_(weight)
    return layer.to(dtype)


# float32/float64 on the CPU are counted by a compiled pass over NumPy views, bfloat16 by tensor
# reductions (the path every non-CPU device takes): all must give the same numbers
DTYPES = pytest.mark.parametrize("dtype", [torch.float32, torch.float64, torch.bfloat16])


@DTYPES
def test_linear_fed_spikes_counts_synops_of_nonzero_weights(dtype):
    # column non-zeros (fan-out per input) = [2, 1, 3, 2]; spikes at inputs 0, 2, 3
    layer = linear([[1, 0, 2, 0], [0, 0, 3, 1], [1, 1, 1, 1]], dtype)
    counts = count(layer, torch.tensor([[1.0, 0.0, 1.0, 1.0]], dtype=dtype))
    assert (counts.synops, counts.macs) == (2 + 3 + 2, 0)
    assert counts.dense_macs == counts.dense_synops == 12


@DTYPES
def test_linear_fed_real_values_counts_macs(dtype):
    layer = linear(torch.ones(3, 4), dtype)
    counts = count(layer, torch.tensor([[0.5, 0.0, -2.0, 1.0]], dtype=dtype))
    assert (counts.synops, counts.macs, counts.dense_macs, counts.dense_synops) == (0, 9, 12, 0)


def test_a_single_non_binary_element_makes_the_input_real_valued():
    layer = linear(torch.ones(2, 3))
    assert count(layer, torch.tensor([[1.0, 0.0, 1.0]])).synops == 4
    assert count(layer, torch.tensor([[1.0, 0.0, 2.0]])).macs == 4
    assert count(layer, torch.tensor([[1.0, 0.0, -1.0]])).macs == 4


@DTYPES
def test_mixed_network_real_input_then_spikes_with_neurons(dtype):
    # fc1: 3 -> 4, fc2: 4 -> 2; input [1.0, 0.2, 0.0] is real valued (0.2)
    w1 = torch.tensor([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 1.0], [0.0, 0.0, 1.0]])
    w2 = torch.tensor([[1.0, 1.0, 1.0, 1.0], [0.0, 0.0, 1.0, 0.0]])
    net = ToySNN(w1, w2).to(dtype)
    counts = count(net, torch.tensor([[1.0, 0.2, 0.0]], dtype=dtype))
    # fc1: inputs 0 and 1 non-zero, fan-outs 2 and 2 -> 4 MACs; fc1 output [1, .2, 1.2, 0]
    # spikes [1, 0, 1, 0]; fc2 fan-outs of inputs 0 and 2: 1 and 2 -> 3 synops
    # fc2 output [2, 1] -> spikes [1, 1]
    assert counts.macs == 4 and counts.synops == 3
    assert counts.dense_macs == 12 + 8 and counts.dense_synops == 8
    assert counts.neuron_updates == 6 and counts.spikes == 4 and counts.neurons == 6
    assert counts.activation_sparsity == pytest.approx(1 - 4 / 6)


@pytest.mark.parametrize("layout", ["flat", "time_major", "stepwise"])
def test_time_batched_and_stepwise_networks_count_the_same_per_inference(layout):
    timesteps, batch = 3, 2
    torch.manual_seed(0)
    spikes = (torch.rand(timesteps, batch, 5) > 0.5).float()
    net = ToySNN(torch.rand(4, 5), torch.rand(3, 4), timesteps=timesteps)
    with OpCounter(net) as counter:
        if layout == "flat":
            net(spikes.reshape(timesteps * batch, 5))
        elif layout == "time_major":
            net(spikes)
        else:
            for t in range(timesteps):
                net(spikes[t])
        counter.end_inference(samples=batch)
    counts = counter.result()
    hidden = (spikes @ net.fc1.weight.T > 0.5).float()
    assert counts.synops == (spikes.sum() * 4 + hidden.sum() * 3) / batch
    assert counts.dense_synops == timesteps * (5 * 4 + 4 * 3)
    assert counts.neuron_updates == timesteps * (4 + 3) and counts.neurons == 7
    assert counts.timesteps == timesteps and counts.inferences == batch


def test_silent_snn_counts_zero_synops_and_full_sparsity():
    net = ToySNN(torch.rand(4, 5), torch.rand(3, 4), timesteps=4)
    counts = count(net, torch.zeros(4, 5))
    assert counts.synops == counts.macs == counts.spikes == 0
    assert counts.neuron_updates == 4 * 7 and counts.activation_sparsity == 1.0


def test_mlp_macs_equal_the_sum_of_layer_sizes():
    sizes = [(7, 64), (64, 32), (32, 3)]
    mlp = nn.Sequential(
        nn.Linear(*sizes[0]), nn.Tanh(), nn.Linear(*sizes[1]), nn.Tanh(), nn.Linear(*sizes[2])
    )
    counts = count(mlp, torch.randn(1, 7))
    assert counts.macs == counts.dense_macs == sum(i * o for i, o in sizes)
    assert counts.synops == counts.neuron_updates == 0 and counts.activation_sparsity is None


def test_relu_zeros_are_not_effective_macs():
    mlp = nn.Sequential(linear(torch.eye(3)), nn.ReLU(), linear(torch.ones(2, 3)))
    counts = count(mlp, torch.tensor([[0.5, -1.0, 2.0]]))
    # fc1: 3 inputs x fan-out 1; fc2: the two positive ReLU outputs x fan-out 2
    assert counts.macs == 3 + 4 and counts.dense_macs == 9 + 6


def test_sb3_policy_is_counted_without_changes():
    from stable_baselines3 import TD3

    env = gym.make("Pendulum-v1")
    model = TD3("MlpPolicy", env, policy_kwargs={"net_arch": [64, 32]}, seed=0)
    obs, _ = env.reset(seed=0)
    with OpCounter(model.policy) as counter:
        model.predict(obs, deterministic=True)
        counter.end_inference()
    counts = counter.result()
    assert counts.dense_macs == 3 * 64 + 64 * 32 + 32 * 1  # the actor only; critics do not run
    assert counts.macs <= counts.dense_macs and counts.synops == 0


def test_conv1d_counts_in_bounds_taps_of_spikes():
    conv = nn.Conv1d(1, 2, kernel_size=3, padding=1)
    counts = count(conv, torch.tensor([[[1.0, 0.0, 0.0, 1.0]]]))
    # each edge spike reaches 2 output positions x 2 channels; dense: (2 + 3 + 3 + 2) x 2
    assert (counts.synops, counts.dense_macs) == (8, 20)


def test_conv2d_counts_real_values_and_zero_weights():
    conv = nn.Conv2d(1, 1, kernel_size=2, bias=False)
    with torch.no_grad():
        conv.weight.copy_(torch.tensor([[[[1.0, 0.0], [2.0, 3.0]]]]))
    x = torch.zeros(1, 1, 3, 3)
    x[0, 0, 1, 1] = 0.5  # the centre pixel reaches every tap of every output position
    counts = count(conv, x)
    assert (counts.macs, counts.dense_macs) == (3, 16)


def test_encoder_and_decoder_ops_are_reported_apart():
    class Encoder(nn.Module):
        op_role = "encoder"

        def forward(self, obs):
            return (obs.repeat(2, 1) > 0).float()  # 2 timesteps of elementwise spike generation

    class CountedDecoder(nn.Module):
        op_role = "decoder"

        def forward(self, rates):
            return rates.sum(-1)

        def count_ops(self, args, output):
            return args[0].numel()

    net = nn.Sequential(Encoder(), linear(torch.ones(4, 3)), Threshold())
    decoder = linear(torch.ones(2, 4))
    decoder.op_role = "decoder"
    model = nn.Sequential(net, decoder, CountedDecoder())
    counts = count(model, torch.tensor([[1.0, -1.0, 2.0]]), timesteps=2)
    assert counts.encoder_ops == 6  # one op per output element: 2 steps x 3
    assert counts.synops == 2 * 2 * 4 and counts.macs == 0  # 2 spikes per step x fan-out 4
    assert counts.decoder_ops == 2 * 4 * 2 + 2 * 2  # dense MACs of the Linear + count_ops
    assert counts.dense_macs == 2 * 12  # encoder and decoder stay out of the core counts


def test_readout_counts_t_updates_per_neuron_and_no_spikes():
    net = nn.Sequential(linear(torch.ones(2, 3)), Readout(timesteps=4))
    counts = count(net, torch.ones(4, 3), samples=1)
    assert counts.neuron_updates == 2 * 4 and counts.spikes == 0 and counts.neurons == 2


def test_counting_does_not_change_outputs_or_actions():
    torch.manual_seed(1)
    net = ToySNN(torch.randn(16, 6), torch.randn(4, 16), timesteps=2)
    x = torch.randn(2, 6)
    plain = net(x)
    with OpCounter(net) as counter:
        counted = net(x)
        counter.end_inference()
    assert torch.equal(plain, counted) and torch.equal(net(x), plain)


def test_hooks_are_removed_afterwards_even_after_an_error():
    net = ToySNN(torch.rand(4, 5), torch.rand(3, 4))
    with pytest.raises(RuntimeError), OpCounter(net):
        assert "forward" in net.fc1.__dict__ and "forward" in net.spike1.__dict__
        net(torch.zeros(1, 6))  # wrong width
    for module in net.modules():
        assert "forward" not in module.__dict__
        assert not module._forward_hooks and not module._forward_pre_hooks


def test_an_instance_level_forward_of_the_user_is_put_back():
    layer = linear(torch.ones(2, 2))
    original = layer.forward
    layer.forward = lambda x: 2 * original(x)  # e.g. a user's own patch
    users = layer.forward
    counts = count(layer, torch.tensor([[1.0, 0.0]]))
    assert counts.synops == 2 and layer.__dict__["forward"] is users


def test_counter_keeps_only_integers_between_inferences():
    net = ToySNN(torch.rand(4, 5), torch.rand(3, 4))
    with OpCounter(net) as counter:
        net(torch.ones(1, 5))
        counter.end_inference()
        assert counter._pending_layers == [] and counter._pending_spikes == []
        assert all(type(v) is int for v in counter._totals.values())


def test_weights_changed_between_inferences_are_seen():
    layer = linear(torch.ones(2, 3))
    with OpCounter(layer) as counter:
        layer(torch.ones(1, 3))
        counter.end_inference()
        with torch.no_grad():
            layer.weight[0, 0] = 0.0  # in place
        layer(torch.ones(1, 3))
        counter.end_inference()
        layer.weight = nn.Parameter(torch.zeros(2, 3))  # replaced
        layer(torch.ones(1, 3))
        counter.end_inference()
    assert counter.result().synops == (6 + 5 + 0) / 3


def test_a_shared_module_is_hooked_once():
    layer = linear(torch.ones(2, 2))
    model = nn.Sequential(layer, layer)
    assert count(model, torch.tensor([[1.0, 1.0]])).dense_macs == 8
    assert core_connection_layers(model) == [layer]


def test_bad_models_and_attributes_are_refused():
    with pytest.raises(ValueError, match="nothing to count"):
        OpCounter(nn.Sequential(nn.ReLU()))
    with pytest.raises(ValueError, match="torch.nn.Module"):
        OpCounter(lambda x: x)
    bad_role = linear(torch.ones(1, 1))
    bad_role.op_role = "host"
    with pytest.raises(ValueError, match="op_role must be one of"):
        OpCounter(bad_role)
    two = nn.Sequential(
        ToySNN(torch.rand(2, 2), torch.rand(2, 2), 2), ToySNN(*torch.rand(2, 2, 2), 3)
    )
    with pytest.raises(ValueError, match="different timesteps"):
        declared_timesteps(two)
    assert OpCounter(two, timesteps=2).timesteps == 2

    class DictNeuron(nn.Module):
        is_spiking_neuron = True

        def forward(self, x):
            return {"spikes": x}

    with (
        pytest.raises(ValueError, match="DictNeuron is counted .* returned dict"),
        OpCounter(DictNeuron()) as counter,
    ):
        counter.model(torch.ones(1))
    counter = OpCounter(linear(torch.ones(1, 1)))
    with pytest.raises(ValueError, match="no inference counted"):
        counter.result()
    with pytest.raises(ValueError, match="samples"):
        counter.end_inference(0)
