"""Watch or record one episode of a controller: ``python -m agents.enjoy``.

    python -m agents.enjoy --controller mpc --env trawlgym/TrackKeeping-BF9-v0 --video bf9.mp4
    python -m agents.enjoy --controller autopilot --env trackkeeping --beaufort 9 --wind-from 330 --wave-from 0 \\
        --current-from 0 --every 10 --video haul_bf9.gif

``--controller``: a shipped controller name (configs/agents), a controller YAML or a policy folder
(agents.registry.load_spec); ``--env``: a registered id (``trawlgym/...``), an env config name (configs/envs) or a
YAML path. One ship in a ``TrackKeepingVectorEnv(1)`` is stepped exactly as the benchmark runner steps it
(agents.runner: the controller's ``reset(1, seeds)``, then ``act(obs, info)`` with the instrument info,
agents.base), from ``reset(seed=--seed)`` with the weather ``--beaufort`` and ``--wind-from`` / ``--wave-from`` /
``--current-from`` fix (deg the weather comes from, reset option ``weather``), until the episode ends or ``--steps``.

Frames (envs.render: map with trails, track-up zooms of ship and gear, weather, actuators) are drawn of the
states 0, k, 2k, ... (k = ``--every``, default 1: every control interval) and of the last state; so ``--steps N``
gives N + 1 frames at ``--every 1``, as gymnasium's RecordVideo records a reset and N steps. A controller that
predicts its path (``predicted_paths(north_m, east_m)``, the MPC's: agents.mpc_controller) has its plan of ship and
gear drawn over each frame (env overlays, envs.overlays). ``--video`` writes them at ``--fps`` (default the env's
``render_fps``, 10: ten times real time at every step, 10 k times with ``--every k``):
* ``.gif``: Pillow (matplotlib's own dependency, always there), one palette for all frames; keep it short
  (``--every``) since a GIF holds every frame.
* ``.mp4``: H.264 through imageio and imageio-ffmpeg (the ``video`` extra: ``pip install 'trawlgym[video]'``),
  streamed frame by frame.
gymnasium's own RecordVideo wrapper needs moviepy, which the ``video`` extra installs too (moviepy 2.x needs
Pillow < 12: .ci/constraints.txt pins Pillow 11.3.0). For a video of an env of one's own loop, ``open_video(path,
fps)`` here takes ``render()`` frames one by one.

Without ``--video`` the episode runs and its summary is printed (``--show`` also shows the frames in a pyplot window
where there is a display). A progress bar (tqdm) counts the steps on stderr (``--no-progress``). Bad arguments exit
with status 2 and a message naming the argument (argparse's convention).
"""
from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Optional, Protocol

import numpy as np

VIDEO_SUFFIXES = (".gif", ".mp4")
PLAN_OVERLAYS = (("MPC plan: ship", "ship_north_m", "ship_east_m"), ("MPC plan: gear", "gear_north_m", "gear_east_m"))
GIF_BLENDS = 16  # the GIF palette: each of matplotlib's tab10 colours blended with white in this many steps
GIF_GREYS = 32  # and a grey ramp (black to white): the frame's lines, text and their anti-aliased edges


def gif_palette() -> list[int]:
    """A fixed 256-colour palette (flat RGB list) for the frames: the renderer draws in matplotlib's tab10 colours
    and greys on white, so their blends with white (anti-aliasing) and a grey ramp cover nearly every pixel, and a
    colour that first appears late in an episode (the torque bar's red) keeps its own index."""
    from matplotlib.colors import TABLEAU_COLORS, to_rgb

    colours = []
    for name in TABLEAU_COLORS:
        base = np.array(to_rgb(name))
        colours += [base + (1.0 - base) * k / GIF_BLENDS for k in range(GIF_BLENDS)]
    colours += [np.full(3, k / (GIF_GREYS - 1)) for k in range(GIF_GREYS)]
    flat = [int(round(255 * c)) for rgb in colours for c in rgb]
    return flat + flat[-3:] * (256 - len(colours))


# ------------------------------------------------------------------------------------------- video files
class VideoWriter(Protocol):
    def append(self, frame: np.ndarray) -> None: ...

    def close(self) -> None: ...


