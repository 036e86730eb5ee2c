"""``twm view BAG|RUN|FILE.rrd`` and ``twm view --live``: look at a run in Rerun, recorded or live."""

import argparse
import os
import pathlib
import subprocess
import sys
import time

VIEW_HELP = """\
Offline: convert a bag (or the bag of a run directory runs/<name>/) to a Rerun recording with the twm
blueprint and open it in the Rerun viewer. Live (--live): subscribe to the running graph's twm topics and
stream them to a viewer (spawned, or --connect to one already running) and/or --save them to an .rrd file.

Timelines are integer nanoseconds: `time` (since the first header stamp) and `stamp` (the header stamps).
The 3-D view shows the stator and rotor waves from the modal states, displacement exaggerated and the
ultrasonic phase slowed down (it advances a fixed step per frame)."""


def register(subparsers):
    parser = subparsers.add_parser(
        "view",
        help="open a bag/run in Rerun (converting it to .rrd), or view a running graph live (--live)",
        description=VIEW_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("path", nargs="?", help="bag directory, run directory (runs/<name>/) or .rrd file")
    parser.add_argument("-o", "--output", help="where to write the .rrd (default: run.rrd in a run directory, "
                                                  "else runs/<bag name>.rrd)")
    parser.add_argument("--force", action="store_true", help="convert again even if the .rrd is up to date")
    parser.add_argument("--no-viewer", action="store_true", help="only convert (or only --save, live)")
    parser.add_argument("--screenshot", metavar="PNG", help="save a screenshot of the recording (headless viewer)")
    parser.add_argument("--at", type=float, metavar="SEC", help="with --screenshot: time cursor position [s]")
    parser.add_argument("--live", action="store_true", help="view the running graph live")
    parser.add_argument("--connect", metavar="URL", help="live: stream to this viewer (rerun+http://HOST:PORT/proxy)")
    parser.add_argument("--save", metavar="RRD", help="live: also write everything to this .rrd file")
    parser.add_argument("--duration", type=float, default=0.0, help="live: stop after this many seconds (0: Ctrl-C)")
    parser.add_argument("--preset", default="usr60", help="motor preset for the 3-D geometry (default usr60)")
    parser.add_argument("--exaggeration", type=float, default=2000.0, help="3-D displacement scale (default 2000)")
    parser.set_defaults(func=run)
    return parser


def _has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")) or sys.platform == "darwin"


def resolve(path: pathlib.Path, output):
    """(bag directory or None, .rrd path) for what the user named."""
    if path.suffix == ".rrd":
        return None, path
    if (path.parent / "run.yaml").is_file() and (path / "metadata.yaml").is_file():  # runs/<name>/bag
        path = path.parent
    if (path / "bag" / "metadata.yaml").is_file() or (path / "run.yaml").is_file():
        return path / "bag", pathlib.Path(output) if output else path / "run.rrd"
    return path, pathlib.Path(output) if output else pathlib.Path("runs") / f"{path.name}.rrd"


def open_viewer(rrd) -> bool:
    """Start the Rerun viewer on ``rrd`` in the background; False (with a hint) when there is no display."""
    from twm_tools.rerun_view import _viewer_executable

    if not _has_display():
        print(f"No display here: open it where there is one with\n  rerun {rrd}")
        return False
    subprocess.Popen([_viewer_executable(), str(rrd)], start_new_session=True, stdout=subprocess.DEVNULL,
                     stderr=subprocess.DEVNULL)
    print(f"Opened the Rerun viewer on {rrd}")
    return True


def run(args):
    if args.live:
        return run_live(args)
    if not args.path:
        sys.stderr.write("twm view: give a bag, run directory or .rrd file, or --live\n")
        return 2
    from twm_tools.bag_reader import BagError
    from twm_tools.rerun_view import convert, screenshot

    path = pathlib.Path(args.path)
    if not path.exists():
        sys.stderr.write(f"twm view: {path} does not exist\n")
        return 2
    bag, rrd = resolve(path, args.output)
    rrd.parent.mkdir(parents=True, exist_ok=True)
    if bag is not None:
        stale = not rrd.exists() or args.force or rrd.stat().st_mtime < max(p.stat().st_mtime for p in bag.iterdir())
        if stale:
            from tqdm import tqdm

            bar = tqdm(total=0, unit="msg", desc="converting", file=sys.stderr, leave=False)

            def progress(done, total):
                bar.total = total
                bar.n = done
                bar.refresh()

            try:
                counts = convert(bag, rrd, progress=progress, exaggeration=args.exaggeration)
            except BagError as exc:
                bar.close()
                sys.stderr.write(f"twm view: {exc}\n")
                return 1
            bar.close()
            print(f"Converted {sum(counts.values())} messages of {bag} to {rrd} ({rrd.stat().st_size / 1e6:.1f} MB)")
        else:
            print(f"{rrd} is up to date with {bag}")
    if args.screenshot:
        screenshot(rrd, args.screenshot, at=args.at)
        print(f"Saved a screenshot to {args.screenshot}")
    if not args.no_viewer:
        open_viewer(rrd)
    return 0


def run_live(args):
    import rerun as rr

    from twm_tools.rerun_view import LiveView, _free_port, blueprint
    from twm_tools.ros_session import ros_session

    rec = rr.RecordingStream("twm", recording_id=f"twm-live-{time.strftime('%Y%m%d-%H%M%S')}")
    sinks = []
    if args.connect:
        sinks.append(rr.GrpcSink(args.connect))
    elif not args.no_viewer:
        if not _has_display():
            sys.stderr.write("twm view --live: no display to spawn a viewer on; use --connect URL or --save FILE.rrd\n")
            return 2
        port = _free_port()
        rec.spawn(port=port, connect=False)
        sinks.append(rr.GrpcSink(f"rerun+http://127.0.0.1:{port}/proxy"))
    if args.save:
        sinks.append(rr.FileSink(args.save))
    if not sinks:
        sys.stderr.write("twm view --live: nothing to send to (use --connect, --save, or a viewer)\n")
        return 2
    rec.set_sinks(*sinks, default_blueprint=blueprint(args.exaggeration))
    with ros_session("twm_view_live") as ros:
        view = LiveView(ros.node, rec, preset=args.preset, exaggeration=args.exaggeration)
        print("Viewing twm topics live (Ctrl-C to stop)", flush=True)
        deadline = time.monotonic() + args.duration if args.duration > 0 else None
        try:
            while not ros.stop.is_set() and (deadline is None or time.monotonic() < deadline):
                ros.executor.spin_once(timeout_sec=0.05)
        finally:
            view.close()
            rec.flush()
            rec.disconnect()
    print(f"Logged {sum(view.counts.values())} messages" + (f" (saved to {args.save})" if args.save else ""))
    return 0
