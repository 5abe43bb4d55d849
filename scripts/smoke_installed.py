"""Smallest real use of the installed packages, run from outside the checkout by `make wheel-check`.

It fails if the installed wheel lacks a module or a data file that the code needs at run time.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import icub_collab_env
import predictor

print("icub_collab_env", icub_collab_env.__version__, "predictor", predictor.__version__)
