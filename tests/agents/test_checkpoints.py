"""Published-checkpoint loaders (``snn_bench.agents.published``) on synthetic files.

The tests write files in exactly the authors' formats (the real ones cannot ship), load them,
and compare the loaded policies with the published networks' forward passes, written out
here step by step from the raw tensors (the authors' ``popsan.py``, ``sddpg_networks.py``,
``ddpg_networks.py`` and their input encodings). Importing ``snn_bench.agents`` imports
``snn_bench``, which registers the env ids.
"""

from __future__ import annotations

import math
import os
import pickle
import re
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
import torch.nn.functional as F
from snn_bench.agents import (
    load_published_ddpg,
    load_published_popsan,
    load_published_sddpg,
)
from snn_bench.agents.published import NumpyUnpickler, load_numpy_pickle
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor

ROOT = Path(__file__).resolve().parents[2]
OBS, ACT, ENC_POP, DEC_POP, HIDDEN = 17, 6, 10, 5, 256  # HalfCheetah sizes
NAV_OBS, NAV_CHANNELS, NAV_HIDDEN = 22, 24, 256
T = 5


pytestmark = pytest.mark.usefixtures("one_thread")


def _normal(rng: np.random.Generator, shape: tuple[int, ...], scale: float) -> torch.Tensor:
    return torch.from_numpy((rng.standard_normal(shape) * scale).astype(np.float32))


def popsan_state(seed: int = 0) -> dict[str, torch.Tensor]:
    """A PopSAN TD3 actor ``state_dict`` in the authors' key names and shapes, with every
    receptive field distinct (so a transposed population axis shows) and lively spiking."""
    rng = np.random.default_rng(seed)
    return {
        "encoder.mean": _normal(rng, (1, OBS, ENC_POP), 1.5),
        "encoder.std": torch.from_numpy(
            rng.uniform(0.3, 1.0, (1, OBS, ENC_POP)).astype(np.float32)
        ),
        "snn.hidden_layers.0.weight": _normal(rng, (HIDDEN, OBS * ENC_POP), 0.25),
        "snn.hidden_layers.0.bias": _normal(rng, (HIDDEN,), 0.1),
        "snn.hidden_layers.1.weight": _normal(rng, (HIDDEN, HIDDEN), 0.15),
        "snn.hidden_layers.1.bias": _normal(rng, (HIDDEN,), 0.1),
        "snn.out_pop_layer.weight": _normal(rng, (ACT * DEC_POP, HIDDEN), 0.15),
        "snn.out_pop_layer.bias": _normal(rng, (ACT * DEC_POP,), 0.1),
        "decoder.decoder.weight": _normal(rng, (ACT, 1, DEC_POP), 1.0),
        "decoder.decoder.bias": _normal(rng, (ACT,), 0.3),
    }


def mean_var(seed: int = 1) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    mean = rng.standard_normal(OBS).astype(np.float32)
    var = rng.uniform(0.05, 4.0, OBS).astype(np.float32)
    return [mean, var]


def sddpg_arrays(seed: int = 2, last_bias: float | None = None) -> tuple[list, list]:
    """SDDPG weights ``[256, 24], [256, 256], [256, 256], [2, 256]`` and the four biases."""
    rng = np.random.default_rng(seed)
    sizes = [NAV_CHANNELS, NAV_HIDDEN, NAV_HIDDEN, NAV_HIDDEN, 2]
    weights = [
        (rng.standard_normal((o, i)) * 2.0 / math.sqrt(i)).astype(np.float32)
        for i, o in zip(sizes, sizes[1:], strict=False)
    ]
    biases = [(rng.standard_normal(o) * 0.1).astype(np.float32) for o in sizes[1:]]
    if last_bias is not None:
        biases[-1][:] = last_bias
    return weights, biases


def ddpg_state(seed: int = 3) -> dict[str, torch.Tensor]:
    rng = np.random.default_rng(seed)
    sizes = [NAV_OBS, NAV_HIDDEN, NAV_HIDDEN, NAV_HIDDEN, 2]
    state = {}
    for k, (i, o) in enumerate(zip(sizes, sizes[1:], strict=False), start=1):
        state[f"fc{k}.weight"] = _normal(rng, (o, i), 1.0 / math.sqrt(i))
        state[f"fc{k}.bias"] = _normal(rng, (o,), 0.1)
    return state


