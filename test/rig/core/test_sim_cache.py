"""A simulation served from numba's on-disk cache repeats, bit for bit, the run that compiled
and cached it (integrator.py, "Reference counting": numba keys a cached function by its
signature only, so a function compiled under two sets of flags would make them differ)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]
RUN = """
import hashlib, math
from dataclasses import replace
import numpy as np
from rotor_rig_sim.core.config import load_config
from rotor_rig_sim.core.simulator import LiveParameters, RigSimulator
config = load_config("paper_rig.yaml")
sim = RigSimulator(config, replace(LiveParameters.from_config(config, speed_rpm=1400 * 30 / math.pi),
                                   probe_noise_um=0.0))
blocks = [sim.advance(200)[0].displacement_um for _ in range(30)]   # DP5, probes, then RODAS4
print(hashlib.sha256(np.hstack(blocks).tobytes()).hexdigest(), sim._method)
"""


@pytest.mark.slow
def test_a_run_from_the_cache_is_the_run_that_filled_it(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path), PYTHONPATH=str(REPO))
    runs = [subprocess.run([sys.executable, "-c", RUN], env=env, cwd=REPO, capture_output=True, text=True,
                           timeout=900, check=True).stdout.split() for _ in range(2)]
    assert any(tmp_path.rglob("*.nbi"))            # the second run had a cache to load
    assert runs[0][1] == "1"                       # the stiff stepper took over: all three ran
    assert runs[0] == runs[1]
