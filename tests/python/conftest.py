# The Python tests (run by CTest as `/usr/bin/python3 -m pytest tests/python -q` with
# PYTHONPATH=build/python): the module in test_module.py, sweeps in test_sweep*.py.
import os
import sys

import pytest

TINY = {"cloth.grid": [6, 6], "simulation.substeps": 20}  # a hanging sheet of 36 particles


@pytest.fixture
def tiny():
    return dict(TINY)


def pytest_report_header(config):
    import drape
    return f"drape from {os.path.dirname(drape.__file__)}, python {sys.executable}"