def dump(path: Path, obj: object, protocol: int = pickle.DEFAULT_PROTOCOL) -> Path:
    with open(path, "wb") as f:
        pickle.dump(obj, f, protocol=protocol)
    return path


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("published")
    torch.save(popsan_state(), d / "model0_e100.pt")
    dump(d / "model0_e100_mean_var.p", mean_var())
    weights, biases = sddpg_arrays()
    dump(d / "sddpg_bw_5_weights.p", weights)
    dump(d / "sddpg_bw_5_bias.p", biases)
    torch.save(ddpg_state(), d / "ddpg.pt")
    return {p.name: p for p in d.iterdir()}


@pytest.fixture(scope="module")
def popsan(files):
    return load_published_popsan(files["model0_e100.pt"], files["model0_e100_mean_var.p"])


@pytest.fixture(scope="module")
def sddpg(files):
    return load_published_sddpg(files["sddpg_bw_5_weights.p"], files["sddpg_bw_5_bias.p"])


@pytest.fixture(scope="module")
def ddpg(files):
    return load_published_ddpg(files["ddpg.pt"])


# ----------------------------------------------------------------------------- the published
# forward passes, step by step (the authors' code, written out)


def lif_step(w, b, pre_spikes, state):
    """One current-LIF step (``agents.md``): ``c = 0.5 c + W s + b``,
    ``v = 0.75 v (1 - s_prev) + c``, ``s = v > 0.5``."""
    c, v, s = state
    c = c * 0.5 + (pre_spikes @ w.T + b)
    v = v * 0.75 * (1.0 - s) + c
    s = (v > 0.5).float()
    return c, v, s


def snn_rates(layers, in_spikes):
    """Output firing rates of a chain of LIF layers fed ``in_spikes[t]`` ``[B, n]``, t < T."""
    batch = in_spikes[0].shape[0]
    states = [[torch.zeros(batch, w.shape[0]) for _ in range(3)] for w, _ in layers]
    total = torch.zeros(batch, layers[-1][0].shape[0])
    for t in range(T):
        x = in_spikes[t]
        for k, (w, b) in enumerate(layers):
            states[k] = lif_step(w, b, x, states[k])
            x = states[k][2]
        total = total + x
    return total / T


def published_popsan(state, stats, obs):
    """``test_td3_cpu.py``'s ``get_action(replay_buffer.normalize_obs(o))``, naively."""
    mean, var = stats
    eps = np.finfo(np.float32).eps.item()
    o = np.clip((obs - mean) / np.sqrt(var + eps), -3, 3)
    o = torch.as_tensor(o, dtype=torch.float32).view(-1, OBS, 1)
    batch = o.shape[0]
    act = torch.exp(-(1.0 / 2.0) * (o - state["encoder.mean"]).pow(2) / state["encoder.std"].pow(2))
    act = act.view(batch, OBS * ENC_POP)
    volt, spikes = torch.zeros(batch, OBS * ENC_POP), []
    for _ in range(T):
        volt = volt + act
        spikes.append(volt.gt(0.999).float())
        volt = volt - spikes[-1] * 0.999
    names = ["snn.hidden_layers.0", "snn.hidden_layers.1", "snn.out_pop_layer"]
    rates = snn_rates([(state[f"{n}.weight"], state[f"{n}.bias"]) for n in names], spikes)
    raw = F.conv1d(
        rates.view(batch, ACT, DEC_POP),
        state["decoder.decoder.weight"],
        state["decoder.decoder.bias"],
        groups=ACT,
    )
    return torch.tanh(raw.view(batch, ACT)), rates


def spike_values(obs):
    """The authors' ``ddpg_state_2_spike_value_state`` for a batch of navigation observations."""
    values = np.zeros((obs.shape[0], NAV_CHANNELS))
    for n, s in enumerate(obs):
        values[n, 0], values[n, 1] = (s[0] / math.pi, 0) if s[0] > 0 else (0, abs(s[0]) / math.pi)
        values[n, 2] = s[1]
        values[n, 3] = s[2] / 0.5
        values[n, 4], values[n, 5] = (s[3] / 2.0, 0) if s[3] > 0 else (0, abs(s[3]) / 2.0)
        values[n, 6:] = s[4:]
    return values


