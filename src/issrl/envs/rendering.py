"""Pictures of the soccer task: the top-down scene with the camera's view, trajectories, animations.

Drawing uses Pillow (fast, headless); trajectory plots use matplotlib with the Agg backend;
animations are written frame by frame (GIF by Pillow always, MP4 by imageio-ffmpeg with `pip
install "issrl[video]"`).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from PIL import GifImagePlugin, Image, ImageDraw

from issrl.envs.camera import Camera
from issrl.envs.camera_image import BALL_RGB, GOAL_RGB
from issrl.envs.detection import ColourDetector

__all__ = ["ANIMATION_SUFFIXES", "AnimationWriter", "Scene", "Window", "draw_camera_view", "draw_detection", "draw_scene", "plot_trajectory", "save_animation"]

PIXELS_PER_M = 150
MARGIN_PX = 12
FIELD_RGB = (46, 139, 87)
LINE_RGB = (235, 235, 235)
ROBOT_RGB = (40, 40, 40)
CONE_RGB = (255, 255, 160)


class Scene(Protocol):
    """What the pictures read of the soccer task (`SoccerShootEnv`'s public geometry and state)."""

    field_length_m: float
    field_width_m: float
    behind_goal_m: float
    mouth_width_m: float
    goal_depth_m: float
    robot_length_m: float
    robot_width_m: float
    camera: Camera
    detector: ColourDetector

    @property
    def robot_pose(self) -> tuple[float, float, float]: ...

    @property
    def ball_position(self) -> tuple[float, float]: ...

    @property
    def ball_radius(self) -> float: ...

    def camera_image(self, noise: bool = True) -> np.ndarray: ...

    def observed_image(self) -> np.ndarray: ...


def _to_px(x: float, y: float, env: Scene) -> tuple[float, float]:
    """World metres to picture pixels (x to the right, +y up the picture)."""
    half_w = env.field_width_m / 2.0
    return MARGIN_PX + x * PIXELS_PER_M, MARGIN_PX + (half_w - y) * PIXELS_PER_M


def draw_camera_view(env: Scene) -> np.ndarray:
    """The robot camera's picture of the scene, noise-free (`SoccerShootEnv.camera_image`)."""
    return env.camera_image(noise=False)


def draw_detection(env: Scene, scale: int = 2) -> np.ndarray:
    """The paper's Fig. 8: the camera image of the current observation (`observed_image`, with
    its noise in the image modes) beside the detected image (ball white, goal grey), each
    enlarged `scale` times, with a gap between them."""
    image = env.observed_image()
    detected = env.detector.detect(image).detected_image()
    gap = np.full((image.shape[0], 4, 3), 255, dtype=np.uint8)
    both = np.concatenate([image, gap, detected], axis=1)
    return np.repeat(np.repeat(both, scale, axis=0), scale, axis=1)


def draw_scene(env: Scene) -> np.ndarray:
    """Top-down RGB picture: field, goal, ball, robot with its camera cone, camera view inset."""
    length = env.field_length_m + env.behind_goal_m
    width_px = int(2 * MARGIN_PX + length * PIXELS_PER_M)
    height_px = int(2 * MARGIN_PX + env.field_width_m * PIXELS_PER_M)
    image = Image.new("RGB", (width_px, height_px), (30, 30, 30))
    draw = ImageDraw.Draw(image)
    half_w = env.field_width_m / 2.0
    draw.rectangle([_to_px(0, half_w, env), _to_px(length, -half_w, env)], fill=FIELD_RGB, outline=LINE_RGB, width=2)
    gx, mouth, depth = env.field_length_m, env.mouth_width_m / 2.0, env.goal_depth_m
    draw.line([_to_px(gx, half_w, env), _to_px(gx, -half_w, env)], fill=LINE_RGB, width=1)
    draw.rectangle([_to_px(gx, mouth, env), _to_px(gx + depth, -mouth, env)], fill=GOAL_RGB, outline=LINE_RGB, width=2)

    x, y, heading = env.robot_pose
    fov = math.radians(env.camera.hfov_deg) / 2.0
    reach = 1.2
    cone = [_to_px(x, y, env)] + [
        _to_px(x + reach * math.cos(heading + a), y + reach * math.sin(heading + a), env) for a in (fov, -fov)
    ]
    overlay = image.copy()
    ImageDraw.Draw(overlay).polygon(cone, fill=CONE_RGB)
    image = Image.blend(image, overlay, 0.3)
    draw = ImageDraw.Draw(image)

    bx, by = env.ball_position
    r = env.ball_radius * PIXELS_PER_M
    cbx, cby = _to_px(bx, by, env)
    draw.ellipse([cbx - r, cby - r, cbx + r, cby + r], fill=BALL_RGB, outline=(0, 0, 0))

    half_l, half_b = env.robot_length_m / 2.0, env.robot_width_m / 2.0
    cos_h, sin_h = math.cos(heading), math.sin(heading)
    corners = [(half_l, half_b), (half_l, -half_b), (-half_l, -half_b), (-half_l, half_b)]
    body = [_to_px(x + cx * cos_h - cy * sin_h, y + cx * sin_h + cy * cos_h, env) for cx, cy in corners]
    draw.polygon(body, fill=ROBOT_RGB, outline=LINE_RGB)
    nose = _to_px(x + half_l * cos_h, y + half_l * sin_h, env)
    draw.line([_to_px(x, y, env), nose], fill=(255, 60, 60), width=3)

    inset = Image.fromarray(draw_camera_view(env))
    image.paste(inset, (MARGIN_PX + 4, MARGIN_PX + 4))
    draw.rectangle([MARGIN_PX + 3, MARGIN_PX + 3, MARGIN_PX + 5 + inset.width, MARGIN_PX + 5 + inset.height], outline=LINE_RGB)
    return np.asarray(image, dtype=np.uint8)


def plot_trajectory(
    env: Scene,
    robot_path: Sequence[tuple[float, float, float]],
    ball_path: Sequence[tuple[float, float]],
    path: str | Path,
    title: str = "",
    moments: Sequence[int] = (),
    camera_views: Sequence[np.ndarray] = (),
) -> Path:
    """Save a top-down PNG of the robot's and the ball's paths over one trial.

    Args:
        env: the environment (for the field geometry).
        robot_path: robot poses (x, y, heading) per step.
        ball_path: ball positions per step.
        path: output PNG.
        title: plot title.
        moments: step indices to mark with numbered robot outlines (the paper's Fig. 10 circles).
        camera_views: the robot's camera image at each moment, drawn numbered in a row below
            (none: the field alone).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Polygon, Rectangle

    if camera_views and len(camera_views) != len(moments):
        raise ValueError(f"{len(camera_views)} camera views for {len(moments)} moments")
    length = env.field_length_m + env.behind_goal_m
    half_w = env.field_width_m / 2.0
    field_height = 8 * env.field_width_m / length + 0.6
    if camera_views:
        columns = len(camera_views)
        view_height = 8 / columns * camera_views[0].shape[0] / camera_views[0].shape[1] + 0.4
        fig = plt.figure(figsize=(8, field_height + view_height))
        grid = fig.add_gridspec(2, columns, height_ratios=(field_height, view_height))
        ax = fig.add_subplot(grid[0, :])
        for number, (view, column) in enumerate(zip(camera_views, range(columns), strict=True), start=1):
            inset = fig.add_subplot(grid[1, column])
            inset.imshow(view)
            inset.set_title(str(number), fontsize=10, fontweight="bold")
            inset.set_xticks([])
            inset.set_yticks([])
    else:
        fig, ax = plt.subplots(figsize=(8, field_height))
    ax.add_patch(Rectangle((0, -half_w), length, 2 * half_w, facecolor="#2e8b57", edgecolor="k"))
    mouth = env.mouth_width_m / 2.0
    ax.add_patch(Rectangle((env.field_length_m, -mouth), env.goal_depth_m, 2 * mouth, facecolor="#4682e6", edgecolor="w"))
    ax.plot([env.field_length_m] * 2, [-half_w, half_w], color="w", lw=1)
    robot = np.asarray(robot_path, dtype=float)
    ball = np.asarray(ball_path, dtype=float)
    ax.plot(robot[:, 0], robot[:, 1], color="k", lw=1.5, label="robot")
    ax.plot(ball[:, 0], ball[:, 1], color="#ff8c00", lw=2, label="ball")
    ax.add_patch(Circle(tuple(ball[0]), env.ball_radius, facecolor="none", edgecolor="#ff8c00", ls="--"))
    ax.add_patch(Circle(tuple(ball[-1]), env.ball_radius, facecolor="#ff8c00", edgecolor="k"))
    half_l, half_b = env.robot_length_m / 2.0, env.robot_width_m / 2.0
    for number, index in enumerate(moments, start=1):
        x, y, heading = robot[index]
        c, s = math.cos(heading), math.sin(heading)
        corners = [(half_l, half_b), (half_l, -half_b), (-half_l, -half_b), (-half_l, half_b)]
        ax.add_patch(Polygon([(x + a * c - b * s, y + a * s + b * c) for a, b in corners], fill=False, ec="w"))
        ax.annotate(str(number), (x, y), color="yellow", fontsize=12, fontweight="bold", ha="center", va="center")
    ax.set_xlim(-0.05, length + 0.05)
    ax.set_ylim(-half_w - 0.05, half_w + 0.05)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title)
    ax.legend(loc="lower left")
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=100, bbox_inches="tight")
    plt.close(fig)
    return out


ANIMATION_SUFFIXES = (".gif", ".mp4")
"""The file types `AnimationWriter` writes."""


class AnimationWriter:
    """RGB frames to an animated GIF or an MP4 (by the file's suffix), one frame at a time, so the
    memory a long recording needs does not grow with its length.

    GIF: Pillow's frame-by-frame GIF functions (`GifImagePlugin.getheader` / `getdata`), every
    frame in the first frame's palette (256 colours: the scene's flat colours fit), each after the
    first only the rectangle that changed, looping. MP4:
    imageio's ffmpeg writer (`pip install "issrl[video]"`). The file appears under its name when
    the writer is closed (written beside it first), so an interrupted recording leaves none.
    """

    def __init__(self, path: str | Path, fps: int = 30) -> None:
        self.path = Path(path)
        self.suffix = self.path.suffix.lower()
        if self.suffix not in ANIMATION_SUFFIXES:
            raise ValueError(f"unsupported animation format {self.suffix!r} for {self.path}; use {' or '.join(ANIMATION_SUFFIXES)}")
        if not (isinstance(fps, int) and fps > 0):
            raise ValueError(f"fps={fps!r} must be a positive integer")
        self.fps = fps
        self.frames = 0
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._partial = self.path.with_name(f".{self.path.name}.partial{self.suffix}")
        self._palette: Image.Image | None = None
        self._previous: np.ndarray | None = None
        self._gif: Any = None
        self._mp4: Any = None
        if self.suffix == ".mp4":
            import imageio.v2 as imageio

            try:
                self._mp4 = imageio.get_writer(self._partial, format="FFMPEG", fps=fps, codec="libx264", macro_block_size=1)
            except OSError as exc:  # named by the file asked for, not by its hidden partial
                raise OSError(exc.errno, exc.strerror, str(self.path)) from None
            except (ImportError, ValueError, RuntimeError) as exc:
                raise ImportError(f'writing {self.path} needs imageio-ffmpeg: pip install "issrl[video]" ({exc})') from exc
        else:
            try:
                self._gif = open(self._partial, "wb")
            except OSError as exc:  # named by the file asked for, not by its hidden partial
                raise OSError(exc.errno, exc.strerror, str(self.path)) from None

    def append(self, frame: np.ndarray) -> None:
        """Add one RGB frame (height x width x 3, uint8)."""
        if self._mp4 is not None:
            self._mp4.append_data(np.asarray(frame))
        else:
            duration_ms = round(1000 / self.fps)
            pixels = np.ascontiguousarray(frame, dtype=np.uint8)
            if self._palette is None:
                self._palette = Image.fromarray(pixels).quantize(colors=256)
                header, _ = GifImagePlugin.getheader(self._palette, info={"loop": 0, "duration": duration_ms})
                for chunk in header:
                    self._gif.write(chunk)
                top, left, bottom, right = 0, 0, pixels.shape[0], pixels.shape[1]
            else:
                # Only the rectangle that changed is stored; GIF draws it over the frame before.
                rows, columns = np.nonzero((pixels != self._previous).any(axis=2))
                if len(rows):
                    top, left, bottom, right = rows.min(), columns.min(), rows.max() + 1, columns.max() + 1
                else:
                    top, left, bottom, right = 0, 0, 1, 1
            patch = Image.fromarray(pixels[top:bottom, left:right]).quantize(palette=self._palette)
            for chunk in GifImagePlugin.getdata(patch, offset=(int(left), int(top)), duration=duration_ms):
                self._gif.write(chunk)
            self._previous = pixels
        self.frames += 1

    def close(self) -> Path:
        """Finish the file and give it its name; the path written. Whatever fails on the way (a
        full disk at the last write) leaves no file behind."""
        try:
            if self._mp4 is not None:
                self._mp4.close()
            elif self._gif is not None:
                self._gif.write(b";")  # the GIF trailer
                self._gif.close()
            self._mp4 = self._gif = None
            if not self.frames:
                raise ValueError(f"no frames to write to {self.path}")
            os.replace(self._partial, self.path)
        except BaseException:
            self.abandon()
            raise
        return self.path

    def abandon(self) -> None:
        """Stop without a file (after an error or an interrupt): the partial file is removed even
        when closing it fails (a full disk refuses the buffer's last bytes)."""
        handles, self._mp4, self._gif = (self._mp4, self._gif), None, None
        try:
            for handle in handles:
                if handle is not None:
                    try:
                        handle.close()
                    except OSError:
                        pass
        finally:
            self._partial.unlink(missing_ok=True)

    def __enter__(self) -> AnimationWriter:
        return self

    def __exit__(self, kind: object, *rest: object) -> None:
        if kind is None:
            self.close()
        else:
            self.abandon()


def save_animation(frames: Sequence[np.ndarray], path: str | Path, fps: int = 30) -> Path:
    """Write RGB frames as an animated GIF or an MP4 (by the file's suffix), through `AnimationWriter`."""
    with AnimationWriter(path, fps) as writer:
        for frame in frames:
            writer.append(frame)
    return writer.path


class Window:
    """A live pygame window showing frames at a fixed rate (`render_mode="human"`).

    pygame is imported on the first frame; without it, an ImportError names the extra to install.
    """

    def __init__(self, title: str, fps: int) -> None:
        self.title = title
        self.fps = fps
        self._display: Any = None
        self._clock: Any = None

    def show(self, frame: np.ndarray) -> None:
        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
        try:
            import pygame
        except ImportError as exc:
            raise ImportError('render_mode="human" needs pygame: pip install "issrl[window]"') from exc
        if self._display is None:
            # A window needs a display; sound is not used, and its drivers' warnings are noise.
            os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
            pygame.display.init()
            self._display = pygame.display.set_mode((frame.shape[1], frame.shape[0]))
            pygame.display.set_caption(self.title)
            self._clock = pygame.time.Clock()
        surface = pygame.surfarray.make_surface(np.transpose(frame, (1, 0, 2)))
        self._display.blit(surface, (0, 0))
        pygame.event.pump()
        pygame.display.flip()
        self._clock.tick(self.fps)

    def close(self) -> None:
        if self._display is not None:
            import pygame

            pygame.display.quit()
            pygame.quit()
            self._display = None
