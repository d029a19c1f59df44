"""`python -m rotor_rig_sim.tools.demo` (what `make demo` runs)."""

from rotor_rig_sim.tools.demo.app import main

raise SystemExit(main())