def published_sddpg(weights, biases, obs):
    """``ActorNetSpiking`` on input spikes that are certain (every probability 0 or 1)."""
    values = spike_values(obs)
    assert set(np.unique(values)) <= {0.0, 1.0}
    spikes = [torch.as_tensor(values, dtype=torch.float32)] * T
    layers = [
        (torch.from_numpy(w), torch.from_numpy(b)) for w, b in zip(weights, biases, strict=True)
    ]
    return 2.0 * snn_rates(layers, spikes) - 1.0


def published_ddpg(state, obs):
    """``ActorNet`` on ``ddpg_state_rescale`` (``[dir/pi, dist, v/0.5, omega/2, beams]``)."""
    x = obs.astype(np.float64).copy()
    x[:, 0] /= math.pi
    x[:, 2] /= 0.5
    x[:, 3] /= 2.0
    h = torch.as_tensor(x, dtype=torch.float32)
    for k in (1, 2, 3):
        h = torch.relu(h @ state[f"fc{k}.weight"].T + state[f"fc{k}.bias"])
    out = torch.sigmoid(h @ state["fc4.weight"].T + state["fc4.bias"])
    return 2.0 * out - 1.0


def certain_nav_obs(rng: np.random.Generator, n: int) -> np.ndarray:
    """Navigation observations whose spike probabilities are all 0 or 1."""
    obs = np.zeros((n, NAV_OBS))
    obs[:, 0] = rng.choice([-math.pi, math.pi, 0.0], n)
    obs[:, 1] = rng.integers(0, 2, n)
    obs[:, 2] = rng.choice([0.0, 0.5], n)
    obs[:, 3] = rng.choice([-2.0, 2.0, 0.0], n)
    obs[:, 4:] = rng.integers(0, 2, (n, 18))
    return obs


# ----------------------------------------------------------------------------- PopSAN


def test_popsan_round_trips_the_weights(popsan):
    state, (mean, _) = popsan_state(), mean_var()
    actor = popsan.actor
    assert (actor.obs_dim, actor.act_dim, actor.timesteps) == (OBS, ACT, T)
    assert actor.encoder.spikes == "deterministic"
    assert torch.equal(actor.encoder.mean, state["encoder.mean"][0])
    assert torch.equal(actor.encoder.std, state["encoder.std"][0])
    names = ["snn.hidden_layers.0", "snn.hidden_layers.1", "snn.out_pop_layer"]
    assert len(actor.layers) == len(names)
    for layer, name in zip(actor.layers, names, strict=True):
        assert torch.equal(layer.weight, state[f"{name}.weight"])
        assert torch.equal(layer.bias, state[f"{name}.bias"])
    assert torch.equal(actor.decoder.weight, state["decoder.decoder.weight"][:, 0, :])
    assert torch.equal(actor.decoder.bias, state["decoder.decoder.bias"])
    assert torch.equal(popsan.obs_mean, torch.from_numpy(mean).double())
    assert popsan.clip == 3.0


def test_popsan_acts_as_the_published_network(popsan):
    rng = np.random.default_rng(7)
    stats = mean_var()
    obs = (stats[0] + rng.standard_normal((48, OBS)) * np.sqrt(stats[1]) * 1.5).astype(np.float32)
    obs[0] += 100.0  # beyond the clip
    expected, rates = published_popsan(popsan_state(), stats, obs)
    # the reference spikes in a lively way, so a mis-mapped population would show
    assert 0.2 < float(rates.mean()) < 0.8 and len(torch.unique(rates)) == T + 1
    actions, state = popsan.predict(obs, deterministic=True)
    assert state is None and actions.dtype == np.float32 and actions.shape == (48, ACT)
    np.testing.assert_allclose(actions, expected.numpy(), atol=1e-5)
    single, _ = popsan.predict(obs[3])
    assert single.shape == (ACT,)
    np.testing.assert_allclose(single, actions[3], atol=1e-6)


# ----------------------------------------------------------------------------- SDDPG


def test_sddpg_round_trips_the_weights(sddpg):
    weights, biases = sddpg_arrays()
    actor = sddpg.actor
    assert (actor.obs_dim, actor.act_dim, actor.timesteps) == (NAV_OBS, 2, T)
    for layer, w, b in zip(actor.layers, weights, biases, strict=True):
        assert torch.equal(layer.weight, torch.from_numpy(w))
        assert torch.equal(layer.bias, torch.from_numpy(b))


