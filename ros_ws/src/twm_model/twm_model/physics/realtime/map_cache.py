"""Where operating-point maps are cached on disk, and the load-or-make of one cache entry.

One directory for everyone who builds or reads maps — ``make maps``, ``twm maps``, the nodes, the engine and
the test suite — so a map built once is found by all, with no environment variable: ``$TWM_MAP_CACHE`` if
set, else ``$XDG_CACHE_HOME/twm-emu/maps``, else ``~/.cache/twm-emu/maps``. Entries are keyed by content
(:func:`~.opmap.load_or_build`), so a cached map is never stale.
"""

import json
import os
from pathlib import Path

import numpy as np


def cache_dir():
    """Directory of cached maps (module docstring)."""
    if os.environ.get("TWM_MAP_CACHE"):
        return Path(os.environ["TWM_MAP_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "twm-emu" / "maps"


def cached(path, make):
    """Load the .npz at ``path`` or make (and save) it; a lock file serialises concurrent builders."""
    import fcntl

    path.parent.mkdir(parents=True, exist_ok=True)
    with open(str(path) + ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if path.exists():
            try:
                with np.load(path, allow_pickle=False) as data:
                    return {k: (json.loads(str(data[k])) if k == "constants" else data[k]) for k in data.files}
            except (OSError, ValueError, KeyError):
                path.unlink(missing_ok=True)  # corrupt cache entry: rebuild it
        made = make()
        arrays = {k: v for k, v in made.items() if v is not None and k != "constants"}
        if "constants" in made:
            arrays["constants"] = json.dumps(made["constants"])
        tmp = Path(str(path) + ".tmp.npz")
        np.savez_compressed(tmp, **arrays)
        os.replace(tmp, path)
        return made
