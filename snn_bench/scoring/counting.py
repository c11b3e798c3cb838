"""Operation counting while a policy runs: synaptic operations, MACs, neuron updates, spikes.

:class:`OpCounter` observes any ``torch.nn.Module`` (a snn-bench agent, an SB3 policy, a user's
own network) through forward hooks (see :class:`OpCounter` for how) while it really runs in
an environment, and reports the counts listed below *per inference* (one action
for one observation). Nothing in the model changes: the hooks only read tensors, they are
removed when the ``with`` block ends, and between inferences the counter holds Python integers
only. Which weights are zero is cached per layer and re-read at the start of every inference if
a weight changed (its version counter moved), so training between inferences is seen.

Counts (definitions of NeuroBench's ``SynapticOperations`` and ``ActivationSparsity``)
    A *connection layer* is an ``nn.Linear``, ``nn.Conv1d`` or ``nn.Conv2d``. Each call of one
    is classified by its input: *spikes* when every element is exactly 0 or 1 (NeuroBench's
    rule), otherwise *real-valued*. For one call the *effective* count is, summed over every
    non-zero input element, the number of non-zero weights that element drives (its fan-out,
    ``out_features`` for a dense ``nn.Linear``; for a convolution the in-bounds kernel taps);
    bias is never counted. The *dense* count is the same with every input and weight non-zero.

    ``synops``        effective count of spike-input calls (NeuroBench ``Effective_ACs``);
    ``macs``          effective count of real-valued calls (NeuroBench ``Effective_MACs``);
    ``dense_macs``    dense count of all those calls (NeuroBench ``Dense``);
    ``dense_synops``  the part of ``dense_macs`` from spike-input calls: what the spiking layers
                      cost on hardware that computes every synapse every timestep;
    ``neuron_updates`` elements emitted by spiking neuron modules (one per neuron per timestep);
    ``spikes``        non-zero elements among those;
    ``activation_sparsity`` ``1 - spikes / neuron_updates`` (None without spiking neurons);
    ``encoder_ops``, ``decoder_ops`` work of modules outside the spiking core, as MACs (below);
    ``neurons``       ``neuron_updates / timesteps``: spiking neurons in the network.
    Every count is summed over the ``timesteps`` of an inference and divided by the number of
    samples (observations) the inferences processed.

Protocol for model authors (attributes read when the :class:`OpCounter` is created)
    ``timesteps: int`` on the counted module or any submodule: simulation steps T per
        inference. Default 1 (a DNN). Only used for ``neurons``, non-firing readouts and the
        Loihi barrier time; synops are summed over whatever the layers actually compute.
        Submodules declaring different values are an error (pass ``timesteps=`` instead).
    ``is_spiking_neuron = True`` on a neuron module: its forward output (a tensor, or the first
        element of a returned tuple/list) holds one value per neuron per timestep per sample,
        for all the timesteps that call simulated. So a layer run once over all T steps (time
        batching, output ``[T * batch, n]`` or ``[T, batch, n]``) and a layer called once per
        step (output ``[batch, n]``, T calls) give the same counts. Each element is one neuron
        update; each non-zero element is one spike. Counted wherever the module sits, also
        inside an encoder or decoder.
    ``fires = False`` (optional, with ``is_spiking_neuron = True``): a non-firing readout (e.g.
        a LIF whose output is its final membrane potential). Its output holds one value per
        neuron per sample; it counts ``T`` neuron updates per element and no spikes.
    ``op_role = "encoder"`` or ``"decoder"`` on a module: work outside the spiking core (on
        Loihi it runs on the x86 host), counted as MACs into ``encoder_ops``/``decoder_ops`` and
        never into ``synops``/``macs``. If the module defines ``count_ops(args, output) -> int``
        (``args``: the positional inputs of its forward), that is its count per call. Otherwise
        its connection layers count their *dense* MACs (a host CPU multiplies every weight); a
        role module with neither counts one op per element of its output (an elementwise
        stage such as a Gaussian receptive field or a rate read-out). The outermost module with
        an ``op_role`` claims its whole subtree.

Example::

    with OpCounter(actor) as counter:
        for obs in observations:
            actor(torch.as_tensor(obs)[None])
            counter.end_inference(samples=1)
    counts = counter.result()   # per inference
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass
from functools import partial

import numpy as np
import torch
from numba import njit
from torch import nn

CONNECTION_LAYERS = (nn.Linear, nn.Conv1d, nn.Conv2d)
"""Module types whose calls count as synaptic operations or MACs."""

ROLES = ("encoder", "decoder")
"""Accepted values of the ``op_role`` attribute."""

_NUMPY_DTYPES = frozenset((torch.float16, torch.float32, torch.float64))
_KERNEL_DTYPES = frozenset((torch.float32, torch.float64))
_TOTALS = ("synops", "macs", "dense_synops", "dense_real", "neuron_updates", "spikes")
_TOTALS += ROLES
_NOT_SET = object()


@dataclass(frozen=True)
class OpCounts:
    """Operation counts per inference (one action); see the module docstring for definitions."""

    synops: float
    macs: float
    dense_macs: float
    dense_synops: float
    neuron_updates: float
    spikes: float
    activation_sparsity: float | None
    encoder_ops: float
    decoder_ops: float
    neurons: float
    timesteps: int
    inferences: int
    """How many samples (observations) the averages are over."""

    def as_dict(self) -> dict[str, float | int | None]:
        """The counts keyed by their fixed names (JSON-ready)."""
        return asdict(self)


def declared_timesteps(model: nn.Module) -> int:
    """The ``timesteps`` the model or its submodules declare (1 if none does).

    Raises:
        ValueError: submodules declare different values, or a value is not a positive int.
    """
    found = set()
    for name, module in model.named_modules():
        value = getattr(module, "timesteps", None)
        if value is None:
            continue
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(
                f"{type(module).__name__} {name or '<root>'}: timesteps must be a positive "
                f"int, got {value!r}"
            )
        found.add(value)
    if len(found) > 1:
        raise ValueError(
            f"submodules declare different timesteps {sorted(found)}; pass "
            "OpCounter(model, timesteps=...) explicitly"
        )
    return found.pop() if found else 1


class _Connection:
    """Counting state of one core connection layer: its weight structure, cached."""

    __slots__ = ("checked", "dense_cache", "fanout", "fanout_np", "module", "version", "weight")

    def __init__(self, module: nn.Module):
        self.module = module
        self.checked = -1
        self.weight: torch.Tensor | None = None
        self.version = -1
        self.fanout: torch.Tensor | None = None
        self.fanout_np: np.ndarray | None = None
        self.dense_cache: dict[torch.Size, int] = {}

    def refresh(self, inference: int) -> None:
        """Re-read the weight structure if the weight was replaced or changed in place (checked
        once per ``inference``, at the layer's first call in it)."""
        self.checked = inference
        weight = self.module._parameters["weight"]
        if weight is self.weight and weight._version == self.version:
            return
        self.weight, self.version = weight, weight._version
        with torch.no_grad():
            nonzero = weight.detach() != 0
            if isinstance(self.module, nn.Linear):
                # fan-out of each input feature; None when every weight is non-zero
                fanout = nonzero.sum(0)
                self.fanout_np = fanout.to(torch.int64).cpu().numpy()
                self.fanout = None if bool(nonzero.all()) else fanout
            else:
                self.fanout = nonzero.to(weight.dtype)


def _make_plan(model: nn.Module) -> dict[str, list]:
    """Which modules of ``model`` get which hook (the protocol of the module docstring)."""
    plan: dict[str, list] = {"core": [], "neurons": [], "role_layers": [], "role_modules": []}
    seen: set[int] = set()

    def visit(module: nn.Module, role: str | None, claimed: bool) -> None:
        if id(module) in seen:  # a module used twice is hooked once (its calls all count)
            return
        seen.add(id(module))
        if getattr(module, "is_spiking_neuron", False) is True:
            plan["neurons"].append((module, getattr(module, "fires", True) is not False))
        own = getattr(module, "op_role", None)
        if role is None and own is not None:
            if own not in ROLES:
                raise ValueError(
                    f"{type(module).__name__}: op_role must be one of {ROLES}, got {own!r}"
                )
            role = own
            has_layers = any(isinstance(m, CONNECTION_LAYERS) for m in module.modules())
            if callable(getattr(module, "count_ops", None)) or not has_layers:
                plan["role_modules"].append((module, role))
                claimed = True
        if isinstance(module, CONNECTION_LAYERS) and not claimed:
            if role is None:
                plan["core"].append(_Connection(module))
            else:
                plan["role_layers"].append((module, role))
        for child in module.children():
            visit(child, role, claimed)

    visit(model, None, False)
    return plan


def core_connection_layers(model: nn.Module) -> list[nn.Module]:
    """The connection layers of the spiking core: every ``nn.Linear``/``nn.Conv1d``/
    ``nn.Conv2d`` not inside a module with an ``op_role``."""
    return [layer.module for layer in _make_plan(model)["core"]]


class OpCounter:
    """Counts operations of ``model`` per inference while it runs (a context manager).

    Args:
        model: any ``torch.nn.Module``; see the module docstring for what is counted and the
            attributes a spiking model sets.
        timesteps: T per inference; default: what the model declares (1 if nothing).

    Use ``with OpCounter(model) as counter:``, run the model, call :meth:`end_inference` after
    each inference (with the number of observations it processed), and read :meth:`result`.

    How it observes: inside the ``with`` block every counted module's ``forward`` is shadowed
    by an instance attribute that counts and then calls the original (for a neuron or role
    module: calls it, then counts its output); leaving the block deletes those attributes, and
    an instance-level ``forward`` the module had before is put back. This is a forward hook in
    all but name: PyTorch's own hook dispatch (``register_forward_pre_hook``) costs about 3 us
    per call on a CPU, this about 0.1 us, which is what keeps a counted evaluation within 1.2x
    of an uncounted one. Each wrapper also offers its counting alone as ``observe(args,
    output)`` and the forward it calls as ``wraps`` (:data:`snn_bench.agents.common.OBSERVE`),
    so that a network that computes its modules in one fused pass can be counted without
    running them one by one (PopSAN at small batches). The wrapper sees exactly the arguments
    ``forward`` gets (after any torch pre-hooks of the user's) and runs whether the module is
    called as ``module(x)`` or ``module.forward(x)``. Do not copy or pickle the model inside
    the block.

    Raises:
        ValueError: the model has no connection layer and no spiking neuron module, holds
            TorchScript modules, or has bad protocol attributes (an unknown ``op_role``,
            inconsistent ``timesteps``).
    """

    def __init__(self, model: nn.Module, timesteps: int | None = None):
        if not isinstance(model, nn.Module):
            raise ValueError(f"OpCounter needs a torch.nn.Module, got {type(model).__name__}")
        if any(isinstance(m, torch.jit.ScriptModule) for m in model.modules()):
            raise ValueError("OpCounter cannot observe TorchScript modules; count the eager model")
        if timesteps is None:
            timesteps = declared_timesteps(model)
        if isinstance(timesteps, bool) or not isinstance(timesteps, int) or timesteps < 1:
            raise ValueError(f"timesteps must be a positive int, got {timesteps!r}")
        self.model = model
        self.timesteps = timesteps
        self._totals = dict.fromkeys(_TOTALS, 0)
        self._samples = 0
        self._inference = 0
        self._pending_layers: list[tuple[int, int, torch.Tensor, torch.Tensor]] = []
        self._pending_spikes: list[torch.Tensor] = []
        self._patched: list[tuple[nn.Module, object, Callable]] = []
        self._plan = _make_plan(model)
        if not any(self._plan.values()):
            raise ValueError(
                f"{type(model).__name__} has no nn.Linear/nn.Conv1d/nn.Conv2d layer and no "
                "module with is_spiking_neuron = True: nothing to count"
            )

    def reset(self) -> None:
        """Forget everything counted so far (in place: the wrappers hold these containers)."""
        self._totals.update(dict.fromkeys(self._totals, 0))
        self._samples = 0
        self._pending_layers.clear()
        self._pending_spikes.clear()

    def __enter__(self) -> OpCounter:
        if self._patched:
            raise ValueError("OpCounter is already counting; it cannot be entered twice")
        for layer in self._plan["core"]:
            linear = isinstance(layer.module, nn.Linear)
            count = self._linear_counter(layer) if linear else partial(self._count_conv, layer)
            self._count_input(layer.module, count)
        for module, fires in self._plan["neurons"]:
            self._count_output(module, self._count_spikes if fires else self._count_readout)
        for module, role in self._plan["role_layers"]:
            self._count_input(module, partial(self._count_role_layer, module, role))
        for module, role in self._plan["role_modules"]:
            count_ops = getattr(module, "count_ops", None)
            if callable(count_ops):
                self._count_output(module, partial(self._count_role_ops, role, count_ops), True)
            else:
                self._count_output(module, partial(self._count_role_outputs, role))
        return self

    def __exit__(self, *exc_info) -> None:
        for module, previous, wrapper in reversed(self._patched):
            if module.__dict__.get("forward") is wrapper:
                if previous is _NOT_SET:
                    del module.__dict__["forward"]
                else:
                    module.__dict__["forward"] = previous
        self._patched.clear()
        self._flush()

    def _install(self, module: nn.Module, wrapper: Callable) -> None:
        self._patched.append((module, module.__dict__.get("forward", _NOT_SET), wrapper))
        module.__dict__["forward"] = wrapper

    def _count_input(self, module: nn.Module, count: Callable[[torch.Tensor], None]) -> None:
        forward = module.forward

        def counted_forward(*args, **kwargs):
            count(args[0] if args else kwargs["input"])
            return forward(*args, **kwargs)

        counted_forward.observe = lambda args, output: count(args[0])
        counted_forward.wraps = forward
        self._install(module, counted_forward)

    def _count_output(self, module: nn.Module, count: Callable, with_args: bool = False) -> None:
        forward = module.forward

        def observe(args: tuple, output) -> None:
            if with_args:
                count(module, args, output)
            else:
                count(module, output)

        def counted_forward(*args, **kwargs):
            output = forward(*args, **kwargs)
            observe(args, output)
            return output

        counted_forward.observe = observe
        counted_forward.wraps = forward
        self._install(module, counted_forward)

    # Counting. A float32/float64 CPU tensor is counted through a zero-copy NumPy view, by one
    # compiled pass (_count_inputs) or NumPy, straight into integers (cheapest at batch 1); any
    # other tensor with tensor reductions that stay on its device and are converted in one host
    # sync per inference (:meth:`_flush`).

    def _add_layer(self, effective: int, dense: int, binary: bool) -> None:
        totals = self._totals
        if binary:
            totals["synops"] += effective
            totals["dense_synops"] += dense
        else:
            totals["macs"] += effective
            totals["dense_real"] += dense

    def _linear_counter(self, layer: _Connection) -> Callable[[torch.Tensor], None]:
        """What one ``nn.Linear`` call counts (a closure: this runs on every call)."""
        n_in, n_out = layer.module.in_features, layer.module.out_features
        totals, pending = self._totals, self._pending_layers

        def count(x: torch.Tensor) -> None:
            if layer.checked != self._inference:
                layer.refresh(self._inference)
            rows = x.numel() // n_in
            dense = rows * n_in * n_out
            if x.is_cpu and x.dtype in _KERNEL_DTYPES:
                a = (x.detach() if x.requires_grad else x).numpy()
                if a.ndim != 2:
                    a = a.reshape(rows, n_in)
                effective, nonzero, ones = _count_inputs(a, layer.fanout_np)
                if nonzero == ones:
                    totals["synops"] += effective
                    totals["dense_synops"] += dense
                else:
                    totals["macs"] += effective
                    totals["dense_real"] += dense
                return
            x = x.detach()
            nonbinary = torch.count_nonzero(torch.addcmul(x, x, x, value=-1))
            if layer.fanout is None:
                pending.append((n_out, dense, torch.count_nonzero(x), nonbinary))
            else:
                per_input = torch.count_nonzero(x.reshape(rows, n_in), dim=0)
                pending.append((1, dense, torch.dot(per_input, layer.fanout), nonbinary))

        return count

    def _count_conv(self, layer: _Connection, x: torch.Tensor) -> None:
        x = x.detach()
        if layer.checked != self._inference:
            layer.refresh(self._inference)
        module = layer.module
        with torch.no_grad():
            effective = module._conv_forward((x != 0).to(x.dtype), layer.fanout, None)
            effective = effective.sum(dtype=torch.float64).round().to(torch.int64)
        dense = layer.dense_cache.get(x.shape)
        if dense is None:
            dense = layer.dense_cache[x.shape] = _conv_dense_macs(module, x)
        nonbinary = torch.count_nonzero(torch.addcmul(x, x, x, value=-1))
        self._pending_layers.append((1, dense, effective, nonbinary))

    def _count_spikes(self, module: nn.Module, output) -> None:
        spikes = output if type(output) is torch.Tensor else _output_tensor(module, output)
        self._totals["neuron_updates"] += spikes.numel()
        if spikes.is_cpu and spikes.dtype in _NUMPY_DTYPES:
            values = (spikes.detach() if spikes.requires_grad else spikes).numpy()
            self._totals["spikes"] += int(np.count_nonzero(values))
        else:
            self._pending_spikes.append(torch.count_nonzero(spikes.detach()))

    def _count_readout(self, module: nn.Module, output) -> None:
        values = _output_tensor(module, output)
        self._totals["neuron_updates"] += values.numel() * self.timesteps

    def _count_role_layer(self, module: nn.Module, role: str, x: torch.Tensor) -> None:
        if isinstance(module, nn.Linear):
            self._totals[role] += x.numel() * module.out_features
        else:
            self._totals[role] += _conv_dense_macs(module, x)

    def _count_role_ops(self, role: str, count_ops, module: nn.Module, args: tuple, output) -> None:
        self._totals[role] += int(count_ops(args, output))

    def _count_role_outputs(self, role: str, module: nn.Module, output) -> None:
        self._totals[role] += _output_tensor(module, output).numel()

    def _flush(self) -> None:
        """Turn the pending tensor counts into integers (one host sync)."""
        layers, spikes = self._pending_layers, self._pending_spikes
        if not layers and not spikes:
            return
        tensors = [t for entry in layers for t in entry[2:]] + spikes
        values = torch.stack([t.to(torch.int64, copy=False) for t in tensors]).tolist()
        for i, (multiplier, dense, _, _) in enumerate(layers):
            self._add_layer(values[2 * i] * multiplier, dense, values[2 * i + 1] == 0)
        self._totals["spikes"] += sum(values[2 * len(layers) :])
        layers.clear()
        spikes.clear()

    def end_inference(self, samples: int = 1) -> None:
        """Close one model call that processed ``samples`` observations (1 for one action)."""
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            raise ValueError(f"samples must be a positive int, got {samples!r}")
        self._flush()
        self._samples += samples
        self._inference += 1

    def result(self) -> OpCounts:
        """Counts per inference, averaged over every inference ended so far.

        Raises:
            ValueError: no inference was ended yet.
        """
        self._flush()
        if self._samples == 0:
            raise ValueError("no inference counted yet: call end_inference() after each one")
        t, n = self._totals, self._samples
        updates = t["neuron_updates"]
        return OpCounts(
            synops=t["synops"] / n,
            macs=t["macs"] / n,
            dense_macs=(t["dense_synops"] + t["dense_real"]) / n,
            dense_synops=t["dense_synops"] / n,
            neuron_updates=updates / n,
            spikes=t["spikes"] / n,
            activation_sparsity=1.0 - t["spikes"] / updates if updates else None,
            encoder_ops=t["encoder"] / n,
            decoder_ops=t["decoder"] / n,
            neurons=updates / n / self.timesteps,
            timesteps=self.timesteps,
            inferences=n,
        )


@njit(cache=True, nogil=True)
def _count_inputs(values: np.ndarray, fanout: np.ndarray) -> tuple[int, int, int]:
    """One pass over a ``[rows, in]`` layer input: ``(effective ops, non-zero elements,
    elements equal to 1)``, where a non-zero element of column ``j`` costs ``fanout[j]`` ops."""
    effective = nonzero = ones = 0
    rows, cols = values.shape
    for i in range(rows):
        for j in range(cols):
            v = values[i, j]
            if v != 0:
                nonzero += 1
                effective += fanout[j]
                if v == 1:
                    ones += 1
    return effective, nonzero, ones


def _output_tensor(module: nn.Module, output) -> torch.Tensor:
    """A counted module's output tensor: the output itself or its first element."""
    tensor = output[0] if isinstance(output, tuple | list) and output else output
    if not isinstance(tensor, torch.Tensor):
        raise ValueError(
            f"{type(module).__name__} is counted (is_spiking_neuron or op_role) but its forward "
            f"returned {type(output).__name__}: a tensor, or a tuple/list starting with one, is "
            "needed"
        )
    return tensor


def _conv_dense_macs(module: nn.Module, x: torch.Tensor) -> int:
    """Dense MACs of one convolution call: every in-bounds (input, weight) pair."""
    with torch.no_grad():
        ones = torch.ones_like(module.weight)
        return int(module._conv_forward(torch.ones_like(x), ones, None).sum().item())
