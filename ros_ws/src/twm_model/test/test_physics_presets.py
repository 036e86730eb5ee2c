"""Presets: every packaged file loads; (5.10) data agree with the tables; validation names the bad field."""

import copy
import math

import pytest
import yaml

from twm_model.physics.reference_data import rotor_fem_khz, table_5_4
from twm_model.physics.structure.presets import PresetError, _read, list_presets, load_preset, parse_preset


def test_all_presets_load_with_every_rotor():
    assert set(list_presets()) >= {"usr60", "mock_shinsei", "one_sided", "two_sided"}
    expected = {
        "usr60": {"nom", "0.095", "0.105", "0.115", "0.125", "0.135"},
        "mock_shinsei": {"0.125"},
        "one_sided": {"0.150", "0.160", "0.170", "0.180"},
        "two_sided": {"0.170", "0.180", "0.190"},
    }
    for name, keys in expected.items():
        p = load_preset(name)
        assert set(p.rotor_keys) == keys
        for k in keys:
            assert p.with_rotor(k).rotor.key == k
    assert load_preset("usr60", rotor=0.125).rotor.lip_height == pytest.approx(0.125 * 0.0254)


def test_modal_update_data_match_the_thesis_tables():
    t54, fem = table_5_4(), rotor_fem_khz()
    for name in ("mock_shinsei", "one_sided", "two_sided"):
        p = load_preset(name)
        row = t54[(name, "stator")]
        assert p.stator_modal.f_ideal == pytest.approx(row["f_ideal_30c_khz"] * 1e3)
        assert p.stator_modal.delta_f == pytest.approx(row["delta_f_nonideal_hz"])
        assert p.stator_f_rr_thesis == pytest.approx(row["f_rayleigh_ritz_khz"] * 1e3)
        for k in p.rotor_keys:
            if (name, f"rotor_{k}") in t54:
                assert p.with_rotor(k).rotor.modal.f_ideal == pytest.approx(
                    t54[(name, f"rotor_{k}")]["f_ideal_30c_khz"] * 1e3
                )
    # rotors: FEM x 0.997 (5.3.2)
    for name, motor in (("usr60", "usr60"), ("one_sided", "one_sided"), ("two_sided", "two_sided")):
        p = load_preset(name)
        for k in p.rotor_keys:
            r = p.with_rotor(k).rotor
            lip = f"{r.lip_height / 0.0254:.3f}"
            if (motor, lip) in fem:
                assert r.f_fem == pytest.approx(fem[(motor, lip)] * 1e3)
                assert r.modal.f_ideal == pytest.approx(fem[(motor, lip)] * 1e3 * 0.997, rel=2e-5)
    assert load_preset("two_sided", "0.190").rotor.f_fem is None  # extrapolated, flagged


def test_stator_update_rule_reproduces_table_5_4_and_gives_usr60():
    # f_ideal = 0.996 x mean(Table 3.5 pair), delta f = 0.996 x difference, as 5.3.2 did
    t35 = {"mock_shinsei": (40.031, 40.210), "one_sided": (29.651, 29.828), "two_sided": (29.398, 29.569)}
    for name, (lo, hi) in t35.items():
        row = table_5_4()[(name, "stator")]
        assert 0.996 * (lo + hi) / 2 == pytest.approx(row["f_ideal_30c_khz"], abs=6e-4)
        assert 0.996 * (hi - lo) * 1e3 == pytest.approx(row["delta_f_nonideal_hz"], abs=0.6)
    p = load_preset("usr60")
    assert p.stator_modal.f_ideal == pytest.approx(0.996 * (39.278 + 39.273) / 2 * 1e3, abs=0.1)
    assert p.stator_modal.mode_rotation == pytest.approx(2 * math.pi / 9 / 32)


def test_mode_rotations_table_3_5():
    lam = 2 * math.pi / 9
    assert load_preset("mock_shinsei").stator_modal.mode_rotation == pytest.approx(3 * lam / 32)
    assert load_preset("one_sided").stator_modal.mode_rotation == pytest.approx(lam / 16)
    assert load_preset("two_sided").stator_modal.mode_rotation == pytest.approx(lam / 16)


def _data(name="usr60"):
    return copy.deepcopy(_read(name)[0])


def _expect(data, match):
    with pytest.raises(PresetError, match=match):
        parse_preset(data, "usr60")


def test_validation_names_the_bad_field():
    d = _data()
    d["stator"]["segments"][2]["layers"][0]["z_top_m"] = -0.01
    _expect(d, r"usr60\.stator\.segments\[2\]\.layers\[0\]\.z_top_m: must be > z_bottom_m")
    d = _data()
    d["stator"]["segments"][1]["layers"][0]["material"] = "unobtainium"
    _expect(d, r"usr60\.stator\.segments\[1\]\.layers\[0\]\.material: unknown material 'unobtainium'")
    d = _data()
    del d["contact"]["preload_n"]
    _expect(d, r"usr60\.contact\.preload_n: required field missing")
    d = _data()
    d["contact"]["preload_n"] = -5
    _expect(d, r"usr60\.contact\.preload_n: must be > 0")
    d = _data()
    d["stator"]["segments"][2]["r_in_m"] = 0.005
    _expect(d, r"usr60\.stator\.segments\[2\]\.r_in_m: must be >= r_out_m of segments\[1\]")
    d = _data()
    d["stator"]["segments"][2]["layers"][1]["z_top_m"] = 0.0
    _expect(d, r"usr60\.stator\.segments\[2\]\.layers: layers overlap")
    d = _data()
    d["rotors"]["0.125"]["lip_height_in"] = "thick"
    _expect(d, r"usr60\.rotors\.0\.125\.lip_height_in: must be a number")
    d = _data()
    d["stator"]["teeth"][0]["count"] = 7.5
    _expect(d, r"usr60\.stator\.teeth\[0\]\.count: must be an integer")
    d = _data()
    d["contact"]["r_out_m"] = 0.031
    _expect(d, r"usr60\.contact: contact annulus")
    d = _data()
    d["default_rotor"] = "0.2"
    _expect(d, r"usr60\.default_rotor")


def test_unknown_preset_and_rotor():
    with pytest.raises(PresetError, match="unknown preset"):
        load_preset("usr61")
    with pytest.raises(PresetError, match="unknown rotor"):
        load_preset("usr60", rotor="0.2")


def test_a_copied_file_is_a_new_motor(tmp_path):
    d = _data("mock_shinsei")
    d["name"] = "my_motor"
    d["contact"]["preload_n"] = 200.0
    path = tmp_path / "my_motor.yaml"
    path.write_text(yaml.safe_dump(d))
    p = load_preset(path)
    assert p.name == "my_motor" and p.preload == 200.0
