"""Emulated neuromorphic energy: device profiles, energy and power per inference, Loihi time.

From the operation counts that :mod:`snn_bench.counting` measures while a policy runs, this
module estimates the energy one inference (one action) would take on neuromorphic and
conventional hardware, the power at the env's control rate, the DNN/SNN energy ratio, and the
time one inference would take on Loihi.

**What this is not.** It is an *emulation*: dynamic energy per counted operation only. It
excludes static (leakage, idle) power, off-chip data movement, host-chip I/O and everything the
host does besides the counted encoder/decoder MACs. It will therefore *not* reproduce the
hardware anchors measured with static power included: PopSAN on Loihi using about 140x less
energy per inference than a deep actor on a CPU/GPU (Tang et al., CoRL 2020), and SDDPG on
Loihi 75x less than DDPG on a Jetson TX2 (Tang et al., IROS 2020). Compare estimates with each
other, not with those anchors.

Profiles
    Shipped in ``snn_bench/data/energy_profiles.yaml`` (the spec's table, each row with its
    citation; the file header documents the schema). ``load_profiles()`` returns them;
    ``load_profiles(path)`` adds (or redefines) profiles from your own YAML file of the same
    schema; a :class:`DeviceProfile` built in code can be put into the returned dict too.

Energy per inference on a profile (joules), from :class:`~snn_bench.counting.OpCounts`
    ``synop_count * (synop_pj + routing_hop_pj)`` where ``synop_count`` is ``synops`` on an
    event-driven profile and ``dense_synops`` on one that computes every synapse every step;
    ``+ (dense_macs - dense_synops) * mac_pj``: real-valued layers are charged dense, since a
    conventional processor (or Loihi's x86 host) multiplies every weight every step;
    ``+ spikes * neuron_active_pj + (neuron_updates - spikes) * neuron_inactive_pj`` on a
    profile with both, else ``neuron_updates * neuron_pj`` (nothing where the source gives
    none); ``+ (encoder_ops + decoder_ops) * mac_pj``. A profile without a MAC energy (Loihi,
    TrueNorth, SpiNNaker2) prices MACs at its ``host_profile`` (``cmos45_fp32``, as the spec
    says for Loihi). Loihi's routing: one average mesh hop (3.5 pJ, the spec's figure after
    Davies et al.) is charged with every synop, as keras-spiking does; Loihi sends one message
    per spike per destination core, not per synapse, so this is an upper bound.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from functools import cache
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING

import yaml

if TYPE_CHECKING:
    from .counting import OpCounts

SHIPPED_PROFILES = Path(__file__).resolve().parents[1] / "data" / "energy_profiles.yaml"
"""The data file of the spec's device table."""

TIMING_KEYS = (
    "synop_ns",
    "neuron_active_ns",
    "neuron_inactive_ns",
    "barrier_ns_min",
    "barrier_ns_max",
)
"""Keys of a profile's optional ``timing`` table (nanoseconds)."""

SNN_PROFILE = "loihi"
"""The device a spiking agent's energy is reported on (tables, plots, the DNN/SNN ratio)."""
DNN_PROFILE = "cpu"
"""The device a DNN agent's energy is reported on (tables, plots, the DNN/SNN ratio)."""
DNN_PROFILES = (DNN_PROFILE, "gpu", "jetson_arm")
"""The conventional devices the run's console table prices a DNN on, :data:`DNN_PROFILE` first."""

PJ = 1e-12
NS = 1e-9


