"""The resumable record of an identification: every evaluated candidate, in `state.json`.

Differential evolution is seeded, so a rerun proposes the same candidates in the same order;
those already in the state file are answered from it instead of being simulated again, so an
interrupted identification resumes where it stopped. The file is rewritten atomically after
every batch (a temporary file renamed over it): no half-written state survives a kill.
A state file of another identification (other rig, bounds, seed or target) is not reused;
within one, a stage whose settings changed (or that is gone) loses its candidates, the
others keep theirs, so a stage added after the last one resumes the stages before it.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from rotor_rig_sim.analysis.result import atomic_write
from rotor_rig_sim.tools.identify.space import IdentifyConfig, Stage
from rotor_rig_sim.tools.identify.target import Target

STATE_FILE = "state.json"


class StateError(RuntimeError):
    """The output directory holds the state of a different identification."""


@dataclass(frozen=True)
class Fingerprint:
    """Hashes of what decides the candidates' numbers: `base` (the rig, the bounds, the seed,
    the target) and, per stage, its settings without the generations asked (a seeded DE run
    with more generations proposes the same first ones, so a longer budget resumes a shorter).
    A candidate's result depends only on its vector and its stage's settings, so each stage
    is checked on its own."""

    base: str
    stages: dict[str, str]


def _hash(spec: dict) -> str:
    return hashlib.sha256(json.dumps(spec, sort_keys=True, default=str).encode()).hexdigest()


def fingerprint(config: IdentifyConfig, target: Target) -> Fingerprint:
    base = {"rig": config.rig_yaml, "parameters": [asdict(p) for p in config.parameters], "seed": config.seed,
            "target": [repr(s) for s in target.statements]}
    return Fingerprint(_hash(base), {s.name: _hash({**base, "stage": {**asdict(s), "maxiter": None}})
                                     for s in config.stages})


_VERDICTS = "|verdicts"       # the key's suffix of a candidate also judged by the report's rows


def candidate_key(stage: Stage, vector: np.ndarray, verdicts: bool = False) -> str:
    """`stage|v1,v2,…`, with `|verdicts` for a run that also keeps the report's verdicts."""
    return stage.name + "|" + ",".join(repr(float(v)) for v in vector) + (_VERDICTS if verdicts else "")


class State:
    def __init__(self, directory: Path, fingerprint_: Fingerprint, overwrite: bool = False):
        self.path = Path(directory) / STATE_FILE
        self.fingerprint = fingerprint_
        self.candidates: dict[str, dict] = {}
        self.stages: dict[str, dict] = {}
        self.dropped: dict[str, int] = {}      # stage → candidates discarded (its settings changed)
        if self.path.is_file():
            try:
                data = json.loads(self.path.read_text())
            except (OSError, ValueError):
                data = {}      # a damaged state: start again
            if data and data.get("fingerprint") != fingerprint_.base:
                if not overwrite:
                    raise StateError(f"{self.path} belongs to another identification (other rig, bounds, seed "
                                     "or target); choose another --out, or --overwrite")
                data = {}
            kept = {name for name, value in data.get("stage_fingerprints", {}).items()
                    if fingerprint_.stages.get(name) == value}
            for key, value in data.get("candidates", {}).items():
                name = key.partition("|")[0]
                if name in kept:
                    self.candidates[key] = value
                else:
                    self.dropped[name] = self.dropped.get(name, 0) + 1
            self.stages = {name: value for name, value in data.get("stages", {}).items() if name in kept}
        self.reused = len(self.candidates)

    def get(self, key: str) -> dict | None:
        return self.candidates.get(key)

    def put(self, key: str, vector: np.ndarray, result: dict) -> None:
        self.candidates[key] = {**result, "vector": [float(v) for v in vector]}

    def save(self) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        data = {"fingerprint": self.fingerprint.base, "stage_fingerprints": self.fingerprint.stages,
                "stages": self.stages, "candidates": self.candidates}
        atomic_write(self.path, lambda f: f.write(json.dumps(data, default=_plain) + "\n"), text=True)

    def ranked(self, stage_name: str) -> list[tuple[str, dict]]:
        """The candidates the stage evaluated (not the reruns kept with verdicts), best first."""
        found = [(k, v) for k, v in self.candidates.items()
                 if k.startswith(stage_name + "|") and not k.endswith(_VERDICTS)]
        return sorted(found, key=lambda kv: kv[1]["objective"])

    def best(self, stage_name: str) -> tuple[str, dict] | None:
        ranked = self.ranked(stage_name)
        return ranked[0] if ranked else None


def _plain(value):
    if isinstance(value, (np.integer, np.floating)):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"not JSON: {type(value).__name__}")
