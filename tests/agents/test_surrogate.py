"""Surrogate gradients equal their stated formulas; the factory validates its input."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
import torch
from snn_bench.agents import SURROGATES, Surrogate, make_surrogate

U = torch.linspace(-2.0, 2.0, 401, dtype=torch.float64)


def _formula(name: str, u: np.ndarray, p: float) -> np.ndarray:
    """The module table of ``snn_bench.agents.surrogate``, evaluated independently in NumPy."""
    if name == "rectangular":
        return (np.abs(u) < p).astype(float)
    if name == "fast_sigmoid":
        return 1.0 / (1.0 + p * np.abs(u)) ** 2
    return (p / 2) / (1.0 + (math.pi / 2 * p * u) ** 2)


@pytest.mark.parametrize("name", sorted(SURROGATES))
@pytest.mark.parametrize("param", [None, 0.3, 4.0])
def test_gradient_equals_formula(name, param):
    sg = (
        make_surrogate(name)
        if param is None
        else make_surrogate(name, **{SURROGATES[name].param_name: param})
    )
    u = U.clone().requires_grad_()
    spikes = sg(u)
    assert torch.equal(spikes, (U > 0).to(U.dtype))
    weights = torch.linspace(0.5, 1.5, U.numel(), dtype=U.dtype)
    (spikes * weights).sum().backward()
    expected = weights.numpy() * _formula(name, U.numpy(), sg.param)
    np.testing.assert_allclose(u.grad.numpy(), expected, rtol=1e-12, atol=1e-15)


def test_rectangular_default_window_is_popsans():
    # window 0.5 around vth = 0.5: the gradient passes for v in (0, 1), nowhere else
    v = torch.tensor([-0.01, 0.01, 0.5, 0.99, 1.01], dtype=torch.float64)
    assert make_surrogate().derivative(v - 0.5).tolist() == [0.0, 1.0, 1.0, 1.0, 0.0]


def test_defaults_and_identity():
    assert make_surrogate() == Surrogate("rectangular", 0.5)
    assert make_surrogate("fast_sigmoid").param == 25.0
    assert make_surrogate("arctan").param == 2.0
    sg = make_surrogate("arctan", alpha=3.0)
    assert make_surrogate(sg) is sg
    assert pickle.loads(pickle.dumps(sg)) == sg


def test_factory_rejects_bad_input():
    with pytest.raises(ValueError, match="unknown surrogate 'tanh'.*arctan"):
        make_surrogate("tanh")
    with pytest.raises(ValueError, match="takes only 'window'"):
        make_surrogate("rectangular", alpha=1.0)
    with pytest.raises(ValueError, match="must be > 0"):
        make_surrogate("arctan", alpha=-1.0)
    with pytest.raises(ValueError, match="not both"):
        make_surrogate(make_surrogate(), window=0.2)
