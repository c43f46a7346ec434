"""Learning-curve helper: resumed runs supersede re-logged steps; smoothing; the PNG."""
import json

import pytest

from mjswarm_train import curves


def test_resumed_rows_supersede_the_old_ones(tmp_path):
    rows = [(100, 0.1), (200, 0.2), (300, 0.3), (200, 0.25), (300, 0.35), (400, 0.4)]
    lines = ["time/total_timesteps,swarm/episode/success"] + [f"{s},{v}" for s, v in rows]
    (tmp_path / "progress.csv").write_text("\n".join(lines) + "\n")
    (tmp_path / "eval.jsonl").write_text(
        json.dumps({"timesteps": 300, "success_rate": 0.5}) + "\n")
    series = curves.read_progress(tmp_path)
    assert series["swarm/episode/success"] == [(100, 0.1), (200, 0.25), (300, 0.35),
                                               (400, 0.4)]
    assert series["eval/success_rate"] == [(300, 0.5)]


def test_smooth_is_a_trailing_mean():
    assert curves.smooth([1.0, 3.0, 5.0, 7.0], 2) == pytest.approx([1.0, 2.0, 4.0, 6.0])


def test_plot_writes_a_png(tmp_path):
    pytest.importorskip("matplotlib")
    lines = ["time/total_timesteps,swarm/reward"] + [f"{k * 10},{-k}" for k in range(1, 30)]
    (tmp_path / "progress.csv").write_text("\n".join(lines) + "\n")
    out = curves.plot(tmp_path, tmp_path / "c.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 5000
