# The Python tests (CTest's Python.module and Python.sweep run `/usr/bin/python3 -m pytest` on
# them with PYTHONPATH=build/python): the module in test_module.py, sweeps in test_sweep*.py.
import os
import sys


def pytest_report_header(config):
    import drape
    return f"drape from {os.path.dirname(drape.__file__)}, python {sys.executable}"
