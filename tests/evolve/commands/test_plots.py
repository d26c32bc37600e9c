"""evolve's figures are written as PNG files, also from empty data."""

from evolve.commands.plots import plot_angles, plot_body_angles, plot_fitness, plot_xy
from evolve.commands.replay import EpisodeTrace

PNG = b"\x89PNG\r\n\x1a\n"


def test_every_plot_writes_a_png(tmp_path):
    rows = [
        {"gen": 1, "min": 0.0, "mean": 1.0, "max": 2.0},
        {"gen": 2, "min": 1.0, "mean": 2.0, "max": 3.0},
    ]
    run = {
        "label": "a",
        "trace": {"t": [0.0, 0.1], "roll": [0.0, 0.1], "pitch": [0.0, 0.2], "yaw": [0.0, 0.0]},
    }
    paths = [tmp_path / f"{name}.png" for name in ("fitness", "empty", "angles", "xy", "no_trace")]
    plot_fitness(rows, paths[0])
    plot_fitness([], paths[1])
    plot_angles([run], paths[2], "angles")
    plot_xy([("a", [0.0, 1.0], [1.0, 2.0])], paths[3], "x", "y", "xy", "o-")
    plot_body_angles(EpisodeTrace(), paths[4])
    for path in paths:
        data = path.read_bytes()
        assert data[:8] == PNG and len(data) > 1000, path
