"""
The default runs give the pinned trajectory CSVs, byte for byte, in both layouts.

The default runs are ``p3dx_demo profile go_to_pose real_time_factor:=0 show:=false
bag:=false results_dir:=DIR`` (one process) and the same two scenarios through ``ros2 launch
p3dx_kinematics <scenario>.launch.py`` (a process per node; skipped, saying why, where the
real ``ros2`` is not installed). Lockstep makes each run's samples independent of the
machine's load and of the layout, so each scenario's ``<scenario>_trajectory.csv`` must be
the same file under both, and the one pinned here: a refactoring that changes a single
digit of it has changed behaviour.

When a change is meant to alter the numbers (the physics, a controller, a default, the
CSV's columns or format), replace the sha256 in ``PINNED`` in the same commit, with the
reason in the commit message, after checking the new run by eye (its figures and metrics)
and its effect on the figures docs/ quotes (``make docs``, test_doc_numbers).
"""

import hashlib
from pathlib import Path
import subprocess
import sys

import pytest
from ros_harness import latest_run

BIN = Path(sys.executable).parent
PINNED = {
    'profile': 'ac6ec13303d40a29703538b132bebc6f6ccbacccc55d7a48f8729986e8d2c4c6',
    'go_to_pose': 'f9764d8c9e23e40de23c7a363d6b4a2d588fe73c8f78ef9bfd53988644a15a47',
}
"""sha256 of each scenario's trajectory CSV from its default run."""
DEFAULT_RUN = ('real_time_factor:=0', 'show:=false', 'bag:=false')
RUN_TIMEOUT_S = 300.0  # a safety net against a hang: both runs take seconds
pytestmark = pytest.mark.e2e


def trajectory_sha256(results_dir, scenario):
    """Return the sha256 (hex) of the newest ``scenario`` run's trajectory CSV."""
    csv = latest_run(results_dir, scenario) / f'{scenario}_trajectory.csv'
    return hashlib.sha256(csv.read_bytes()).hexdigest()


def run_to_its_end(command, env=None):
    """Run ``command``; assert it exited 0 (its output in the message otherwise)."""
    done = subprocess.run(command, env=env, capture_output=True, text=True,
                          timeout=RUN_TIMEOUT_S)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]


def test_p3dx_demo_default_runs_write_the_pinned_csvs(tmp_path):
    run_to_its_end([str(BIN / 'p3dx_demo'), *PINNED, *DEFAULT_RUN, f'results_dir:={tmp_path}'])
    assert {scenario: trajectory_sha256(tmp_path, scenario) for scenario in PINNED} == PINNED


@pytest.mark.parametrize('scenario', sorted(PINNED))
def test_ros2_launch_default_run_writes_the_pinned_csv(ros2_env, tmp_path, scenario):
    run_to_its_end(['ros2', 'launch', 'p3dx_kinematics', f'{scenario}.launch.py',
                    *DEFAULT_RUN, f'results_dir:={tmp_path}'], env=ros2_env)
    assert trajectory_sha256(tmp_path, scenario) == PINNED[scenario]
