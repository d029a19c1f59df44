"""`python -m rotor_rig_sim.tools.paper`: see the package docstring."""

from rotor_rig_sim.tools.paper.cli import main

raise SystemExit(main())
