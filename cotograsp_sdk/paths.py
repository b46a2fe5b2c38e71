"""Where the SDK keeps user data: the local store of onboarded hands and caches.

COTO_HOME (environment variable) overrides the default ~/.cotograsp.
"""

import os
from pathlib import Path

HOME_ENV_VAR = "COTO_HOME"


def coto_home() -> Path:
    return Path(os.environ.get(HOME_ENV_VAR) or Path.home() / ".cotograsp")


def local_hands_dir() -> Path:
    """One sub-folder per YAML-onboarded hand (`coto embodiment add`)."""
    return coto_home() / "hands"


def cache_dir() -> Path:
    """Derived data (workspaces, object preprocessing, sub-workspace draws), safe to delete."""
    return coto_home() / "cache"
