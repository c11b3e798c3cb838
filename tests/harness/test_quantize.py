"""8-bit weight quantisation of a deep copy, and its evaluation next to full precision."""

from __future__ import annotations

import gymnasium as gym
import pytest
import torch
from torch import nn

from snn_bench.scoring.quantize import evaluate_quantized, quantize_tensor, quantize_weights


class Decoder(nn.Module):
    op_role = "decoder"

    def __init__(self):
        super().__init__()
        self.fc = nn.Linear(8, 1)

    def forward(self, x):
        return torch.tanh(self.fc(x))


def actor(seed: int = 0) -> nn.Module:
    torch.manual_seed(seed)
    return nn.Sequential(nn.Linear(3, 64), nn.ReLU(), nn.Linear(64, 8), nn.ReLU(), Decoder())


def test_quantize_tensor_uses_one_symmetric_scale():
    weight = torch.tensor([[-1.27, 0.5], [0.004, 0.3]])
    q = quantize_tensor(weight, bits=8)
    scale = 1.27 / 127
    assert torch.allclose(q / scale, torch.round(q / scale), atol=1e-4)
    assert torch.allclose(q, torch.tensor([[-1.27, 0.5], [0.0, 0.3]]), atol=scale / 2)
    assert torch.equal(quantize_tensor(torch.zeros(2, 2)), torch.zeros(2, 2))


def test_quantize_weights_per_layer_on_a_copy():
    model = actor()
    original = {k: v.clone() for k, v in model.state_dict().items()}
    quantized = quantize_weights(model, bits=8)
    for key, value in model.state_dict().items():
        assert torch.equal(value, original[key])  # original untouched
    for index in (0, 2):
        w, q = model[index].weight.detach(), quantized[index].weight.detach()
        assert float(q.abs().max()) == pytest.approx(float(w.abs().max()), rel=1e-6)  # own scale
        assert len(torch.unique(q)) <= 255 and not torch.equal(q, w)
        assert (q - w).abs().max() <= w.abs().max() / 127 / 2 + 1e-7
        assert torch.equal(quantized[index].bias, model[index].bias)
    assert torch.equal(quantized[4].fc.weight, model[4].fc.weight)  # decoder runs on the host
    with pytest.raises(ValueError, match="bits"):
        quantize_weights(model, bits=1)


def _pendulum() -> gym.Env:
    return gym.make("Pendulum-v1", max_episode_steps=40)


def _act(network, obs):
    with torch.no_grad():
        return 2.0 * network(torch.as_tensor(obs)[None])[0].numpy()


def test_evaluate_quantized_reports_both_precisions():
    model = actor()
    result = evaluate_quantized(_pendulum, model, episodes=2, seed=5, act=_act)
    full, low = result["full_precision"], result["quantized"]
    assert result["bits"] == 8 and result["success_rate_change"] is None
    assert result["reward_change"] == pytest.approx(low["reward"]["mean"] - full["reward"]["mean"])
    assert full["reward"]["returns"] != low["reward"]["returns"]  # the weights did change
    assert abs(result["reward_change"]) < 0.05 * abs(full["reward"]["mean"])


def test_evaluate_quantized_reuses_a_full_precision_evaluation_it_is_given():
    """The harness passes its counted full-precision evaluation: only the 8-bit one runs, on
    the same episodes, and the change is measured against the one given."""
    made = []

    def make_env():
        made.append(1)
        return _pendulum()

    model = actor()
    whole = evaluate_quantized(make_env, model, episodes=2, seed=5, act=_act)
    made.clear()
    given = whole["full_precision"]
    reused = evaluate_quantized(make_env, model, episodes=2, seed=5, act=_act, full_precision=given)
    assert len(made) == 1 and reused["full_precision"] is given
    assert reused["quantized"] == whole["quantized"]
    assert reused["reward_change"] == whole["reward_change"]
