"""Parameter identification of paper_rig: find the values the paper's Table 1 would have given.

The paper gives b3 and Kc; everything else (masses, shaft stiffness, damping, the bearing's
R, L/D, C and µ, the stator clearance δ, friction, unbalance phase) is searched within the
physical bounds of `config/identify_paper_rig.yaml`, by seeded differential evolution
(scipy.optimize) on the sweep machinery, coarse to fine, scoring each candidate against the
paper's statements S1–S12 (`target`).

Modules, one concern each:

- `space`: the identification config (validated), the parameter vector and the rig it makes;
- `target`: the statements a candidate is scored against, and each one's share of the objective;
- `evaluate`: one candidate: its sweeps (the paper's b3/Kc cases), its score (a task for an executor);
- `state`: the resumable store of evaluated candidates in the output directory (atomic writes);
- `search`: the stages of differential evolution, candidates evaluated in batches on the executor;
- `report`: the objective breakdown, the rows' verdicts, the identified rig as YAML;
- `cli`: `python -m rotor_rig_sim.tools.identify` (`make identify`).
"""
