"""Files the tools of the field open: OpenSim (.osim, .mot, .sto), C3D and gait-lab CSV, both ways.

The CLI imports only :mod:`.commands` (and through it :mod:`.export`'s format
names); the exporters load when a command runs, and the optional ``ezc3d`` only
inside the functions that need it (:mod:`.optional_packages`).
"""
