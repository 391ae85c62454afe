"""teleop.launch.py under the real launch, by its launch_testing test (test/launch_tests/)."""

from pathlib import Path
import subprocess

import pytest

LAUNCH_TEST = Path(__file__).resolve().parent / 'launch_tests' / 'teleop_launch_check.py'
pytestmark = pytest.mark.e2e


def test_teleop_launch_without_teleop_drives_and_ends_cleanly_on_sigint(ros2_env, tmp_path):
    results = tmp_path / 'results'
    done = subprocess.run(['launch_test', str(LAUNCH_TEST)], capture_output=True, text=True,
                          env=dict(ros2_env, P3DX_TEST_RESULTS_DIR=str(results)), timeout=180)
    assert done.returncode == 0, done.stdout + done.stderr
    # launch_testing reports its active and post-shutdown tests; all three ran.
    assert 'Ran 1 test' in done.stderr and 'Ran 2 tests' in done.stderr, done.stderr
    assert (results / 'teleop' / 'latest' / 'teleop_metrics.json').is_file()
