"""Top-down rendering, camera inset, trajectory plot, animations."""

import numpy as np
import pytest
from PIL import Image

from issrl.envs.car import Primitive
from issrl.envs.rendering import AnimationWriter, draw_camera_view, plot_trajectory, save_animation
from issrl.envs.soccer import SoccerShootEnv


def test_rgb_array_render_is_a_picture_of_the_field():
    env = SoccerShootEnv(render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.shape[1] > frame.shape[0] > 300
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 5


def test_camera_view_shows_the_ball_straight_ahead_in_orange():
    env = SoccerShootEnv()
    env.reset(seed=0)
    env.set_state((1.0, 0.0, 0.0), (1.8, 0.0))
    view = draw_camera_view(env)
    assert view.shape == (env.camera.height_px, env.camera.width_px, 3)
    centre = view[:, env.camera.width_px // 2 - 3 : env.camera.width_px // 2 + 3]
    orange = (centre[..., 0] > 200) & (centre[..., 1] > 100) & (centre[..., 1] < 180) & (centre[..., 2] < 60)
    assert orange.sum() > 10


def test_render_before_reset_is_an_error():
    with pytest.raises(RuntimeError, match="before reset"):
        SoccerShootEnv(render_mode="rgb_array").render()


def test_episode_saved_as_gif_and_trajectory_png(tmp_path):
    env = SoccerShootEnv(render_mode="rgb_array")
    _, info = env.reset(seed=0)
    frames, robot, ball = [env.render()], [info["robot_pose"]], [info["ball_position"]]
    for _ in range(5):
        *_, info = env.step(int(Primitive.FORWARD))
        frames.append(env.render())
        robot.append(info["robot_pose"])
        ball.append(info["ball_position"])
    gif = save_animation(frames, tmp_path / "episode.gif", fps=10)
    with Image.open(gif) as image:
        assert image.n_frames == 6
    png = plot_trajectory(env, robot, ball, tmp_path / "path.png", title="t", moments=[0, 5])
    with Image.open(png) as image:
        assert image.format == "PNG" and image.width > 300


def test_unknown_animation_format_is_named(tmp_path):
    with pytest.raises(ValueError, match="'.avi'"):
        save_animation([np.zeros((4, 4, 3), np.uint8)], tmp_path / "x.avi")


def _stripes(count):
    frames = []
    for i in range(count):
        frame = np.zeros((12, 20, 3), np.uint8)
        frame[:, :, 1] = 120
        frame[:, 2 * i: 2 * i + 2] = (230, 120, 20)
        frames.append(frame)
    return frames


def test_gif_frames_are_written_one_at_a_time_and_read_back_exactly(tmp_path):
    # Frames 2 and 3 are alike (an unchanged frame is stored as a one-pixel patch).
    frames = _stripes(6)
    frames.insert(3, frames[2].copy())
    path = tmp_path / "clip.gif"
    with AnimationWriter(path, fps=20) as writer:
        for frame in frames:
            writer.append(frame)
            assert not path.exists()  # the file gets its name only when complete
    assert writer.frames == 7 and [p.name for p in tmp_path.iterdir()] == ["clip.gif"]
    with Image.open(path) as gif:
        assert gif.n_frames == 7 and gif.info["loop"] == 0 and gif.info["duration"] == 50
        for index, frame in enumerate(frames):
            gif.seek(index)
            np.testing.assert_array_equal(np.asarray(gif.convert("RGB")), frame)


def test_an_interrupted_recording_leaves_no_file(tmp_path):
    with pytest.raises(KeyboardInterrupt), AnimationWriter(tmp_path / "clip.gif") as writer:
        writer.append(_stripes(1)[0])
        raise KeyboardInterrupt
    assert list(tmp_path.iterdir()) == []


def test_mp4_is_written_when_imageio_ffmpeg_is_there(tmp_path):
    pytest.importorskip("imageio_ffmpeg", reason='MP4 needs the video extra: pip install "issrl[video]"')
    import imageio.v3 as iio

    path = save_animation(_stripes(5), tmp_path / "clip.mp4", fps=10)
    frames = list(iio.imiter(path, plugin="FFMPEG"))
    assert len(frames) == 5 and frames[0].shape == (12, 20, 3)