class GifWriter:
    """An animated GIF through Pillow: every frame mapped to one fixed palette (``gif_palette``; no dithering, so the
    unchanged parts of consecutive frames stay identical and Pillow stores only what changed), looping."""

    def __init__(self, path: Path, fps: float) -> None:
        from PIL import Image

        self._image = Image
        self.path, self.duration_ms = path, max(10, round(1000.0 / fps))
        self.frames: list = []
        self.palette = Image.new("P", (1, 1))
        self.palette.putpalette(gif_palette())

    def append(self, frame: np.ndarray) -> None:
        im = self._image.fromarray(np.ascontiguousarray(frame))
        self.frames.append(im.quantize(palette=self.palette, dither=self._image.Dither.NONE))

    def close(self) -> None:
        if not self.frames:
            raise RuntimeError(f"{self.path}: no frames to write")
        self.frames[0].save(self.path, save_all=True, append_images=self.frames[1:], duration=self.duration_ms, loop=0)


class Mp4Writer:
    """H.264 (yuv420p, what browsers and players take) through imageio-ffmpeg, frame by frame."""

    def __init__(self, path: Path, fps: float) -> None:
        import imageio.v2 as imageio

        # macro_block_size 1: the frame's own size (800 x 500 is even, as yuv420p needs), not rounded up to 16
        self._writer = imageio.get_writer(path, fps=fps, codec="libx264", pixelformat="yuv420p", macro_block_size=1)

    def append(self, frame: np.ndarray) -> None:
        self._writer.append_data(frame)

    def close(self) -> None:
        self._writer.close()


def video_problem(path: Path) -> Optional[str]:
    """Why ``path`` cannot be written as a video (None if it can): its suffix, its folder, a missing package."""
    if path.suffix.lower() not in VIDEO_SUFFIXES:
        return f"expected a file ending in {' or '.join(VIDEO_SUFFIXES)}, got {str(path)!r}"
    if not path.parent.is_dir():
        return f"the folder {str(path.parent)!r} of {str(path)!r} does not exist"
    if path.suffix.lower() == ".mp4":
        try:
            import imageio  # noqa: F401
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            return ("writing .mp4 needs imageio and imageio-ffmpeg: pip install 'trawlgym[video]' "
                    "(a .gif needs only Pillow)")
    return None


def open_video(path: Path | str, fps: float) -> VideoWriter:
    """A writer for ``path`` (.gif or .mp4, ``video_problem``) at ``fps`` frames per second: ``append(frame)`` each
    (H, W, 3) uint8 frame, then ``close()``."""
    path = Path(path)
    problem = video_problem(path)
    if problem is not None:
        raise ValueError(problem)
    return GifWriter(path, fps) if path.suffix.lower() == ".gif" else Mp4Writer(path, fps)


# ------------------------------------------------------------------------------------------- the episode
@dataclass
class Summary:
    """One episode as run: steps (control intervals), frames drawn, return, how it ended, and what the task asks:
    the RMS of the task's cross-track error (m) and the peak shaft torque ratio (Q / Q_rated)."""

    steps: int
    frames: int
    episode_return: float
    ended: str  # "terminated", "truncated" or "stopped" (--steps reached first)
    success: bool
    cross_track_rms_m: float
    peak_torque_ratio: float

    def line(self, drawn: bool = True) -> str:
        """The summary in one line (``drawn``: with the frame count)."""
        return (f"{self.steps} steps ({self.ended}{', success' if self.success else ''}), return {self.episode_return:.1f}, "
                f"cross-track RMS {self.cross_track_rms_m:.1f} m, peak Q/Q_rated {self.peak_torque_ratio:.2f}"
                + (f", {self.frames} frames" if drawn else ""))


def draw_predictions(venv, controller) -> None:
    """The controller's predicted path of ship and gear as the env's overlays, if it predicts one
    (``predicted_paths(north_m, east_m)``, agents.mpc_controller.MPCController), anchored at the ship's position."""
    predict = getattr(controller, "predicted_paths", None)
    if not callable(predict):
        return
    from ship.model import IDX

    state = venv.core.state
    paths = predict(state[:, IDX["x"]], state[:, IDX["y"]])
    for name, north, east in PLAN_OVERLAYS:
        n, e = paths[north][0], paths[east][0]
        if np.isfinite(n).all() and np.isfinite(e).all():
            venv.set_overlay(name, n, e)
        else:
            venv.clear_overlays(name)


