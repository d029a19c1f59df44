"""Where the repository and its shipped files are, for every test."""

from __future__ import annotations

from pathlib import Path

#: The repository root (the folder holding package.xml).
REPO_ROOT = Path(__file__).resolve().parents[2]
#: The shipped configuration files (rig configs, diagnostics.yaml, scenarios/).
CONFIG_DIR = REPO_ROOT / "config"
#: The monitor's shipped parameter file, as `ros2 run ... --params-file` would read it.
DIAGNOSTICS_PARAMS = CONFIG_DIR / "diagnostics.yaml"
