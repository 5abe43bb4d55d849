"""Gymnasium environments of the iCub arm guided by a human who lets go mid-reach.

Importing this package registers the environment ids in the ``icub_collab_env/`` namespace.
"""

__version__ = "0.1.0"