def run_episode(venv, controller, seed: int, weather: Optional[dict], steps: Optional[int], every: int,
                on_frame: Callable[[np.ndarray], None], draw: Callable[[], np.ndarray],
                progress: Optional[Any] = None) -> Summary:
    """One episode of ``controller`` on ship 0 of the one-ship vector env ``venv``, the runner's loop
    (agents.runner._run_batch): frames ``draw()`` of the states 0, every, 2 every, ... and the last go to
    ``on_frame``; at most ``steps`` steps (None: until the episode ends); ``progress`` (a tqdm bar) is updated by 1
    a step."""
    from .base import instrument_info, reset_instruments

    obs, _ = venv.reset(seed=[seed], options=None if weather is None else {"weather": [weather]})
    controller.reset(1, [seed])
    info = reset_instruments(venv)
    limit = int(venv.core.max_steps[0]) + 1 if steps is None else steps  # the episode's own time limit ends it
    if progress is not None and progress.total is None:
        progress.total = limit
        progress.refresh()
    total, errors, peak, frames, ended, success = 0.0, [], 0.0, 0, "stopped", False
    for t in range(limit):
        actions = controller.act(obs, info)
        if t % every == 0:
            draw_predictions(venv, controller)
            on_frame(draw())
            frames += 1
        obs, reward, terminated, truncated, step_info = venv.step(actions)
        total += float(reward[0])
        errors.append(float(step_info["cross_track_m"][0]))
        peak = max(peak, float(step_info["shaft_torque_ratio"][0]))
        if progress is not None:
            progress.update(1)
        if terminated[0] or truncated[0]:
            ended, success = ("terminated" if terminated[0] else "truncated"), bool(step_info["is_success"][0])
            break
        info = instrument_info(step_info)
    venv.clear_overlays()  # the last state: no plan was made for it
    on_frame(draw())
    rms = math.sqrt(float(np.mean(np.square(errors)))) if errors else 0.0
    return Summary(len(errors), frames + 1, total, ended, success, rms, peak)