def test_sddpg_acts_as_the_published_network(sddpg):
    obs = certain_nav_obs(np.random.default_rng(8), 64)
    expected = published_sddpg(*sddpg_arrays(), obs).numpy()
    assert len(np.unique(expected)) >= 4  # varied rates, so a wrong channel order would show
    actions, _ = sddpg.predict(obs)
    np.testing.assert_array_equal(actions, expected)


@pytest.mark.parametrize(("last_bias", "action"), [(-100.0, -1.0), (100.0, 1.0)])
def test_sddpg_maps_rate_extremes_to_the_action_bounds(tmp_path, last_bias, action):
    weights, biases = sddpg_arrays(last_bias=last_bias)
    policy = load_published_sddpg(dump(tmp_path / "w.p", weights), dump(tmp_path / "b.p", biases))
    obs = np.random.default_rng(9).uniform(0.0, 1.0, (16, NAV_OBS))
    actions, _ = policy.predict(obs)
    np.testing.assert_array_equal(actions, np.full((16, 2), action, np.float32))


def test_sddpg_seed_gives_its_own_repeatable_stream(files, sddpg):
    paths = files["sddpg_bw_5_weights.p"], files["sddpg_bw_5_bias.p"]
    obs = np.random.default_rng(11).uniform(0.2, 0.8, (32, NAV_OBS))
    first = load_published_sddpg(*paths, seed=5).predict(obs)[0]
    torch.manual_seed(123)  # the global stream does not matter with a seed
    np.testing.assert_array_equal(load_published_sddpg(*paths, seed=5).predict(obs)[0], first)
    assert not np.array_equal(sddpg.predict(obs)[0], sddpg.predict(obs)[0])  # Bernoulli input


# ----------------------------------------------------------------------------- DDPG


@pytest.mark.parametrize("zipfile", [True, False], ids=["zip", "legacy"])
def test_ddpg_acts_as_the_published_network(tmp_path, zipfile):
    """Both torch file formats: the published ``ddpg.pt`` predates torch 1.6's zip format."""
    state = ddpg_state()
    torch.save(state, tmp_path / "ddpg.pt", _use_new_zipfile_serialization=zipfile)
    policy = load_published_ddpg(tmp_path / "ddpg.pt")
    for k in range(1, 5):
        assert torch.equal(getattr(policy.actor, f"fc{k}").weight, state[f"fc{k}.weight"])
    rng = np.random.default_rng(10)
    obs = np.concatenate(
        [
            rng.uniform(-math.pi, math.pi, (32, 1)),
            rng.uniform(0, 1, (32, 1)),
            rng.uniform(0, 0.5, (32, 1)),
            rng.uniform(-1.8, 1.8, (32, 1)),
            rng.uniform(0, 1, (32, 18)),
        ],
        axis=1,
    ).astype(np.float32)
    actions, _ = policy.predict(obs)
    np.testing.assert_allclose(actions, published_ddpg(state, obs).numpy(), atol=1e-6)
    assert np.ptp(actions) > 0.1


# ----------------------------------------------------------------------------- safe loading


class RunsShell:
    def __init__(self, marker: Path):
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


class RunsEval:
    def __init__(self, marker: Path):
        self.marker = marker

    def __reduce__(self):
        return (eval, (f"open({str(self.marker)!r}, 'w').close()",))


class RunsNumpySave:
    """A numpy function that is not an array constructor: writes a file."""

    def __init__(self, marker: Path):
        self.marker = marker

    def __reduce__(self):
        return (np.save, (str(self.marker), np.zeros(1)))


class RunsCodec:
    def __init__(self, marker: Path):
        self.marker = marker

    def __reduce__(self):
        import _codecs

        return (_codecs.encode, (str(self.marker), "rot13"))


PAYLOADS = [RunsShell, RunsEval, RunsNumpySave, RunsCodec]


@pytest.mark.parametrize("payload", PAYLOADS, ids=lambda p: p.__name__)
def test_a_pickle_that_runs_code_is_refused(tmp_path, files, payload):
    marker = tmp_path / "ran.npy"
    evil = dump(tmp_path / "mean_var.p", [np.zeros(OBS, np.float32), payload(marker)])
    with pytest.raises(ValueError, match=r"mean_var\.p: refused to unpickle: .*(not allowed|only)"):
        load_published_popsan(files["model0_e100.pt"], evil)
    with pytest.raises(ValueError, match="refused"):
        load_published_sddpg(evil, files["sddpg_bw_5_bias.p"])
    assert not marker.exists()


