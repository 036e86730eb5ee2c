"""Where maps are cached: one directory that ``make maps``, a node started by hand and the tests all find."""

from twm_model.physics.realtime.map_cache import cache_dir


def test_without_environment_variables_the_cache_is_the_users(monkeypatch, tmp_path):
    monkeypatch.delenv("TWM_MAP_CACHE", raising=False)
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    monkeypatch.setenv("HOME", str(tmp_path))
    assert cache_dir() == tmp_path / ".cache" / "twm-emu" / "maps"
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache_dir() == tmp_path / "xdg" / "twm-emu" / "maps"
    monkeypatch.setenv("TWM_MAP_CACHE", str(tmp_path / "mine"))
    assert cache_dir() == tmp_path / "mine"

