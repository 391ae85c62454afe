"""The Makefile's test targets: an optional kit that fails is one line, never an abort."""

from pathlib import Path
import subprocess

REPOSITORY = Path(__file__).resolve().parents[1]


def make(*arguments, venv):
    """Run ``make ARGUMENTS`` in the repository with ``venv`` counted as up to date."""
    stamp = venv / '.installed'
    return subprocess.run(['make', '--no-print-directory', *arguments, f'VENV={venv}',
                           '-o', str(stamp)], cwd=REPOSITORY, capture_output=True,
                          text=True, timeout=120)


def fake_kit(folder, interfaces_exit):
    """Write a kit whose install.sh works and whose install-interfaces.sh exits so."""
    folder.mkdir()
    (folder / 'install.sh').write_text('echo installed >> "$1/install.runs"\n')
    (folder / 'install-interfaces.sh').write_text(
        'echo "building tf2_msgs" >&2\n'
        'echo "install-interfaces.sh: no C++ compiler (apt-get install build-essential)" >&2\n'
        f'exit {interfaces_exit}\n')
    return folder


def test_a_kit_whose_compiler_step_fails_leaves_one_line_and_the_suite_runs(tmp_path):
    venv = tmp_path / 'venv'
    venv.mkdir()
    kit = fake_kit(tmp_path / 'kit', interfaces_exit=2)
    done = make('test', f'ROS2_CLI_KIT={kit}', 'SUITE=echo the suite runs', venv=venv)
    assert done.returncode == 0, done.stdout + done.stderr
    said = [line for line in done.stdout.splitlines() if line.startswith('make test:')]
    assert len(said) == 1, done.stdout
    assert 'no C++ compiler' in said[0] and 'the /tf tests will be skipped' in said[0]
    assert done.stdout.splitlines()[-1] == 'the suite runs'
    # install.sh ran again after the failed build: its stand-in of composition_interfaces,
    # which install-interfaces.sh removes first and launch_ros imports, is back.
    assert (venv / 'install.runs').read_text().splitlines() == ['installed', 'installed']
    assert (venv / '.ros2-cli-kit').exists() and not (venv / '.ros2-interfaces').exists()


def test_when_install_sh_fails_again_after_the_interfaces_two_lines_say_so(tmp_path):
    venv = tmp_path / 'venv'
    venv.mkdir()
    kit = fake_kit(tmp_path / 'kit', interfaces_exit=1)
    (kit / 'install.sh').write_text(  # works once, then fails (a read-only stand-in, say)
        'if [ -f "$1/install.runs" ]; then echo "rm: Permission denied" >&2; exit 1; fi\n'
        'echo installed >> "$1/install.runs"\n')
    done = make('test', f'ROS2_CLI_KIT={kit}', 'SUITE=echo the suite runs', venv=venv)
    assert done.returncode == 0, done.stdout + done.stderr
    said = [line for line in done.stdout.splitlines() if line.startswith('make test:')]
    assert len(said) == 2 and 'failed too' in said[1], done.stdout
    assert not (venv / '.ros2-cli-kit').exists()  # the next make test tries again
    assert done.stdout.splitlines()[-1] == 'the suite runs'


def test_a_kit_that_installs_is_marked_and_not_installed_again(tmp_path):
    venv = tmp_path / 'venv'
    venv.mkdir()
    (venv / 'bin').mkdir()
    kit = fake_kit(tmp_path / 'kit', interfaces_exit=0)
    for _ in range(2):
        done = make('test-kit', f'ROS2_CLI_KIT={kit}', venv=venv)
        assert done.returncode == 0 and 'make test:' not in done.stdout, done.stdout
        (venv / 'bin' / 'ros2').touch(mode=0o755)  # what the real install.sh leaves
    assert (venv / 'install.runs').read_text().splitlines() == ['installed']
    assert (venv / '.ros2-interfaces').exists()


def test_a_kit_that_copies_read_only_files_leaves_the_venv_writable(tmp_path):
    """The kit's folder is read-only where CI reads it; its copies must not stay so."""
    venv = tmp_path / 'venv'
    venv.mkdir()
    (venv / 'bin').mkdir()
    kit = fake_kit(tmp_path / 'kit', interfaces_exit=0)
    (kit / 'install.sh').write_text(  # a stand-in package copied with its read-only modes
        'mkdir -p "$1/stand_in" && echo x > "$1/stand_in/srv.py"\n'
        'chmod 0444 "$1/stand_in/srv.py" && chmod 0555 "$1/stand_in"\n')
    done = make('test-kit', f'ROS2_CLI_KIT={kit}', venv=venv)
    assert done.returncode == 0 and 'make test:' not in done.stdout, done.stdout
    for path in (venv / 'stand_in', venv / 'stand_in' / 'srv.py'):
        assert path.stat().st_mode & 0o200, path  # the next install step and rm -rf work


def test_without_a_kit_make_test_says_so_and_runs_the_suite(tmp_path):
    venv = tmp_path / 'venv'
    venv.mkdir()
    done = make('test', f'ROS2_CLI_KIT={tmp_path / "none"}', 'SUITE=echo the suite runs',
                venv=venv)
    assert done.returncode == 0, done.stdout + done.stderr
    said = [line for line in done.stdout.splitlines() if line.startswith('make test:')]
    assert len(said) == 2 and done.stdout.splitlines()[-1] == 'the suite runs'


def test_make_test_load_runs_the_suite_beside_busy_loops_and_stops_them(tmp_path):
    venv = tmp_path / 'venv'
    venv.mkdir()
    pids = tmp_path / 'loops'
    # The "suite" records the busy loops it runs beside (children of the script, its parent).
    suite = f"bash -c 'pgrep -P $$PPID -x yes > {pids}; exit 3'"
    done = make('test-load', f'ROS2_CLI_KIT={tmp_path / "none"}', f'SUITE={suite}',
                venv=venv)
    assert done.returncode != 0 and 'Error 3' in done.stderr, done.stdout + done.stderr
    loops = pids.read_text().split()
    assert len(loops) == 2
    # Killed and reaped by the time make returns.
    assert not [pid for pid in loops if Path(f'/proc/{pid}').exists()]