def test_a_torch_file_that_runs_code_is_refused(tmp_path, files):
    marker = tmp_path / "ran"
    state = popsan_state() | {"encoder.std": RunsShell(marker)}
    torch.save(state, tmp_path / "evil.pt")
    with pytest.raises(ValueError, match=r"evil\.pt: refused to load.*system"):
        load_published_popsan(tmp_path / "evil.pt", files["model0_e100_mean_var.p"])
    torch.save(ddpg_state() | {"fc1.bias": RunsShell(marker)}, tmp_path / "evil_ddpg.pt")
    with pytest.raises(ValueError, match="refused to load"):
        load_published_ddpg(tmp_path / "evil_ddpg.pt")
    assert not marker.exists()


@pytest.mark.parametrize("protocol", range(pickle.HIGHEST_PROTOCOL + 1))
def test_numpy_pickles_load_in_every_protocol(tmp_path, protocol):
    obj = [
        np.arange(6, dtype=np.float32).reshape(2, 3),
        np.asfortranarray(np.ones((2, 2))),
        np.float32(1.5),
        {"var": np.float64(2.0)},
    ]
    loaded = load_numpy_pickle(dump(tmp_path / "a.p", obj, protocol))
    np.testing.assert_array_equal(loaded[0], obj[0])
    np.testing.assert_array_equal(loaded[1], obj[1])
    assert loaded[2] == np.float32(1.5) and loaded[3]["var"] == 2.0
    assert isinstance(loaded[0], np.ndarray) and loaded[0].dtype == np.float32


def test_numpy_1_pickles_load(tmp_path):
    """The published files were written by numpy 1.x, whose arrays name ``numpy.core``."""
    data = pickle.dumps([np.arange(3, dtype=np.float32), np.float32(2.0)], protocol=3)
    old = data.replace(b"numpy._core.multiarray", b"numpy.core.multiarray")
    assert old != data or np.__version__.startswith("1.")
    (tmp_path / "old.p").write_bytes(old)
    loaded = load_numpy_pickle(tmp_path / "old.p")
    np.testing.assert_array_equal(loaded[0], np.arange(3, dtype=np.float32))
    assert loaded[1] == np.float32(2.0)


def test_big_endian_float64_arrays_load(tmp_path):
    weights, biases = sddpg_arrays()
    policy = load_published_sddpg(
        dump(tmp_path / "w.p", [w.astype(">f8") for w in weights]), dump(tmp_path / "b.p", biases)
    )
    assert torch.equal(policy.actor.layers[1].weight, torch.from_numpy(weights[1]))


def test_numpy_unpickler_admits_only_array_globals():
    modules = {m for m, _ in NumpyUnpickler.ALLOWED}
    names = {n for _, n in NumpyUnpickler.ALLOWED}
    assert modules <= {"numpy", "numpy.core.multiarray", "numpy._core.multiarray"} | {
        "numpy.core.numeric",
        "numpy._core.numeric",
        "_codecs",
    }
    assert names == {"ndarray", "dtype", "_reconstruct", "scalar", "_frombuffer", "encode"}


# ----------------------------------------------------------------------------- bad files


def _popsan_error(tmp_path, files, state=None, stats=None) -> str:
    model, stats_path = files["model0_e100.pt"], files["model0_e100_mean_var.p"]
    if state is not None:
        torch.save(state, model := tmp_path / "bad.pt")
    if stats is not None:
        stats_path = dump(tmp_path / "bad_mean_var.p", stats)
    with pytest.raises(ValueError) as err:
        load_published_popsan(model, stats_path)
    return str(err.value)


def test_popsan_missing_key(tmp_path, files):
    state = popsan_state()
    del state["snn.hidden_layers.1.bias"]
    message = _popsan_error(tmp_path, files, state=state)
    assert "bad.pt" in message and "missing key 'snn.hidden_layers.1.bias'" in message


def test_popsan_unexpected_key(tmp_path, files):
    message = _popsan_error(
        tmp_path, files, state=popsan_state() | {"pi_std.weight": torch.ones(1)}
    )
    assert "bad.pt" in message and "unexpected keys ['pi_std.weight']" in message


