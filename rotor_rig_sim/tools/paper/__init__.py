"""`make paper`: reproduce the paper's figures and statements, write docs/paper-reproduction.md.

    python -m rotor_rig_sim.tools.paper [--quick] [--docs DIR] [--work DIR]

Runs every sweep the report needs (paper_rig speed sweeps for b3 = 0.1/0.2/0.3 mm and
Kc = 7e6/9e6/1.1e7 N/m; the test rig before/after tightening the rub bar), computes the
numbers the report quotes (regime bands, whirl and whip onset and frequency, rub
harmonics), draws the figures into DIR/figures and writes DIR/paper-reproduction.md from
the template `template.md`, so that text and numbers come from the same run. Each verdict
(agree / partly / disagree) follows a rule written next to its statement.

Sweeps keep their finished chunks in the work directory (default out/paper), so an
interrupted run resumes where it stopped. `--quick` is a coarse smoke run (minutes) into
out/paper-quick; its numbers are not the report's.

Modules: `settings` (what is swept, the cases), `runner` (runs the sweeps), `summary` (the
numbers of one sweep), `rows` (the paper's statements, each with its rule and verdict),
`figures`, `render` (tables and the report from `template.md`), `cli` (`main`).
"""
