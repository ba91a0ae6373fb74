"""Where the multibody side keeps files it made by running a CAD-FEM stage (bodies, component results)."""

from __future__ import annotations

import os
from pathlib import Path


def cache_dir(env_var: str, kind: str) -> Path:
    """``$<env_var>`` if set, else ``$XDG_CACHE_HOME/cadfem-mbs/<kind>`` (default ``~/.cache``)."""
    env = os.environ.get(env_var)
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "cadfem-mbs" / kind
