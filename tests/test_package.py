"""Packaging invariants: both packages import, carry a version and their type marker."""

from importlib import resources

import icub_collab_env
import predictor


def test_versions_match():
    assert icub_collab_env.__version__ == predictor.__version__


def test_py_typed_shipped():
    for pkg in ("icub_collab_env", "predictor"):
        assert resources.files(pkg).joinpath("py.typed").is_file()
