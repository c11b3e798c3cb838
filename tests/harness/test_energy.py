"""Energies equal counts x profile values; the shipped table is the spec's; bad input is refused."""

from __future__ import annotations

import pytest

from snn_bench.scoring import energy
from snn_bench.scoring.energy import DeviceProfile, load_profiles

# per inference: 150 dense synops of which 100 effective, 50 dense real-valued MACs
COUNTS = {
    "synops": 100.0,
    "macs": 30.0,
    "dense_macs": 200.0,
    "dense_synops": 150.0,
    "neuron_updates": 40.0,
    "spikes": 10.0,
    "encoder_ops": 5.0,
    "decoder_ops": 7.0,
    "timesteps": 5,
}

SPEC_TABLE = {  # shared/spec/energy.md, "Device profiles", in pJ
    "loihi": {"synop_pj": 23.6, "routing_hop_pj": 3.5, "mac_pj": None,
              "host_profile": "cmos45_fp32", "neuron_active_pj": 81.0, "neuron_inactive_pj": 52.0},
    "truenorth": {"synop_pj": 26.0, "mac_pj": None, "neuron_pj": 0.0},
    "spinnaker2": {"synop_pj": 450.0, "mac_pj": None, "neuron_pj": 2190.0},
    "cmos45_fp32": {"synop_pj": 0.9, "mac_pj": 4.6, "neuron_pj": None},
    "cmos45_int8": {"synop_pj": 0.03, "mac_pj": 0.23, "neuron_pj": None},
    "cpu": {"synop_pj": 8600.0, "mac_pj": 8600.0, "neuron_pj": None},
    "gpu": {"synop_pj": 300.0, "mac_pj": 300.0, "neuron_pj": None},
    "jetson_arm": {"synop_pj": 900.0, "mac_pj": 900.0, "neuron_pj": None},
}  # fmt: skip


def test_shipped_profiles_are_the_spec_table_with_citations():
    profiles = load_profiles()
    assert list(profiles) == list(SPEC_TABLE)
    for name, expected in SPEC_TABLE.items():
        for key, value in expected.items():
            assert getattr(profiles[name], key) == value, (name, key)
        assert profiles[name].citation
    assert "Davies" in profiles["loihi"].citation and "Table 2" in profiles["loihi"].citation
    assert "Horowitz" in profiles["cmos45_int8"].citation
    assert dict(profiles["loihi"].timing) == {
        "synop_ns": 3.5,
        "neuron_active_ns": 8.4,
        "neuron_inactive_ns": 5.3,
        "barrier_ns_min": 113.0,
        "barrier_ns_max": 465.0,
    }


@pytest.mark.parametrize(
    ("profile", "picojoules"),
    [
        ("loihi", 100 * (23.6 + 3.5) + 50 * 4.6 + 10 * 81 + 30 * 52 + 12 * 4.6),
        ("truenorth", 100 * 26 + 50 * 4.6 + 12 * 4.6),
        ("spinnaker2", 100 * 450 + 50 * 4.6 + 40 * 2190 + 12 * 4.6),
        ("cmos45_fp32", 100 * 0.9 + 50 * 4.6 + 12 * 4.6),
        ("cmos45_int8", 100 * 0.03 + 50 * 0.23 + 12 * 0.23),
        ("cpu", (150 + 50 + 12) * 8600),  # not event driven: every synapse every step
        ("gpu", (150 + 50 + 12) * 300),
        ("jetson_arm", (150 + 50 + 12) * 900),
    ],
)
def test_energy_is_counts_times_profile_values(profile, picojoules):
    estimate = energy.energy_per_inference(COUNTS, profile)
    assert estimate.joules == pytest.approx(picojoules * 1e-12, rel=1e-12)
    parts = estimate.synop_j + estimate.routing_j + estimate.mac_j + estimate.neuron_j
    assert parts + estimate.host_j == pytest.approx(estimate.joules, rel=1e-12)
    assert energy.energy_table(COUNTS)[profile] == estimate.joules


