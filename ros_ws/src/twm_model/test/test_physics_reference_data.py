"""The packaged reference tables are unchanged copies of shared/reference."""

from pathlib import Path

from twm_model.physics.reference_data import REFERENCE_FILES, reference_bytes, reference_rows, table_5_4

HERE = Path(__file__).resolve()
CANDIDATES = [HERE.parents[4].parent / "shared" / "reference", Path("/work/shared/reference")]


def test_packaged_tables_are_byte_identical_to_shared_when_present():
    shared = [d for d in CANDIDATES if d.is_dir()]
    for d in shared:
        for name in REFERENCE_FILES:
            assert (d / name).read_bytes() == reference_bytes(name), name
    # without shared/ (a fresh machine) the packaged copies must still be complete and parseable
    for name in REFERENCE_FILES:
        assert reference_rows(name), name


def test_table_5_4_has_nine_rows():
    t = table_5_4()
    assert len(t) == 9
    assert t[("mock_shinsei", "stator")]["f_rayleigh_ritz_khz"] == 38.975
