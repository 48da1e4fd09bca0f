"""The ``view`` and ``render`` subcommands of the ``ikviewer`` command line.

Importing this module is cheap: GL and imgui-bundle are imported inside the commands.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from ..errors import IkViewerError, InputError


def parse_size(text: str) -> tuple[int, int]:
    """``"1280x720"`` -> (1280, 720); InputError when malformed."""
    try:
        w, h = (int(v) for v in text.lower().replace("*", "x").split("x"))
    except ValueError:
        raise InputError(f"--size: expected WIDTHxHEIGHT like 1280x720, found {text!r}") from None
    if not (16 <= w <= 16384 and 16 <= h <= 16384):
        raise InputError(f"--size: {w}x{h} out of range (16..16384 per side)")
    return w, h


def _files(args) -> tuple[str | Path, str | Path | None]:
    if args.skeleton:
        return args.skeleton, args.motion
    if args.motion:
        raise InputError("a motion file needs its skeleton: ikviewer view SKELETON.asf MOTION.amc")
    from .assets import default_files

    return default_files()


# ------------------------------------------------------------------------- view
def cmd_view(args) -> int:
    from .settings import Settings

    if sys.platform.startswith("linux") and not (
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    ):
        raise IkViewerError(
            "no display (DISPLAY is not set): the viewer needs a window; "
            "use 'ikviewer render' for images without one"
        )
    settings = Settings.load()
    asf, amc = _files(args)
    size = parse_size(args.size) if args.size else None
    if args.quit_after_frames is not None and args.quit_after_frames < 1:
        raise InputError("--quit-after-frames must be at least 1")
    state, load_error = _open_state(asf, amc, settings)
    if load_error is None:
        from .chains import apply_chain

        apply_chain(state, args.start, args.end)
        _apply_effectors(state, args)
    else:
        print(f"ikviewer: {load_error}", file=sys.stderr)
    from .viewer import ViewerApp

    app = ViewerApp(
        state,
        size=size,
        settings=settings,
        quit_after_frames=args.quit_after_frames,
        screenshot=args.screenshot,
    )
    app.tiers.idle_sleep = True  # few frames while nothing moves (presenter.Tiers)
    try:
        app.run()
    except RuntimeError as exc:  # the runner asserts when no window can be made
        raise IkViewerError(f"cannot open the viewer window: {exc}") from None
    if args.screenshot:
        print(f"wrote {args.screenshot}")
    if args.save_pose:
        from .document import save_pose

        if not save_pose(state, args.save_pose):
            raise IkViewerError(state.error or f"cannot write {args.save_pose}")
        print(f"wrote {args.save_pose}")
    status = 2 if load_error is not None else 0
    if _run_as_the_ikviewer_command():
        # the window is closed and the settings saved: leave without the ~0.5-2 s the
        # interpreter takes to tear down the compiled kernels and GL libraries
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(status)
    return status


def _run_as_the_ikviewer_command() -> bool:
    """Whether this process is the ``ikviewer`` command (or ``python -m ikviewer``), not
    a program that called ``cli.main`` itself."""
    p = Path(sys.argv[0]) if sys.argv and sys.argv[0] else Path()
    return p.name == "ikviewer" or (p.name == "__main__.py" and p.parent.name == "ikviewer")


def _apply_effectors(state, args) -> None:
    """``--frame``, then ``--effector/--orient/--pin/--root`` as ``ikviewer solve`` reads
    them (its own parsing function)."""
    from ..cli_solve import effectors_from_args
    from .effector_edits import from_cli

    if args.frame:
        n = state.motion.n_frames if state.motion is not None else 0
        if not 0 <= args.frame < n:
            raise InputError(f"--frame {args.frame} out of range 0..{max(n - 1, 0)}")
        state.show_frame(args.frame)
    effs = effectors_from_args(args, state.skeleton)
    if effs or args.root:
        from_cli(state, effs, args.root)


def _open_state(asf, amc, settings):
    """(state, None), or, when a file fails to load, a state on what did load (the
    skeleton without its bad motion, else the built-in skeleton) and the error, which the
    window shows in its banner: the viewer opens anyway, as a user who mistyped a file
    would want, and can open another file from there."""
    from .assets import default_files
    from .document import state_from_files
    from .state import describe_exception

    try:
        return state_from_files(asf, amc, settings=settings), None
    except IkViewerError as exc:
        error = describe_exception(exc)
    state = None
    if amc is not None:
        try:
            state = state_from_files(asf, None, settings=settings)
        except IkViewerError:
            state = None
    if state is None:
        state = state_from_files(*default_files(), settings=settings)
    state.report_error(error)
    return state, error


# ----------------------------------------------------------------------- render
def render_image(
    asf,
    amc=None,
    *,
    frame: int = 0,
    start=None,
    end=None,
    target=None,
    size: tuple[int, int] = (1280, 720),
    beside=None,
):
    """Render one frame offscreen (EGL, no window) after solving IK toward ``target``
    when given (``"default"``: where the viewer puts the ball at start); returns
    ((H, W, 3) uint8 image, AppState). ``beside``: (target skeleton, its motion) drawn
    beside, as File > Retarget onto... shows a retarget's target."""
    import numpy as np

    from ..core.camera import OrbitCamera
    from ..render import render_offscreen
    from . import solver_settings
    from .chains import apply_chain
    from .document import state_from_files
    from .scene_view import scene_for
    from .view import ViewState

    state = state_from_files(asf, amc)
    if state.motion is not None:
        n = state.motion.n_frames
        if not 0 <= frame < n:
            raise InputError(f"--frame: index {frame} out of range 0..{n - 1}")
        state.show_frame(frame)
    elif frame:
        raise InputError("--frame needs a motion file")
    apply_chain(state, start, end)
    if target == "default":
        target = state.default_target()
    show_target = target is not None
    if show_target:
        t = np.asarray(target, dtype=np.float64)
        if t.shape != (3,) or not np.all(np.isfinite(t)):
            raise InputError(f"--target: expected 3 finite numbers, got {target!r}")
        state.set_target(t, clamp=False)
        solver_settings.set_iterations_per_frame(state, state.options.max_iterations)
        state.solve_until_done(max_frames=20)
        if state.result is None:
            raise IkViewerError(state.error or "IK failed")
    view = ViewState(show_target=show_target, show_chain=bool(show_target or start or end))
    if beside is not None:
        from .retarget_state import beside_scene

        view.partner = beside_scene(state, *beside, frame)
    scene = scene_for(state, view)  # the look the viewer gives the same state
    cam = OrbitCamera()
    cam.frame(scene.points(), aspect=size[0] / size[1])
    return render_offscreen(scene, cam, size=size), state


