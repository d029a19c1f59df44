"""The resumable record of an identification: every evaluated candidate, in `state.json`.

Differential evolution is seeded, so a rerun proposes the same candidates in the same order;
those already in the state file are answered from it instead of being simulated again, so an
interrupted identification resumes where it stopped. The file is rewritten atomically after
every batch (a temporary file renamed over it): no half-written state survives a kill.
A state file of another identification (other bounds, stages or target) is not reused.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict
from pathlib import Path

import numpy as np

from rotor_rig_sim.analysis.result import atomic_write
from rotor_rig_sim.tools.identify.space import IdentifyConfig, Stage
from rotor_rig_sim.tools.identify.target import Target

STATE_FILE = "state.json"


class StateError(RuntimeError):
    """The output directory holds the state of a different identification."""


def fingerprint(config: IdentifyConfig, target: Target) -> str:
    """Hash of what decides the candidates' numbers; not the generations asked (a seeded DE run
    with more generations proposes the same first ones, so a longer budget resumes a shorter)."""
    spec = {"rig": config.rig_yaml, "parameters": [asdict(p) for p in config.parameters],
            "stages": [{**asdict(s), "maxiter": None} for s in config.stages], "seed": config.seed,
            "target": [repr(s) for s in target.statements]}
    return hashlib.sha256(json.dumps(spec, sort_keys=True, default=str).encode()).hexdigest()


def candidate_key(stage: Stage, vector: np.ndarray) -> str:
    return stage.name + "|" + ",".join(repr(float(v)) for v in vector)


class State:
    def __init__(self, directory: Path, fingerprint_: str, overwrite: bool = False):
        self.path = Path(directory) / STATE_FILE
        self.fingerprint = fingerprint_
        self.candidates: dict[str, dict] = {}
        self.stages: dict[str, dict] = {}
        if self.path.is_file():
            try:
                data = json.loads(self.path.read_text())
            except (OSError, ValueError):
                data = {}      # a damaged state: start again
            if data and data.get("fingerprint") != fingerprint_:
                if not overwrite:
                    raise StateError(f"{self.path} belongs to another identification (other bounds, stages "
                                     "or target); choose another --out, or --overwrite")
                data = {}
            self.candidates = data.get("candidates", {})
            self.stages = data.get("stages", {})
        self.reused = len(self.candidates)

    def get(self, key: str) -> dict | None:
        return self.candidates.get(key)

    def put(self, key: str, vector: np.ndarray, result: dict) -> None:
        self.candidates[key] = {**result, "vector": [float(v) for v in vector]}

    def save(self) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        data = {"fingerprint": self.fingerprint, "stages": self.stages, "candidates": self.candidates}
        atomic_write(self.path, lambda f: f.write(json.dumps(data, default=_plain) + "\n"), text=True)

    def best(self, stage_name: str) -> tuple[str, dict] | None:
        found = [(k, v) for k, v in self.candidates.items() if k.startswith(stage_name + "|")]
        return min(found, key=lambda kv: kv[1]["objective"]) if found else None


def _plain(value):
    if isinstance(value, (np.integer, np.floating)):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"not JSON: {type(value).__name__}")
