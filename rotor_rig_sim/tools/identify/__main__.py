import sys

from rotor_rig_sim.tools.identify.cli import main

sys.exit(main())
