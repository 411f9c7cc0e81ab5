"""Files the tools of the field open: OpenSim (.osim, .mot, .sto), C3D and gait-lab CSV, both ways.

Nothing here is imported by ``amputee_gait`` or its CLI until a command needs it,
and the heavy readers (``opensim``, ``ezc3d``) only inside the functions that use
them (:mod:`.optional_packages`).
"""
