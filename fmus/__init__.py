"""FMU wrapper sources: thin pythonfmu slaves around the component models.

A wrapper copies inputs in, calls the model, copies outputs out. Its variables are
registered from the role's interface declaration. `build_fmus.py` packages each wrapper,
with every line of our code it runs under a package name private to that FMU and build;
the in-process backend instantiates these same classes without the FMI binary.
"""
