"""``maxaccel plot``: one PNG per paper figure (Figs. 2-8), from direct simulation or a tiny
database, and one-line errors for bad input."""

from __future__ import annotations

from pathlib import Path

import pytest

from agents.cli import main
from dynamics.commands import plot as plot_cmd
from dynamics.plots import paper as plots

#: axes per figure: Fig. 2 and the a(v) figures have two panels; the contour figures add a colorbar
EXPECTED_AXES = {"2": 2, "3": 2, "4": 2, "5": 2, "6": 3, "7": 3, "8": 3}
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture
def axes_count(monkeypatch: pytest.MonkeyPatch) -> dict[str, int]:
    """Record len(fig.axes) of every figure saved, keyed by PNG file name."""
    seen: dict[str, int] = {}
    original = plots.save_figure

    def spy(fig, out, dpi=120):  # type: ignore[no-untyped-def]
        seen[Path(out).name] = len(fig.axes)
        return original(fig, out, dpi)

    monkeypatch.setattr(plots, "save_figure", spy)
    return seen


def _check_png(path: Path, min_bytes: int = 20_000) -> None:
    assert path.is_file(), path
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC
    assert min_bytes < len(data) < 600_000, (path, len(data))


def test_every_figure_by_simulation(tmp_path: Path, axes_count: dict[str, int],
                                    capsys: pytest.CaptureFixture[str]) -> None:
    """All figures without --db: the a(v) figures simulate 2 vehicles × (4 + 6 + 5) speed-ups."""
    assert main(["plot", "--figure", "all", "--out-dir", str(tmp_path), "--no-progress", "--dpi", "60"]) == 0
    printed = capsys.readouterr().out.split()
    assert [Path(p).name for p in printed] == [plot_cmd.FILENAMES[f] for f in plot_cmd.FIGURES]
    for fig_no, name in plot_cmd.FILENAMES.items():
        _check_png(tmp_path / name, min_bytes=8_000)
        assert axes_count[name] == EXPECTED_AXES[fig_no], name


def test_surface_style_and_gear_spline(tmp_path: Path, axes_count: dict[str, int]) -> None:
    assert main(["plot", "--figure", "8", "--style", "surface", "--model", "gear_spline",
                 "--out-dir", str(tmp_path), "--dpi", "60"]) == 0
    name = "fig8_fit_v_slope_v3_gear_spline.png"
    _check_png(tmp_path / name, min_bytes=8_000)
    assert axes_count[name] == 2  # two 3-D axes, no colorbar


def _tiny_db(path: Path) -> None:
    """A database with exactly the runs of Fig. 3 (V1 and V2, 4 surfaces, 0°, 0 kg), written by
    the real simulator and sampling rule."""
    from dynamics.sim.manoeuvre import MODEL_VERSION, simulate_speed_up
    from dynamics.sim.sampling import sample_series
    from dynamics.sweep.database import RunRecord, connect, write_run
    from dynamics.vehicle.loader import load_vehicle

    conn = connect(path)
    for category, preset, _ in plot_cmd.CARS:
        vehicle = load_vehicle(preset)
        for surface in plot_cmd.SURFACES:
            result = simulate_speed_up(vehicle, 0.0, 0.0, surface)
            params = {"slope_deg": 0.0, "load_kg": 0.0, "surface": surface}
            record = RunRecord(preset, category, params, "compiled", MODEL_VERSION, "test", 0.0, result.summary)
            write_run(conn, record, sample_series(result.series))
    conn.close()


def test_figures_from_database(tmp_path: Path, axes_count: dict[str, int]) -> None:
    db = tmp_path / "tiny.db"
    _tiny_db(db)
    out = tmp_path / "figs"
    assert main(["plot", "--figure", "3,6", "--db", str(db), "--out-dir", str(out), "--dpi", "60"]) == 0
    for fig_no in ("3", "6"):
        name = plot_cmd.FILENAMES[fig_no]
        _check_png(out / name, min_bytes=8_000)
        assert axes_count[name] == EXPECTED_AXES[fig_no]
    # Fig. 4 needs slope runs that the tiny database does not hold: a one-line error naming the fix
    rc = main(["plot", "--figure", "4", "--db", str(db), "--out-dir", str(out)])
    assert rc == 2
    assert not (out / plot_cmd.FILENAMES["4"]).exists()


def test_db_curve_breaks_at_shifts() -> None:
    curve = plots.curve_from_samples([4.0, 5.0, 6.0, 7.0], [3.0, 2.9, 2.0, 1.9], [1, 1, 2, 2], "x")
    assert curve.v_mps.size == 5 and curve.markers
    assert curve.v_mps[2] != curve.v_mps[2]  # NaN between gear 1 and gear 2


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["--figure", "9"], "unknown figure '9'"),
        (["--figure", "2,x"], "unknown figure 'x'"),
        (["--figure", ""], "--figure"),
        (["--db", "/nonexistent/maxaccel.db", "--figure", "3"], "no database at"),
        (["--dpi", "5", "--figure", "2"], "--dpi"),
    ],
)
def test_bad_input_is_one_line_exit_2(argv: list[str], needle: str, tmp_path: Path,
                                      capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["plot", *argv, "--out-dir", str(tmp_path)])
    err = capsys.readouterr().err
    assert rc == 2
    assert needle in err
    assert err.strip().count("\n") == 0, err
    assert err.startswith("maxaccel plot: error:")
    assert not list(tmp_path.iterdir())
