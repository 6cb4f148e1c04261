"""Ways to run a component: in-process (the Python classes themselves) or as FMUs through fmpy."""