def cmd_render(args) -> int:
    from ..render import save_png

    size = parse_size(args.size)
    if (args.out is None) == (args.video is None):
        raise InputError("render: give --out FILE.png (one frame) or --video FILE.mp4|.gif")
    if args.video is not None:
        from .video_export import render_video

        return render_video(args, size)
    if args.effectors or args.frames or args.fps is not None:
        raise InputError("render: --effectors, --frames and --fps go with --video")
    img, state = render_image(
        args.skeleton,
        args.motion,
        frame=args.frame,
        start=args.start,
        end=args.end,
        target="default" if args.ball and args.target is None else args.target,
        size=size,
        beside=args.beside,
    )
    save_png(img, args.out)
    msg = f"wrote {args.out} ({size[0]}x{size[1]})"
    if state.result is not None:
        msg += f"; IK {state.status}, error {state.result.error:.3g}"
    print(msg)
    return 0


# ----------------------------------------------------------------------- parser
def add_effector_arguments(sp) -> None:
    """``view``'s --frame, --effector, --orient, --pin, --root (meanings as in ``ikviewer
    solve``) and --save-pose."""
    sp.add_argument("--frame", type=int, default=0, help="0-based frame shown (default 0)")
    from ..cli_solve import add_effector_args

    add_effector_args(sp)
    sp.add_argument(
        "--save-pose", metavar="POSE.amc", help="on exit, write the pose shown as a one-frame AMC"
    )


def add_parsers(sub) -> None:
    """Add ``view`` and ``render`` to the CLI's subparsers."""
    sp = sub.add_parser(
        "view",
        help="open the interactive viewer (the default command)",
        description="Open the viewer window; with no file, the built-in skeleton and pose.",
    )
    sp.add_argument("skeleton", nargs="?", help="ASF skeleton file")
    sp.add_argument("motion", nargs="?", help="AMC motion file")
    sp.add_argument("--start", help="start bone of the IK chain")
    sp.add_argument("--end", help="end bone of the IK chain (the end effector)")
    add_effector_arguments(sp)
    sp.add_argument(
        "--quit-after-frames", type=int, metavar="N", help="close the window after N frames"
    )
    sp.add_argument(
        "--screenshot",
        metavar="FILE.png",
        help="save the window as PNG when it closes (after 20 frames unless "
        "--quit-after-frames says otherwise)",
    )
    sp.add_argument(
        "--size",
        metavar="WxH",
        help="window size, e.g. 1280x720 (default: the size it had last time)",
    )
    sp.set_defaults(func=cmd_view)
    _add_render_parser(sub)


def _add_render_parser(sub) -> None:
    sp = sub.add_parser(
        "render",
        help="render one frame to PNG, or a motion to MP4/GIF, offscreen (no window)",
        description="Render one frame (--out) or a video of the motion (--video) through EGL "
        "with the viewer's renderer, after solving IK toward --target when given.",
    )
    sp.add_argument("skeleton", help="ASF skeleton file")
    sp.add_argument("motion", nargs="?", help="AMC motion file")
    sp.add_argument("--frame", type=int, default=0, help="0-based frame index (default 0)")
    sp.add_argument("--start", help="start bone of the IK chain")
    sp.add_argument("--end", help="end bone of the IK chain")
    sp.add_argument(
        "--target",
        type=float,
        nargs=3,
        metavar=("X", "Y", "Z"),
        help="IK target in file units; solved before rendering",
    )
    sp.add_argument(
        "--ball",
        action="store_true",
        help="show the target ball where the viewer puts it at start, solved (as --target)",
    )
    sp.add_argument("--out", metavar="FILE.png", help="PNG file to write (one frame)")
    sp.add_argument(
        "--beside",
        nargs=2,
        metavar=("TARGET", "MOTION"),
        help="draw a second character beside (a retarget's target skeleton or robot and its "
        "motion), as the viewer's File > Retarget onto... does",
    )
    sp.add_argument(
        "--video",
        metavar="OUT.mp4",
        help="write the motion as a video instead: .mp4 (H.264) or .gif (docs/cli.md)",
    )
    sp.add_argument("--frames", metavar="A-B", help="video: 0-based frame range (default all)")
    sp.add_argument(
        "--fps",
        type=float,
        help="video: frames per second, played in real time (default: the motion's; GIF 25)",
    )
    sp.add_argument(
        "--effectors", metavar="FILE.json", help="video: an effector set solved on every frame"
    )
    sp.add_argument(
        "--size", default="1280x720", metavar="WxH", help="image size (default 1280x720)"
    )
    sp.set_defaults(func=cmd_render)