# ------------------------------------------------------------------------------------------- command line
def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m agents.enjoy", description="Run one episode of a controller; record it.")
    p.add_argument("--controller", required=True, help="controller name (configs/agents), YAML path or policy folder")
    p.add_argument("--env", required=True, help="env id (trawlgym/...), env config name (configs/envs) or YAML path")
    p.add_argument("--seed", type=int, default=0, help="the episode's seed (default 0)")
    p.add_argument("--beaufort", type=int, help="the weather scenario of this Beaufort number (default: the env's draw)")
    for key in ("wind", "wave", "current"):
        p.add_argument(f"--{key}-from", type=float, metavar="DEG",
                       help=f"the direction the {key}{'s' if key == 'wave' else ''} come{'' if key == 'wave' else 's'} "
                            "from, deg clockwise from north (default: the env's draw)")
    p.add_argument("--steps", type=int, help="at most this many steps (default: until the episode ends)")
    p.add_argument("--every", type=int, default=1, help="a frame every this many steps (default 1)")
    p.add_argument("--video", type=Path, help="write the frames to this .mp4 or .gif file")
    p.add_argument("--fps", type=float, help="frames per second of the video (default the env's render_fps, 10)")
    p.add_argument("--show", action="store_true", help="show the frames in a window (needs a display)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def env_arguments(text: str) -> dict:
    """TrackKeepingVectorEnv keyword arguments for ``--env``: a registered trawlgym id's (its preset), else a config."""
    import gymnasium as gym

    import envs  # noqa: F401  (registers the ids)

    if text in gym.registry:
        spec = gym.spec(text)
        if spec.entry_point != "envs.track_keeping:TrackKeepingEnv":
            raise ValueError(f"{text!r} is not a trawlgym environment (its entry point is {spec.entry_point!r})")
        return dict(spec.kwargs)
    return {"config": text}


def fixed_weather(args: argparse.Namespace, core) -> Optional[dict]:
    """The reset option ``weather`` that --beaufort and the --*-from arguments ask for (None: the env's draws)."""
    fixed: dict[str, Any] = {}
    if args.beaufort is not None:
        names = [sc.name for sc in core.weather.scenarios if sc.beaufort == args.beaufort]
        if not names:
            have = sorted({sc.beaufort for sc in core.weather.scenarios if sc.beaufort is not None})
            raise ValueError(f"this env has no Beaufort {args.beaufort} scenario (it has Beaufort {have})")
        fixed["scenario"] = names[0]
    for key in ("wind", "wave", "current"):
        value = getattr(args, f"{key}_from")
        if value is not None:
            fixed[f"{key}_from_deg"] = value
    return fixed or None


def _checked(args: argparse.Namespace, p: argparse.ArgumentParser) -> None:
    """Arguments that need no env: counts and the video file."""
    for name in ("steps", "every"):
        value = getattr(args, name)
        if value is not None and value < 1:
            p.error(f"argument --{name}: must be >= 1, got {value}")
    if args.fps is not None and not (math.isfinite(args.fps) and args.fps > 0):
        p.error(f"argument --fps: must be a positive number, got {args.fps}")
    for key in ("wind", "wave", "current"):
        value = getattr(args, f"{key}_from")
        if value is not None and not math.isfinite(value):
            p.error(f"argument --{key}-from: must be a finite angle in degrees, got {value}")
    if args.video is not None:
        problem = video_problem(args.video)
        if problem is not None:
            p.error(f"argument --video: {problem}")


def build(args: argparse.Namespace, p: argparse.ArgumentParser):
    """The one-ship env, the controller on it and the fixed weather; a bad --env, --controller or --beaufort is an
    argparse error naming it."""
    from envs.vector import TrackKeepingVectorEnv

    from .base import ControllerContext
    from .registry import load_spec, make

    try:
        venv = TrackKeepingVectorEnv(1, **env_arguments(args.env))
    except Exception as exc:  # ConfigError, ValueError, FileNotFoundError: all say what is wrong with the env
        p.error(f"argument --env: {exc}")
    try:
        weather = fixed_weather(args, venv.core)
    except ValueError as exc:
        p.error(f"argument --beaufort: {exc}")
    try:
        controller = make(load_spec(args.controller), ControllerContext.from_env(venv))
    except Exception as exc:  # an unknown name, a bad params key, a missing dependency or policy file
        p.error(f"argument --controller: {exc}")
    return venv, controller, weather


def main(argv: Optional[list[str]] = None) -> int:
    p = parser()
    try:
        args = p.parse_args(argv)
        _checked(args, p)
        venv, controller, weather = build(args, p)
    except SystemExit as exc:  # argparse's errors (status 2, message on stderr) and --help (0)
        return int(exc.code or 0)
    from tqdm import tqdm

    from envs.render import Renderer

    renderer = Renderer(venv.core, human=args.show, overlays=venv.overlays)
    fps = args.fps or float(venv.metadata["render_fps"])
    writer = open_video(args.video, fps) if args.video is not None else None
    on_frame = writer.append if writer is not None else (lambda frame: None)
    draw = (lambda: renderer.draw(0)) if writer is not None or args.show else (lambda: np.zeros((1, 1, 3), np.uint8))
    # (without --video or --show no frame is drawn: the episode runs at the controller's and the env's speed)
    with tqdm(total=args.steps, unit="step", disable=args.no_progress, file=sys.stderr, desc=str(args.controller)) as bar:
        summary = run_episode(venv, controller, args.seed, weather, args.steps, args.every, on_frame, draw, bar)
    if writer is not None:
        writer.close()
    renderer.close()
    venv.close()
    where = f"; {args.video} ({args.video.stat().st_size / 1e6:.2f} MB)" if args.video is not None else ""
    drawn = writer is not None or args.show
    print(f"{args.controller} on {args.env}, seed {args.seed}: {summary.line(drawn)}{where}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