def test_popsan_wrong_shape(tmp_path, files):
    state = popsan_state()
    state["snn.out_pop_layer.weight"] = torch.zeros(ACT * DEC_POP + 1, HIDDEN)
    message = _popsan_error(tmp_path, files, state=state)
    assert "bad.pt: snn.out_pop_layer.weight has shape [31, 256], expected [30, 256]" in message
    state = popsan_state()
    state["encoder.std"] = torch.ones(1, OBS, ENC_POP + 1)
    message = _popsan_error(tmp_path, files, state=state)
    assert "encoder.std has shape [1, 17, 11], expected [1, 17, 10]" in message
    state = popsan_state()
    state["decoder.decoder.weight"] = torch.ones(ACT, DEC_POP)
    message = _popsan_error(tmp_path, files, state=state)
    assert "decoder.decoder.weight has shape [6, 5], expected [*, 1, *]" in message


def test_popsan_non_finite_weights(tmp_path, files):
    state = popsan_state()
    state["snn.hidden_layers.0.weight"][3, 4] = float("nan")
    message = _popsan_error(tmp_path, files, state=state)
    assert "snn.hidden_layers.0.weight holds non-finite values" in message


def test_popsan_bad_normaliser(tmp_path, files):
    mean, var = mean_var()
    message = _popsan_error(tmp_path, files, stats=[mean, var, var])
    assert "bad_mean_var.p: expected a list of [mean, var], got 3 items" in message
    message = _popsan_error(tmp_path, files, stats=[mean[:-1], var])
    assert "bad_mean_var.p: item 0 (mean) has shape [16], expected [17]" in message
    message = _popsan_error(tmp_path, files, stats=[mean, -var])
    assert "item 1 (var) holds negative values" in message


def test_popsan_bad_normaliser_settings(files):
    with pytest.raises(ValueError, match="norm_clip must be > 0"):
        load_published_popsan(files["model0_e100.pt"], files["model0_e100_mean_var.p"], norm_clip=0)


def test_a_whole_pickled_model_is_refused(tmp_path, files):
    torch.save(torch.nn.Linear(2, 2), tmp_path / "module.pt")
    with pytest.raises(ValueError, match=r"module\.pt: refused to load.*state_dict is expected"):
        load_published_popsan(tmp_path / "module.pt", files["model0_e100_mean_var.p"])


def _sddpg_error(tmp_path, weights, biases) -> str:
    with pytest.raises(ValueError) as err:
        load_published_sddpg(dump(tmp_path / "w.p", weights), dump(tmp_path / "b.p", biases))
    return str(err.value)


def test_sddpg_bad_files(tmp_path):
    weights, biases = sddpg_arrays()
    message = _sddpg_error(tmp_path, weights[:3], biases)
    assert "w.p: expected a list of 4 arrays (weights), got 3 items" in message
    message = _sddpg_error(tmp_path, weights, biases + [biases[0]])
    assert "b.p: expected a list of 4 arrays (biases), got 5 items" in message
    message = _sddpg_error(tmp_path, [weights[0][:, :22], *weights[1:]], biases)
    assert "w.p: item 0 (weight) has shape [256, 22], expected [*, 24]" in message
    message = _sddpg_error(tmp_path, weights, [*biases[:2], biases[2][:-1], biases[3]])
    assert "b.p: item 2 (bias) has shape [255], expected [256]" in message
    message = _sddpg_error(tmp_path, weights, [b.astype(np.int32) for b in biases])
    assert "b.p: item 0 (bias) has dtype int32, expected floating point" in message
    message = _sddpg_error(tmp_path, biases, weights)
    assert "the files are swapped" in message
    message = _sddpg_error(tmp_path, {"w": weights}, biases)
    assert "w.p: expected a list of 4 arrays (weights), got dict" in message


