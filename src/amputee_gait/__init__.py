"""amputee-gait: sagittal-plane simulation of normal and transfemoral amputee gait.

Importing the package is cheap: Meshcat and matplotlib are imported only by the
visualisation commands that need them.
"""

__version__ = "0.1.0"
