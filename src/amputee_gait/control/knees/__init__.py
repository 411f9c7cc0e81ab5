"""Prosthetic knee mechanisms as plug-ins: one module each, listed by :mod:`.registry`.

:mod:`.mechanism` says what a mechanism declares; :mod:`.geometry` holds the
attachment points read from the URDF and the lengths they give.
"""