def test_ddpg_bad_files(tmp_path):
    state = ddpg_state()
    del state["fc4.bias"]
    torch.save(state, tmp_path / "d.pt")
    with pytest.raises(ValueError, match=r"d\.pt: missing key 'fc4\.bias'"):
        load_published_ddpg(tmp_path / "d.pt")
    state = ddpg_state() | {"fc1.weight": torch.zeros(256, 24)}
    torch.save(state, tmp_path / "d.pt")
    with pytest.raises(
        ValueError, match=r"d\.pt: fc1\.weight has shape \[256, 24\], expected \[\*, 22\]"
    ):
        load_published_ddpg(tmp_path / "d.pt")
    (tmp_path / "junk.pt").write_bytes(b"not a torch file")
    with pytest.raises(ValueError, match=r"junk\.pt: not a readable torch file"):
        load_published_ddpg(tmp_path / "junk.pt")
    with pytest.raises(FileNotFoundError):
        load_published_ddpg(tmp_path / "missing.pt")


def test_predict_rejects_bad_observations(popsan, ddpg):
    with pytest.raises(ValueError, match=r"PublishedPopSanPolicy: observation shape \(16,\)"):
        popsan.predict(np.zeros(OBS - 1))
    with pytest.raises(ValueError, match="non-finite"):
        ddpg.predict(np.full(NAV_OBS, np.nan))
    with pytest.raises(ValueError, match="only deterministic=True"):
        ddpg.predict(np.zeros(NAV_OBS), deterministic=False)


# ----------------------------------------------------------------------------- in our envs


def test_popsan_runs_in_half_cheetah(popsan):
    """The published PopSAN policy drives ``SnnBench/HalfCheetah-v0`` through SB3's
    ``evaluate_policy`` (deterministic: the same return every time), and on the env's own
    observations along a rollout acts exactly as the authors' network written out above."""
    env = Monitor(gym.make("SnnBench/HalfCheetah-v0", max_episode_steps=40))
    mean, std = evaluate_policy(popsan, env, n_eval_episodes=1, deterministic=True)
    assert np.isfinite(mean) and std == 0.0
    state, stats = popsan_state(), mean_var()
    obs, _ = env.reset(seed=0)
    for _ in range(20):
        action, _ = popsan.predict(obs)
        assert action.shape == (ACT,) and action.dtype == np.float32
        expected, _ = published_popsan(state, stats, obs[None])
        np.testing.assert_allclose(action, expected[0].numpy(), atol=1e-5)
        obs, _, _, _, _ = env.step(action)
    env.close()


@pytest.mark.parametrize("agent", ["sddpg", "ddpg"])
def test_navigation_policies_run_in_the_test_world(request, agent):
    """A published navigation policy drives the test world: its actions are valid, the robot
    drives the path its wheel commands give (``v`` = mean of the two wheel speeds, each
    command mapped from [-1, 1] onto [0.05, 0.5] m/s, for 0.1 s a step; a colliding step stops
    early), and the episode ends by the 60-step limit or by a collision or success."""
    policy = request.getfixturevalue(agent)
    env = gym.make("SnnBench/MaplessNav-Test-v0", max_episode_steps=60)
    torch.manual_seed(0)
    obs, info = env.reset(options={"pair": 0})
    done, steps, path = False, 0, 0.0
    while not done:
        action, _ = policy.predict(obs)
        assert env.action_space.contains(action)
        obs, reward, terminated, truncated, info = env.step(action)
        done, steps = terminated or truncated, steps + 1
        path += float(np.mean(0.05 + (action.astype(np.float64) + 1.0) / 2.0 * 0.45)) * 0.1
        if info["collision"]:
            assert info["path_m"] <= path + 1e-9
        else:
            assert info["path_m"] == pytest.approx(path, rel=1e-9)
    assert (truncated and steps == 60) or info["collision"] or info["is_success"]
    env.close()


# ----------------------------------------------------------------------------- README


def test_readme_example_runs(tmp_path, monkeypatch):
    """The README's "Score a published agent" code, run as written against synthetic files."""
    readme = (ROOT / "README.md").read_text()
    section = readme.split("## Score a published agent", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    assert len(blocks) == 2
    torch.save(popsan_state(), tmp_path / "model0_e100.pt")
    dump(tmp_path / "model0_e100_mean_var.p", mean_var())
    weights, biases = sddpg_arrays(last_bias=100.0)  # full speed ahead: short episodes
    dump(tmp_path / "sddpg_bw_5_weights.p", weights)
    dump(tmp_path / "sddpg_bw_5_bias.p", biases)
    monkeypatch.chdir(tmp_path)
    for block in blocks:
        namespace: dict = {}
        exec(compile(block, "README.md", "exec"), namespace)  # noqa: S102
        assert "policy" in namespace
