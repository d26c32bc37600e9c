"""evolve's tests: make this folder importable (the fake env, the helpers) and register the fake
env before any test runs."""

import sys
from pathlib import Path

HERE = str(Path(__file__).resolve().parent)
if HERE not in sys.path:
    sys.path.insert(0, HERE)

import evolve_fake_env  # noqa: E402, F401  (registers FakeHunter-v0)