def test_power_ratio_and_loihi_time():
    estimate = energy.energy_per_inference(COUNTS, "loihi")
    assert estimate.power_w(50.0) == pytest.approx(estimate.joules * 50)
    cpu = energy.energy_per_inference(COUNTS, "cpu").joules
    assert energy.dnn_snn_ratio(COUNTS, COUNTS) == pytest.approx(cpu / estimate.joules)
    nanoseconds = 100 * 3.5 + 10 * 8.4 + 30 * 5.3 + 5 * 465
    assert energy.time_per_inference(COUNTS) == pytest.approx(nanoseconds * 1e-9)
    with pytest.raises(ValueError, match="no timing data"):
        energy.time_per_inference(COUNTS, "cpu")
    with pytest.raises(ValueError, match="control_hz"):
        energy.power_w(1.0, 0)
    with pytest.raises(ValueError, match="undefined"):
        energy.dnn_snn_ratio(COUNTS, dict.fromkeys(COUNTS, 0))


def test_unknown_profile_lists_the_known_ones():
    with pytest.raises(ValueError, match=r"unknown energy profile 'tpu'.*'loihi'"):
        energy.energy_per_inference(COUNTS, "tpu")


def test_user_profiles_extend_the_table(tmp_path):
    path = tmp_path / "mine.yaml"
    path.write_text(
        "profiles:\n  my_chip:\n    synop_pj: 2.0\n    host_profile: cpu\n    mac_pj: null\n"
        "    neuron_pj: 1.0\n    citation: our lab measurement, 2026\n"
    )
    profiles = load_profiles(path)
    assert "loihi" in profiles and "my_chip" in profiles
    estimate = energy.energy_per_inference(COUNTS, "my_chip", profiles)
    assert estimate.joules == pytest.approx((100 * 2 + 50 * 8600 + 40 * 1 + 12 * 8600) * 1e-12)
    profiles["by_code"] = DeviceProfile("by_code", synop_pj=1.0, mac_pj=1.0, citation="test")
    assert energy.energy_table(COUNTS, profiles)["by_code"] == pytest.approx(162e-12)
    assert "my_chip" not in load_profiles()


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("profiles: [1, 2", "not valid YAML"),
        ("chips: {}", "'profiles' mapping"),
        ("profiles:\n  x:\n    synop_pj: 1\n", r"missing required fields \['citation'\]"),
        ("profiles:\n  x:\n    synop_pj: -1\n    mac_pj: 1\n    citation: c\n", "must be >= 0"),
        ("profiles:\n  x:\n    synop_pj: one\n    mac_pj: 1\n    citation: c\n", "finite number"),
        ("profiles:\n  x:\n    synop: 1\n    citation: c\n", r"unknown fields \['synop'\]"),
        ("profiles:\n  x:\n    synop_pj: 1\n    citation: c\n", "give mac_pj, or host_profile"),
        (
            "profiles:\n  x:\n    synop_pj: 1\n    mac_pj: null\n    host_profile: tpu\n"
            "    citation: c\n",
            r"host_profile 'tpu'.*known profiles: \['cmos45_fp32'",
        ),
        (
            "profiles:\n  x:\n    synop_pj: 1\n    mac_pj: 1\n    neuron_active_pj: 2\n"
            "    citation: c\n",
            "both neuron_active_pj and neuron_inactive_pj",
        ),
        (
            "profiles:\n  x:\n    synop_pj: 1\n    mac_pj: 1\n    timing: {hop_ns: 1}\n"
            "    citation: c\n",
            r"unknown timing keys \['hop_ns'\]",
        ),
    ],
)
def test_malformed_profile_files_get_clear_errors(tmp_path, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ValueError, match=message):
        load_profiles(path)


def test_missing_profile_file_is_named(tmp_path):
    with pytest.raises(ValueError, match="cannot read energy profiles file"):
        load_profiles(tmp_path / "nope.yaml")


def test_run_list_prints_the_energy_profiles(capsys):
    from snn_bench.run import main

    assert main(["--list"]) == 0
    out = capsys.readouterr().out
    assert "Energy profiles" in out
    for name, profile in load_profiles().items():
        assert f"  {name:<12} {profile.describe()}" in out
    assert "synop 23.6 pJ (+3.5 pJ routing hop)" in out and "Davies et al." in out
