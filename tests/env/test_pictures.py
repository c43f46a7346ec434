"""Videos and plots from recorded arrays are real pictures (not blank, drones drawn)."""
import dataclasses

import numpy as np
import pytest

from mjswarm_env import SwarmConfig
from mjswarm_env.evaluation import Trajectory

iio = pytest.importorskip("imageio.v3")
pytest.importorskip("matplotlib")
from mjswarm_env import evaluate_cli, plots, video  # noqa: E402

N, T = 3, 40
CONFIG = SwarmConfig.from_kwargs(num_drones=N, obstacle_density=3 / 64)


def made_trajectory():
    """Drones flying straight lines from x = -3 to x = +3 at 2 m height; one collision."""
    s = np.linspace(0.0, 1.0, T + 1)[:, None]
    qpos = np.zeros((T + 1, N, 7))
    qpos[..., 0] = -3.0 + 6.0 * s
    qpos[..., 1] = np.array([-2.0, 0.0, 2.0])
    qpos[..., 2] = 2.0
    qpos[..., 3] = 1.0
    contact = np.zeros((T + 1, N), dtype=bool)
    contact[20:25, 1] = True
    return Trajectory(episode=0, qpos=qpos, goal=np.tile([[3.0, -2, 2], [3, 0, 2], [3, 2, 2]],
                                                         (T + 1, 1, 1)),
                      drone_contact=contact, obstacle_contact=np.roll(contact, 5, axis=0),
                      obstacle_xy=np.array([[-1.5, 3.5], [0.5, -3.5], [2.5, 1.5]]),
                      obstacle_radius=np.full(3, 0.3), goal_radius=0.5, control_dt=0.01)


def assert_picture(img):
    img = np.asarray(img)
    assert img.ndim == 3 and img.shape[-1] in (3, 4)
    colors = np.unique(img[..., :3].reshape(-1, 3), axis=0)
    assert len(colors) > 20 and img[..., :3].std() > 10


@pytest.mark.parametrize("camera", ["swarm", "top"])
def test_video_frames_show_the_swarm_moving(tmp_path, camera):
    traj = made_trajectory()
    opts = video.VideoOptions(width=160, height=120, camera=camera, fps=25)
    frames = video.render_frames(traj, CONFIG, opts)
    assert len(frames) == len(video.frame_rows(traj, opts)) == 11
    for f in frames:
        assert f.shape == (120, 160, 3) and f.dtype == np.uint8
        assert_picture(f)
    assert np.abs(frames[0].astype(int) - frames[-1]).sum() > 0   # the drones moved
    path = video.write_video(frames, tmp_path / "clip.gif", fps=opts.fps)
    back = iio.imread(path, index=None)
    assert back.shape[0] == len(frames)
    assert_picture(back[len(frames) // 2])


def test_video_options_and_formats(tmp_path):
    with pytest.raises(ValueError, match="video.camera"):
        video.VideoOptions(camera="side")
    with pytest.raises(ValueError, match="video.width"):
        video.VideoOptions(width=4)
    with pytest.raises(ValueError, match="video.cutaway"):
        video.VideoOptions(cutaway=20.0)
    assert video.CAMERAS == evaluate_cli.CAMERAS
    frames = [np.zeros((16, 16, 3), np.uint8)] * 2
    with pytest.raises(ValueError, match="suffixes"):
        video.write_video(frames, tmp_path / "clip.avi")
    try:
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        with pytest.raises(RuntimeError, match="imageio-ffmpeg"):
            video.write_video(frames, tmp_path / "clip.mp4")
    else:
        assert video.write_video(frames, tmp_path / "clip.mp4").stat().st_size > 0
    long = made_trajectory()
    assert len(video.frame_rows(long, video.VideoOptions(max_frames=5))) <= 5


def test_trajectory_plot_is_a_real_picture(tmp_path):
    traj = made_trajectory()
    path = plots.plot_trajectory(traj, tmp_path / "map.png")
    img = iio.imread(path)
    assert_picture(img)
    # The collision marker (pure red) is drawn where drone 1 started touching: the same map
    # without contacts has fewer red pixels (the legend's marker is in both).
    quiet = dataclasses.replace(traj, drone_contact=np.zeros_like(traj.drone_contact))
    other = iio.imread(plots.plot_trajectory(quiet, tmp_path / "quiet.png"))

    def red(im):
        rgb = im[..., :3].astype(int)
        return ((rgb[..., 0] > 240) & (rgb[..., 1] < 20) & (rgb[..., 2] < 20)).sum()

    assert red(img) > red(other) + 20


def test_trajectory_onsets_and_npz_round_trip(tmp_path):
    traj = made_trajectory()
    onsets = traj.collision_onsets("drone")
    assert onsets.sum() == 1 and onsets[20, 1]
    assert traj.collision_onsets("obstacle")[25, 1]
    traj.save_npz(tmp_path / "t.npz")
    back = Trajectory.load_npz(tmp_path / "t.npz")
    np.testing.assert_array_equal(back.qpos, traj.qpos)
    assert (back.goal_radius, back.control_dt) == (0.5, 0.01)
    with pytest.raises(ValueError, match="kind"):
        traj.collision_onsets("wall")


def test_metric_vs_parameter_plot(tmp_path):
    values = (1, 2, 4, 8, 16)
    rows = [{"success_rate": 1 - 0.1 * i, "collision_rate": 0.05 * i} for i in range(5)]
    flat = [{"success_rate": 0.5, "collision_rate": 0.5}] * 5
    path = plots.plot_metric_vs_parameter({"policy": (values, rows), "hover": (values, flat)},
                                          "num_drones", tmp_path / "scaling.png")
    assert_picture(iio.imread(path))
    with pytest.raises(ValueError, match="metrics"):
        plots.plot_metric_vs_parameter({"a": (values, rows)}, "num_drones",
                                       tmp_path / "x.png", metrics=("speed",))


def test_demo_writes_its_metrics_video_and_plot(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    from mjswarm_env import demo
    assert demo.main(["--episode-steps", "20", "--num-drones", "2",
                      "--out", str(tmp_path)]) == 0
    assert "| hover |" in capsys.readouterr().out
    for name in ("results.json", "episode0.gif", "trajectory.png"):
        assert (tmp_path / name).stat().st_size > 1000