def _number(name: str, key: str, value, optional: bool = False) -> float | None:
    if value is None and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ValueError(f"energy profile {name!r}: {key} must be a finite number, got {value!r}")
    if value < 0:
        raise ValueError(f"energy profile {name!r}: {key} must be >= 0, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class DeviceProfile:
    """Energy (pJ) and optional time (ns) per operation of one device, with its source.

    Fields as in the data file's schema (see ``energy_profiles.yaml``): ``synop_pj``,
    ``routing_hop_pj``, ``mac_pj`` (None: priced at ``host_profile``), ``neuron_pj`` or the pair
    ``neuron_active_pj``/``neuron_inactive_pj``, ``event_driven``, ``timing``, ``citation``,
    ``notes``.

    Raises:
        ValueError: a missing, negative or non-numeric value, a MAC energy that is neither given
            nor delegated to a host profile, both kinds of neuron energy, unknown timing keys,
            or an empty citation.
    """

    name: str
    synop_pj: float
    citation: str
    mac_pj: float | None = None
    host_profile: str | None = None
    routing_hop_pj: float = 0.0
    neuron_pj: float | None = None
    neuron_active_pj: float | None = None
    neuron_inactive_pj: float | None = None
    event_driven: bool = True
    timing: Mapping[str, float] = field(default_factory=dict)
    notes: str = ""

    def __post_init__(self):
        name = self.name
        if not isinstance(name, str) or not name:
            raise ValueError(f"energy profile name must be a non-empty string, got {name!r}")
        _number(name, "synop_pj", self.synop_pj)
        _number(name, "routing_hop_pj", self.routing_hop_pj)
        for key in ("mac_pj", "neuron_pj", "neuron_active_pj", "neuron_inactive_pj"):
            _number(name, key, getattr(self, key), optional=True)
        if self.mac_pj is None and not self.host_profile:
            raise ValueError(f"energy profile {name!r}: give mac_pj, or host_profile to price MACs")
        split = (self.neuron_active_pj is None, self.neuron_inactive_pj is None)
        if split[0] != split[1]:
            raise ValueError(
                f"energy profile {name!r}: give both neuron_active_pj and neuron_inactive_pj"
            )
        if not split[0] and self.neuron_pj is not None:
            raise ValueError(
                f"energy profile {name!r}: give neuron_pj or the active/inactive pair, not both"
            )
        if not isinstance(self.event_driven, bool):
            raise ValueError(f"energy profile {name!r}: event_driven must be true or false")
        if not isinstance(self.timing, Mapping):
            raise ValueError(f"energy profile {name!r}: timing must be a mapping of {TIMING_KEYS}")
        unknown = sorted(set(self.timing) - set(TIMING_KEYS))
        if unknown:
            raise ValueError(
                f"energy profile {name!r}: unknown timing keys {unknown}; allowed: {TIMING_KEYS}"
            )
        for key, value in self.timing.items():
            _number(name, f"timing.{key}", value)
        object.__setattr__(self, "timing", MappingProxyType(dict(self.timing)))
        if not isinstance(self.citation, str) or not self.citation.strip():
            raise ValueError(f"energy profile {name!r}: a citation is required")

    @classmethod
    def from_mapping(cls, name: str, data) -> DeviceProfile:
        """Build a profile from one entry of a profiles YAML file."""
        if not isinstance(data, Mapping):
            raise ValueError(f"energy profile {name!r}: expected a mapping of fields, got {data!r}")
        allowed = {f.name for f in fields(cls)} - {"name"}
        unknown = sorted(set(data) - allowed)
        if unknown:
            raise ValueError(
                f"energy profile {name!r}: unknown fields {unknown}; allowed: {sorted(allowed)}"
            )
        missing = sorted({"synop_pj", "citation"} - set(data))
        if missing:
            raise ValueError(f"energy profile {name!r}: missing required fields {missing}")
        return cls(name=name, **data)

    def describe(self) -> str:
        """One line for ``python -m snn_bench.run --list``: per-op energies and the source."""
        synop = f"synop {self.synop_pj:g} pJ"
        if self.routing_hop_pj:
            synop += f" (+{self.routing_hop_pj:g} pJ routing hop)"
        mac = f"MAC {self.mac_pj:g} pJ" if self.mac_pj is not None else f"MAC: {self.host_profile}"
        if self.neuron_active_pj is not None:
            neuron = (
                f"neuron {self.neuron_active_pj:g}/{self.neuron_inactive_pj:g} pJ active/inactive"
            )
        elif self.neuron_pj is not None:
            neuron = f"neuron {self.neuron_pj:g} pJ"
        else:
            neuron = "neuron -"
        return f"{synop}; {mac}; {neuron} -- {self.citation}"


@cache
def _shipped() -> tuple[DeviceProfile, ...]:
    return tuple(_read_profiles(SHIPPED_PROFILES).values())


def _read_profiles(path: Path) -> dict[str, DeviceProfile]:
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise ValueError(f"cannot read energy profiles file {str(path)!r}: {exc}") from None
    except yaml.YAMLError as exc:
        raise ValueError(f"energy profiles file {str(path)!r} is not valid YAML: {exc}") from None
    if not isinstance(data, Mapping) or not isinstance(data.get("profiles"), Mapping):
        raise ValueError(
            f"energy profiles file {str(path)!r} must be a mapping with a 'profiles' mapping of "
            "name -> fields (see snn_bench/data/energy_profiles.yaml)"
        )
    profiles = {}
    for name, entry in data["profiles"].items():
        try:
            profiles[str(name)] = DeviceProfile.from_mapping(str(name), entry)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{path}: {exc}") from None
    return profiles


def load_profiles(path: str | Path | None = None) -> dict[str, DeviceProfile]:
    """The shipped device profiles, plus (or redefined by) those in the YAML file ``path``.

    The result is a new dict each call: add a :class:`DeviceProfile` to it to extend it in code.

    Raises:
        ValueError: the file is missing, not YAML, not in the schema, or a profile names a
            ``host_profile`` that does not exist (the message lists those that do).
    """
    profiles = {profile.name: profile for profile in _shipped()}
    if path is not None:
        profiles.update(_read_profiles(Path(path)))
    for profile in profiles.values():
        if profile.mac_pj is None:
            host = profiles.get(profile.host_profile)
            if host is None or host.mac_pj is None:
                raise ValueError(
                    f"energy profile {profile.name!r}: host_profile {profile.host_profile!r} "
                    f"is not a profile with a mac_pj; known profiles: {sorted(profiles)}"
                )
    return profiles


def get_profile(
    profile: str | DeviceProfile, profiles: Mapping[str, DeviceProfile] | None = None
) -> DeviceProfile:
    """Look a profile up by name (in ``profiles``, default the shipped table).

    Raises:
        ValueError: an unknown name; the message lists the known ones.
    """
    if isinstance(profile, DeviceProfile):
        return profile
    table = load_profiles() if profiles is None else profiles
    if profile not in table:
        raise ValueError(f"unknown energy profile {profile!r}; known profiles: {sorted(table)}")
    return table[profile]


@dataclass(frozen=True)
class EnergyEstimate:
    """Energy of one inference on one profile, in joules, split by kind of operation."""

    profile: str
    joules: float
    synop_j: float
    routing_j: float
    mac_j: float
    neuron_j: float
    host_j: float
    """Encoder and decoder ops (on Loihi: the x86 host)."""

    def power_w(self, control_hz: float) -> float:
        """Average power when one inference runs every control step at ``control_hz``."""
        return power_w(self.joules, control_hz)


def _count(counts: OpCounts | Mapping[str, float], key: str) -> float:
    value = counts[key] if isinstance(counts, Mapping) else getattr(counts, key)
    return float(value)


def energy_per_inference(
    counts: OpCounts | Mapping[str, float],
    profile: str | DeviceProfile,
    profiles: Mapping[str, DeviceProfile] | None = None,
) -> EnergyEstimate:
    """Energy of one inference with ``counts`` on ``profile`` (rule in the module docstring).

    ``counts`` is an :class:`~snn_bench.counting.OpCounts` or its ``as_dict()`` (e.g. from
    JSON). ``profiles`` resolves names (default: the shipped table).
    """
    table = load_profiles() if profiles is None else profiles
    device = get_profile(profile, table)
    mac_pj = device.mac_pj
    if mac_pj is None:
        mac_pj = get_profile(device.host_profile, table).mac_pj
    synops = _count(counts, "synops" if device.event_driven else "dense_synops")
    real_dense = _count(counts, "dense_macs") - _count(counts, "dense_synops")
    updates, spikes = _count(counts, "neuron_updates"), _count(counts, "spikes")
    if device.neuron_active_pj is not None:
        neuron_pj = (
            spikes * device.neuron_active_pj + (updates - spikes) * device.neuron_inactive_pj
        )
    else:
        neuron_pj = updates * (device.neuron_pj or 0.0)
    host = _count(counts, "encoder_ops") + _count(counts, "decoder_ops")
    parts = {
        "synop_j": synops * device.synop_pj * PJ,
        "routing_j": synops * device.routing_hop_pj * PJ,
        "mac_j": real_dense * mac_pj * PJ,
        "neuron_j": neuron_pj * PJ,
        "host_j": host * mac_pj * PJ,
    }
    return EnergyEstimate(profile=device.name, joules=sum(parts.values()), **parts)


def energy_table(
    counts: OpCounts | Mapping[str, float], profiles: Mapping[str, DeviceProfile] | None = None
) -> dict[str, float]:
    """Joules per inference on every profile, keyed by profile name (the leaderboard's
    ``energy{profile: joules_per_inference}``)."""
    table = load_profiles() if profiles is None else profiles
    return {name: energy_per_inference(counts, name, table).joules for name in table}


def power_w(joules_per_inference: float, control_hz: float) -> float:
    """Watts when one inference of ``joules_per_inference`` runs at ``control_hz``.

    Raises:
        ValueError: ``control_hz`` is not a positive finite number.
    """
    if not (isinstance(control_hz, int | float) and math.isfinite(control_hz) and control_hz > 0):
        raise ValueError(f"control_hz must be a positive finite number, got {control_hz!r}")
    return joules_per_inference * control_hz


def dnn_snn_ratio(
    dnn_counts: OpCounts | Mapping[str, float],
    snn_counts: OpCounts | Mapping[str, float],
    dnn_profile: str | DeviceProfile = DNN_PROFILE,
    snn_profile: str | DeviceProfile = SNN_PROFILE,
    profiles: Mapping[str, DeviceProfile] | None = None,
) -> float:
    """How many times more energy per inference the DNN takes on ``dnn_profile`` than the SNN
    on ``snn_profile`` (emulated; see the module docstring for why it will not match the
    measured 140x / 75x anchors).

    Raises:
        ValueError: the SNN's estimate is zero (the ratio is undefined).
    """
    dnn = energy_per_inference(dnn_counts, dnn_profile, profiles).joules
    snn = energy_per_inference(snn_counts, snn_profile, profiles).joules
    if snn == 0:
        raise ValueError("the SNN's energy per inference is 0: the DNN/SNN ratio is undefined")
    return dnn / snn


def time_per_inference(
    counts: OpCounts | Mapping[str, float],
    profile: str | DeviceProfile = "loihi",
    profiles: Mapping[str, DeviceProfile] | None = None,
) -> float:
    """Seconds one inference would take on a profile with timing data (Loihi).

    ``synops * synop_ns + spikes * neuron_active_ns + (neuron_updates - spikes) *
    neuron_inactive_ns + timesteps * barrier_ns_max``. Worst case on purpose, since a
    controller must meet its control period every step: the operations are summed as if one
    core ran them all in series (Loihi's 128 cores run in parallel, so it is an upper bound),
    3.5 ns is the stated bound per synop, and the barrier is the maximum of the measured
    113-465 ns. Host (x86) encoder/decoder time is not included. Inferences per second on the
    chip are at least ``1 / time_per_inference(...)``.

    Raises:
        ValueError: the profile has no (complete) timing data.
    """
    device = get_profile(profile, profiles)
    timing = device.timing
    missing = sorted(
        {"synop_ns", "neuron_active_ns", "neuron_inactive_ns", "barrier_ns_max"} - set(timing)
    )
    if missing:
        raise ValueError(f"energy profile {device.name!r} has no timing data for {missing}")
    updates, spikes = _count(counts, "neuron_updates"), _count(counts, "spikes")
    synops = _count(counts, "synops" if device.event_driven else "dense_synops")
    nanoseconds = (
        synops * timing["synop_ns"]
        + spikes * timing["neuron_active_ns"]
        + (updates - spikes) * timing["neuron_inactive_ns"]
        + _count(counts, "timesteps") * timing["barrier_ns_max"]
    )
    return nanoseconds * NS
