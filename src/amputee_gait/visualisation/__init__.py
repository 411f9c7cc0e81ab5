"""Replays and figures of simulated walks.

Only :mod:`.commands` and :mod:`.replay_options` are light; the other modules
import Meshcat or matplotlib, and are imported by the command handlers that need
them, so importing the package (or the CLI that registers its commands) stays cheap.

* :mod:`.run_data` -- a run folder read back with its model (:func:`~.run_data.load_run`);
* :mod:`.kinematics` -- segment poses, body dimensions, centres of pressure (Pinocchio);
* :mod:`.human_meshes` -- example-robot-data's human meshes fitted to our segments;
* :mod:`.scene` -- per-run colour maps keyed by link name, and segment geometry;
* :mod:`.replay_options`, :mod:`.replay_scene` -- a replay as Meshcat commands;
* :mod:`.replay_html` -- the replay as one self-contained, offline HTML file;
* :mod:`.live_viewer`, :mod:`.loopback_server` -- the live Meshcat viewer, on 127.0.0.1 only;
* :mod:`.gait_cycles` -- stride-normalised mean and SD curves;
* :mod:`.figures` -- joint angles, stick figure, GRF, convergence, prosthetic comparison;
* :mod:`.commands` -- the ``replay`` and ``plot`` subcommands.
"""
