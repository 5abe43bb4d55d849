"""Test configuration: headless rendering and plotting, and the shared seed data."""

import os

# Headless settings must be in place before mujoco or matplotlib is imported.
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("MPLBACKEND", "Agg")

from pathlib import Path

import pytest

SEED_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "seed-data"


@pytest.fixture(scope="session")
def seed_data() -> Path:
    """Path of the recorded 2017 demonstrations; skips the test when they are absent."""
    if not SEED_DATA.is_dir():
        pytest.skip(f"seed data not found at {SEED_DATA}")
    return SEED_DATA
