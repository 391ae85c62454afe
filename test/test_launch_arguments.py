"""The launch files' bag and gain arguments, through the real ``ros2 launch`` (the kit)."""

import json
from pathlib import Path
import subprocess

from p3dx_kinematics.control.polar_control import DEFAULT_K_ALPHA, DEFAULT_K_BETA, \
    DEFAULT_K_RHO
import pytest
from ros_harness import latest_run

LAUNCH_FILES = sorted(p.name for p in (Path(__file__).resolve().parent.parent / 'launch')
                      .glob('*.launch.py'))
pytestmark = pytest.mark.e2e


def launch(ros2_env, *arguments, timeout_s=120.0):
    return subprocess.run(['ros2', 'launch', 'p3dx_kinematics', *arguments], env=ros2_env,
                          capture_output=True, text=True, timeout=timeout_s)


def shown_arguments(ros2_env, launch_file):
    """Return ``{name: default}`` as ``ros2 launch --show-args`` lists them."""
    text = launch(ros2_env, launch_file, '--show-args', timeout_s=60.0).stdout
    arguments, name = {}, None
    for line in text.splitlines():
        stripped = line.strip()
        if stripped.startswith("'") and stripped.endswith("':"):
            name = stripped[1:-2]
        elif stripped.startswith('(default: ') and name is not None:
            arguments[name] = stripped[len("(default: '"):-2]
    return arguments


@pytest.mark.parametrize('launch_file', LAUNCH_FILES)
def test_every_launch_file_takes_bag_true_by_default(ros2_env, launch_file):
    assert shown_arguments(ros2_env, launch_file)['bag'] == 'true'


def test_go_to_pose_launch_takes_the_gains_with_the_node_defaults(ros2_env):
    arguments = shown_arguments(ros2_env, 'go_to_pose.launch.py')
    assert {name: float(arguments[name]) for name in ('k_rho', 'k_alpha', 'k_beta')} == {
        'k_rho': DEFAULT_K_RHO, 'k_alpha': DEFAULT_K_ALPHA, 'k_beta': DEFAULT_K_BETA}


def test_gains_and_bag_false_reach_the_nodes(ros2_env, tmp_path):
    done = launch(ros2_env, 'go_to_pose.launch.py', 'k_rho:=3', 'k_alpha:=8', 'k_beta:=-1.5',
                  'x:=-1.5', 'y:=0', 'theta:=pi', 'bag:=false', 'real_time_factor:=0',
                  'show:=false', f'results_dir:={tmp_path}')
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    folder = latest_run(tmp_path, 'go_to_pose')
    metrics = json.loads((folder / 'go_to_pose_metrics.json').read_text())
    assert (metrics['k_rho'], metrics['k_alpha'], metrics['k_beta']) == (3.0, 8.0, -1.5)
    assert not (folder / 'bag').exists()


def test_unstable_gains_end_the_launch_with_the_stability_message(ros2_env, tmp_path):
    done = launch(ros2_env, 'go_to_pose.launch.py', 'k_rho:=30', 'real_time_factor:=0',
                  'show:=false', f'results_dir:={tmp_path / "results"}', timeout_s=60.0)
    assert done.returncode == 1
    assert 'go_to_pose gains are not locally stable: k_alpha - k_rho > 0 is required' \
        in done.stdout + done.stderr
