"""Test-wide settings and fixtures.

Headless MuJoCo rendering (EGL) unless the user chose a GL backend. Under pytest-xdist
(``-n auto``, the README's test command: one worker process per core) every worker runs torch
on one thread, so that the workers do not oversubscribe the cores.
"""

import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])


def pytest_configure(config):
    if os.environ.get("PYTEST_XDIST_WORKER"):
        import torch

        torch.set_num_threads(1)


@pytest.fixture
def one_thread():
    """Run the test on one torch thread: small networks on a shared 2-core machine are faster
    and their timings steadier without torch's thread pool. Restores the thread count after."""
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


# The fields of the cell ``make_cell`` builds unless told otherwise: a short MaplessNav cell.
CELL = {
    "suite": "test",
    "env_id": "SnnBench/MaplessNav-Stage1-v0",
    "env_kwargs": {},
    "agent": "ddpg-nav",
    "agent_overrides": {},
    "seed": 3,
    "budget": "smoke",
    "steps": 400,
    "eval_episodes": 2,
    "eval_interval": 200,
    "eval_curve_episodes": 1,
    "checkpoint_every": 100,
}


@pytest.fixture
def make_cell():
    """The tests' one cell factory: ``make_cell(agent, env_id, **fields)`` is the
    :class:`snn_bench.harness.suites.Cell` of ``CELL`` with those fields changed; its label is
    its agent unless ``label`` is given. ``make_cell(**cell.to_dict(), seed=1)`` is a copy of
    ``cell`` with one field changed."""
    from snn_bench.harness import suites

    def make(agent: str | None = None, env_id: str | None = None, **fields) -> suites.Cell:
        if agent is not None:
            fields["agent"] = agent
        if env_id is not None:
            fields["env_id"] = env_id
        data = {**CELL, **fields}
        data.setdefault("label", data["agent"])
        return suites.Cell.from_dict(data)

    return make


@pytest.fixture
def binary_grid():
    """``binary_grid(module, generator)`` sets every parameter of ``module`` to a multiple of
    1/8 in [-1, 1] drawn from ``generator``: sums of such weights over spikes are exact in
    float32 and float64 in any order (below 2^21 in magnitude), so reordered or time-batched
    products equal the dense, step-by-step ones."""
    import torch

    def set_on_grid(module, generator) -> None:
        with torch.no_grad():
            for p in module.parameters():
                p.copy_(torch.randint(-8, 9, p.shape, generator=generator) / 8)

    return set_on_grid


@pytest.fixture
def batch_sizes(monkeypatch):
    """``batch_sizes(module)`` replaces ``module.pre_tanh`` (one of PopSAN's fast paths,
    :mod:`snn_bench.agents.small_batch` or :mod:`snn_bench.agents.fused_batch`) by a spy and
    returns the list of the batch sizes it is then called with."""

    def spy_on(module) -> list[int]:
        seen: list[int] = []
        fast = module.pre_tanh

        def spy(obs, *modules, **options):
            seen.append(obs.shape[0])
            return fast(obs, *modules, **options)

        monkeypatch.setattr(module, "pre_tanh", spy)
        return seen

    return spy_on


@pytest.fixture(params=["mkl", "onednn"])
def gemm_library(request, monkeypatch) -> str:
    """Every float32 product of :mod:`snn_bench.agents.cpu_gemm` through one library, whatever
    this CPU's rule picks: ``"mkl"`` (torch's own products) or ``"onednn"`` (at every size)."""
    from snn_bench.agents import cpu_gemm

    monkeypatch.setattr(cpu_gemm, "onednn_chosen", lambda: request.param == "onednn")
    monkeypatch.setattr(cpu_gemm, "MIN_MACS", 0)
    return request.param


@pytest.fixture
def observed_calls():
    """``observed_calls(actor, obs)`` calls ``actor.pre_tanh(obs)`` in each of the ways that
    PopSAN's fast paths must leave to the module path: a forward hook on a neuron, a global
    forward pre-hook, an instance ``forward`` on layer 1, and (fresh actors of the same sizes)
    the stochastic encoder and float64. The actor is left as it was."""
    import torch
    from snn_bench.agents import PopSanActor
    from torch import nn

    def call(actor, obs: torch.Tensor) -> None:
        handle = actor.neurons[0].register_forward_hook(lambda m, i, o: None)
        actor.pre_tanh(obs)
        handle.remove()
        handle = nn.modules.module.register_module_forward_pre_hook(lambda m, i: None)
        actor.pre_tanh(obs)
        handle.remove()
        forward = actor.layers[0].forward
        actor.layers[0].forward = lambda x: forward(x)
        actor.pre_tanh(obs)
        actor.layers[0].forward = forward
        sizes = {"hidden": [layer.out_features for layer in actor.layers[:-1]]}
        PopSanActor(actor.obs_dim, actor.act_dim, **sizes, encoder="stochastic").pre_tanh(obs)
        PopSanActor(actor.obs_dim, actor.act_dim, **sizes).double().pre_tanh(obs.double())

    return call
