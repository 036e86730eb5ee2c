"""The operating-point map (physics/opmap.py): accuracy against the full model, the cache."""

from importlib import resources

import numpy as np
import pytest
import yaml

from twm_model.physics.contact.nonideal_wave import WaveGrid
from twm_model.physics.realtime import opmap
from twm_model.reports import opmap_check

#: A map small enough to build in seconds, for the cache tests.
TINY = opmap.MapSpec(frequency_points=3, temperature_points=3, amplitude_points=4, amplitude_span=10.0,
                     speed_ratio=(0.0, 0.5, 1.0, 1.5), coarse_frequency_points=2, coarse_temperature_points=2,
                     coarse_amplitude_points=2, rho=(0.0, 0.5), coarse_speed_ratio=(0.0, 1.0, 2.0),
                     voltage=(100.0, 150.0), wave=WaveGrid((1,), 12, 120), n_steps=120)


def test_map_matches_the_full_model_on_held_out_points():
    """The map against the full model (bench/opmap_error.py reports more points and the torque error at fixed speed):
    the pure traveling wave, midway between nodes in f, x(T) and ln A; the no-load speed within 2 % and the
    torque-speed curve within 2.5 % of rated (the calibrated USR60's torque-speed curve is steeper than the
    earlier plant's: 2.1 % at the worst of these six points)."""
    rows, rated_torque, rated_speed = opmap_check.evaluate("usr60", "nom", 6, np.random.default_rng(11),
                                                           standing=False)
    curve = [r[5] for r in rows]
    speed = [r[6] for r in rows if np.isfinite(r[6])]
    assert len(speed) >= 4  # most points have a no-load speed in the bracket
    assert max(speed) <= 0.02
    assert max(curve) <= 0.025


def test_temperature_axis_is_uniform_in_the_shift_coordinate_and_crowds_below_40_C():
    m = opmap.load_or_build("usr60", "nom")
    assert np.allclose(np.diff(m.temperature_x), np.diff(m.temperature_x)[0])
    assert np.all(np.diff(m.temperature) > 0)
    below = np.sum(m.temperature < 313.15)
    assert below > m.temperature.size / 2  # the polymer's moduli fall fivefold between 20 and 40 C
    # the kernel's conversion reproduces the coordinate at the nodes
    x = [opmap.x_of_temperature(m.x_table[0], m.x_table[1], t) for t in m.temperature]
    np.testing.assert_allclose(x, m.temperature_x, atol=1e-9)


def test_cache_builds_once_and_reloads_the_same_arrays(tmp_path, monkeypatch):
    monkeypatch.setenv("TWM_MAP_CACHE", str(tmp_path))
    calls = []
    first = opmap.load_or_build("usr60", "nom", spec=TINY, workers=1, progress=lambda i, n: calls.append(i))
    assert calls  # built
    calls.clear()
    again = opmap.load_or_build("usr60", "nom", spec=TINY, workers=1, progress=lambda i, n: calls.append(i))
    assert not calls  # loaded
    assert again.key == first.key
    np.testing.assert_array_equal(again.fine, first.fine)
    np.testing.assert_array_equal(again.coarse, first.coarse)
    assert again.constants == first.constants


def test_a_corrupt_cache_entry_is_rebuilt(tmp_path, monkeypatch):
    monkeypatch.setenv("TWM_MAP_CACHE", str(tmp_path))
    good = opmap.load_or_build("usr60", "nom", spec=TINY, workers=1)
    (contact,) = tmp_path.glob("usr60-nom-contact-*.npz")
    contact.write_bytes(b"not a zip file")
    rebuilt = opmap.load_or_build("usr60", "nom", spec=TINY, workers=1)
    np.testing.assert_array_equal(rebuilt.fine, good.fine)


def test_cache_key_follows_the_preset_content_not_its_comments(tmp_path):
    text = (resources.files("twm_model.physics.structure") / "presets" / "usr60.yaml").read_text()
    key, _ = opmap._preset_digest("usr60", "nom", False, TINY)
    commented = tmp_path / "commented" / "usr60.yaml"
    commented.parent.mkdir()
    commented.write_text(text + "\n# a comment changes nothing\n")
    assert opmap._preset_digest(commented, "nom", False, TINY)[0] == key
    data = yaml.safe_load(text)
    data["contact"]["preload_n"] *= 1.01
    changed = tmp_path / "usr60.yaml"
    changed.write_text(yaml.safe_dump(data))
    assert opmap._preset_digest(changed, "nom", False, TINY)[0] != key
    assert opmap._preset_digest("usr60", "nom", True, TINY)[0] != key  # ideal and real linear tables differ
    assert opmap._preset_digest("usr60", "0.115", False, TINY)[0] != key


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_lookup_of_a_non_finite_temperature_is_clamped_not_nan(bad):
    m = opmap.load_or_build("usr60", "nom")
    out, _ = m.lookup(m.frequency[3], bad, m.amplitude[-5], 0.0, 0.9)
    assert np.all(np.isfinite(out))
