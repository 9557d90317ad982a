# Shared fixtures of the Python module's tests: the built module (on PYTHONPATH from ctest), the
# real pdsgen executable (PDSGEN_EXECUTABLE) and a scratch directory.
import os
import subprocess

import pytest


def pytest_configure(config):
    config.addinivalue_line("markers", "engine: samples with a density or radius map")


@pytest.fixture(scope="session")
def pdsgen_exe():
    path = os.environ.get("PDSGEN_EXECUTABLE")
    if not path:
        pytest.fail("PDSGEN_EXECUTABLE is not set (run these tests through ctest)")
    return path


@pytest.fixture
def run_cli(pdsgen_exe, tmp_path):
    """Runs pdsgen with `args` in tmp_path; returns the completed process (checked)."""

    def run(*args):
        result = subprocess.run([pdsgen_exe, *map(str, args)], cwd=tmp_path, capture_output=True,
                                text=True)
        assert result.returncode == 0, result.stderr
        return result

    return run
