"""Shared fixtures: the fibertwin binary of the same build, and a scratch directory."""
import os
import subprocess

import pytest


@pytest.fixture(scope="session")
def binary():
    path = os.environ.get("FIBERTWIN_BINARY", "")
    if not os.path.exists(path):
        pytest.fail("FIBERTWIN_BINARY must name the fibertwin binary of this build")
    return path


@pytest.fixture
def run_cli(binary):
    def run(*args, check=True):
        result = subprocess.run([binary, *args], capture_output=True, text=True)
        if check and result.returncode != 0:
            raise AssertionError(f"fibertwin {' '.join(args)}: {result.returncode}\n"
                                 f"{result.stdout}{result.stderr}")
        return result
    return run
