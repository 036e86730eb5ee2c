"""``twm maps``: build (or check) the cached operating-point maps the model node runs on.

The model node builds a map on first use, which takes minutes; ``twm maps build`` does it ahead of time
(``make test`` and ``make demo`` call it). Maps live in the one cache every user of them reads
(:mod:`twm_model.physics.realtime.map_cache`: ``$TWM_MAP_CACHE``, default ``~/.cache/twm-emu/maps``), keyed
by the preset's content, so a changed preset gets a new map.
"""

import time

from twm_model.physics.realtime import opmap
from twm_model.physics.realtime.map_cache import cache_dir
from twm_model.physics.structure.presets import PresetError, load_preset


def register(subparsers):
    parser = subparsers.add_parser("maps", help="build or list the cached operating-point maps",
                                   description=__doc__)
    sub = parser.add_subparsers(dest="action", metavar="ACTION", required=True)
    build = sub.add_parser("build", help="build the maps of presets/rotors that are not cached yet")
    build.add_argument("targets", nargs="+", metavar="PRESET[:ROTOR]",
                       help="e.g. usr60 (its selected rotor) or usr60:0.115")
    build.add_argument("--workers", type=int, help="processes (default: the CPU count)")
    build.set_defaults(func=_build)
    listing = sub.add_parser("list", help="list the cache directory")
    listing.set_defaults(func=_list)
    return parser


def _build(args):
    for target in args.targets:
        name, _, rotor = target.partition(":")
        try:
            key = load_preset(name, rotor or None).rotor.key
        except PresetError as exc:
            print(f"twm maps: {exc}")
            return 2
        start = time.monotonic()

        def progress(done, total, _start=start, _name=f"{name}:{key}"):
            print(f"  {_name}: slice {done}/{total} ({time.monotonic() - _start:.0f} s)", flush=True)

        print(f"map {name}:{key} (cache {cache_dir()})", flush=True)
        opmap.load_or_build(name, key, progress=progress, workers=args.workers)
        print(f"map {name}:{key} ready in {time.monotonic() - start:.1f} s", flush=True)
    return 0


def _list(args):
    root = cache_dir()
    files = sorted(root.glob("*.npz")) if root.is_dir() else []
    print(f"{root}: {len(files)} table(s)")
    for path in files:
        print(f"  {path.name}  {path.stat().st_size / 1e6:.1f} MB")
    return 0
