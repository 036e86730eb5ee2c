"""The plot command writes a PNG of a preset's cross-sections and B0,9 mode shapes."""

from twm_model.reports.fit_geometry import main as fit_main
from twm_model.reports.plots import main


def test_plot_command_writes_png(tmp_path):
    out = tmp_path / "usr60.png"
    assert main(["usr60", "--rotor", "0.125", "-o", str(out)]) == 0
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000


def test_fit_geometry_report_lists_every_table_5_4_row(capsys):
    assert fit_main([]) == 0
    text = capsys.readouterr().out
    assert text.count("f_R-R (Table 5.4)") == 9 + 1  # nine rows; the 0.125 rotor appears for usr60 and mock
    assert "Table 3.4" in text
