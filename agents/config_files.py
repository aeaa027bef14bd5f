"""Where the shipped YAML files of ``configs/`` are, in the source tree or in an installed wheel."""

from __future__ import annotations

import os
from importlib import resources
from pathlib import Path

PACKAGE = "mr_suspension_configs"  # configs/ under this name (pyproject.toml's package-dir)


def config_file(name: str) -> Path:
    """The path of ``configs/<name>`` as installed (editable: the repository's own file)."""
    return Path(os.fspath(resources.files(PACKAGE) / name))
