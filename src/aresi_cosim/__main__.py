import sys

from aresi_cosim.orchestrator.cli import main

sys.exit(main())
