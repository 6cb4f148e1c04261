"""`aresi analyze impulse` writes Figures 3.11-3.12 as PNG files."""

from aresi_cosim.orchestrator.cli import main


def test_impulse_response_figures_are_written(tmp_path, capsys):
    assert main(["analyze", "impulse", "--out", str(tmp_path)]) == 0
    for name in ("impulse_theta.png", "impulse_delta.png"):
        p = tmp_path / name
        assert p.is_file() and p.stat().st_size > 10_000
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
