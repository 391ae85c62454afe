"""
The README keeps its promises: short, links that lead somewhere, and every command in it run.

Every command of the README's ``bash`` blocks, and every ``.venv/bin/...`` or ``make``
command quoted in its text, belongs to one of the kinds below, and each kind is run here as
a user types it. The runs only add what keeps a test headless, fast and inside its own folder
(``show:=false``, ``real_time_factor:=0``, ``results_dir:=``); ``make test`` is what
CI runs (``.ci/run``), ``make demo`` runs here into a folder of the test's own,
``make docs`` renders the README's pictures (it runs ``make report``, which a test here
runs), and the ``export`` lines are the environment every test already has (conftest:
LOCALHOST, a private ROS_DOMAIN_ID).
"""

import json
import os
from pathlib import Path
import pty
import re
import select
import shlex
import signal
import subprocess
import sys
import time

from optional_imports import imageio_ffmpeg, pypdf
import pytest
from ros_harness import latest_run

REPOSITORY = Path(__file__).resolve().parents[1]
README = REPOSITORY / 'README.md'
BIN = Path(sys.executable).parent
README_LINE_LIMIT = 300
CI_SCRIPT = REPOSITORY / '.ci' / 'run'
RUN_TIMEOUT_S = 180.0


def readme_commands():
    """Return the README's commands: bash-block lines and quoted ``.venv/bin/`` commands."""
    text = README.read_text()
    commands = []
    for block in re.findall(r'```bash\n(.*?)```', text, flags=re.S):
        for line in block.splitlines():
            command = _without_comment(line).strip()
            if command and not command.startswith('#'):
                commands.append(command)
    prose = re.sub(r'```.*?```', '', text, flags=re.S)
    commands += [span for span in re.findall(r'`([^`\n]+)`', prose)
                 if span.startswith(('.venv/bin/', 'make '))]
    return list(dict.fromkeys(commands))  # each once, in the order of the README


def _without_comment(line):
    """Return a shell line without its trailing ``# comment`` (a ``#`` inside quotes stays)."""
    quote = None
    for index, character in enumerate(line):
        if quote:
            quote = None if character == quote else quote
        elif character in '\'"':
            quote = character
        elif character == '#' and (index == 0 or line[index - 1].isspace()):
            return line[:index]
    return line


def ci_commands():
    """Return the ``make`` commands that CI's script runs, as its lines spell them."""
    return {line.strip() for line in CI_SCRIPT.read_text().splitlines()
            if line.strip().startswith('make ')}


def kind_of(command):
    """Return how the suite runs ``command``, or None when nothing here runs it."""
    make_command = command.split(' PYTHON=')[0]
    if make_command in ci_commands():
        return 'ci'
    if make_command == 'make demo':
        return 'make_demo'
    if command == 'make docs':
        return 'docs'
    if command == 'make report':
        return 'report'
    if command.startswith('export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST'):
        return 'environment'
    if command.startswith('printf ') or command.startswith('.venv/bin/pose_calculator'):
        return 'shell'
    if command.startswith('.venv/bin/p3dx_demo teleop'):
        return 'teleop'
    if command.startswith('.venv/bin/p3dx_demo'):
        return 'demo'
    if command.startswith('.venv/bin/p3dx_ctl'):
        return 'ctl'
    if command.startswith('ros2 launch p3dx_kinematics'):
        return 'launch'
    return None


def commands_of(kind):
    return [command for command in readme_commands() if kind_of(command) == kind]


def test_the_readme_is_at_most_300_lines():
    assert len(README.read_text().splitlines()) <= README_LINE_LIMIT


def test_every_readme_command_is_run_by_this_file_or_by_ci():
    unrun = [command for command in readme_commands() if kind_of(command) is None]
    assert not unrun, f'README commands that no test runs: {unrun}'
    assert ci_commands() == {'make test'}


def _slug(heading):
    """Return GitHub's anchor for a Markdown heading."""
    return re.sub(r'[^\w\- ]', '', heading.strip().lower()).replace(' ', '-')


def _anchors(path):
    text = re.sub(r'```.*?```', '', path.read_text(), flags=re.S)
    return {_slug(heading) for heading in re.findall(r'^#+ (.+)$', text, flags=re.M)}


@pytest.mark.parametrize('page', [README, *sorted((REPOSITORY / 'docs').glob('*.md'))],
                         ids=lambda path: path.name)
def test_relative_links_lead_to_a_file_and_heading(page):
    text = re.sub(r'```.*?```', '', page.read_text(), flags=re.S)
    broken = []
    for target in re.findall(r'\]\(([^)\s]+)\)', text):
        if re.match(r'[a-z]+:', target):
            continue
        file_part, _, anchor = target.partition('#')
        linked = (page.parent / file_part).resolve() if file_part else page
        if not linked.exists():
            broken.append(target)
        elif anchor and linked.suffix == '.md' and anchor not in _anchors(linked):
            broken.append(target)
    assert not broken, f'{page.name}: links to nothing: {broken}'


def _user_command(command, results):
    """Return ``command`` as argv, run from the venv, headless and fast, into ``results``."""
    argv = shlex.split(command)
    argv[0] = str(BIN / Path(argv[0]).name)
    extra = ['show:=false', f'results_dir:={results}']
    if not any(token.startswith('real_time_factor:=') for token in argv):
        extra.append('real_time_factor:=0')
    if '--ros-args' in argv:
        at = argv.index('--ros-args')
        return argv[:at] + extra + argv[at:]
    return argv + extra


def _home(tmp_path):
    """Return the environment of a user whose home is ``tmp_path`` (the README writes to ~)."""
    return {**os.environ, 'HOME': str(tmp_path)}


def test_the_shell_commands_run(tmp_path):
    for command in commands_of('shell'):
        done = subprocess.run(command.replace('.venv/bin/', f'{BIN}/'), shell=True,
                              cwd=tmp_path, env=_home(tmp_path), capture_output=True,
                              text=True, timeout=60)
        assert done.returncode == 0, (command, done.stderr)
    assert (tmp_path / 'my_profile.txt').exists()  # for the profile command below


@pytest.mark.e2e
def test_the_demo_commands_run_and_write_their_results(tmp_path):
    # The profile command reads the file the README's printf line wrote into ~.
    for command in commands_of('shell'):
        if command.startswith('printf '):
            subprocess.run(command, shell=True, cwd=tmp_path, env=_home(tmp_path), check=True)
    commands = commands_of('demo')
    assert len(commands) >= 4, commands
    for index, command in enumerate(commands):
        results = tmp_path / f'results{index}'
        done = subprocess.run(_user_command(command, results), cwd=tmp_path,
                              env=_home(tmp_path), capture_output=True, text=True,
                              timeout=RUN_TIMEOUT_S)
        assert done.returncode == 0, (command, done.stderr[-2000:])
        scenario = shlex.split(command)[1]
        assert (latest_run(results, scenario) / f'{scenario}_metrics.json').exists(), command


class Terminal:
    """A program running in a pseudo-terminal, as in a user's terminal window."""

    def __init__(self, argv, env, cwd):
        self.pid, self.fd = pty.fork()
        if self.pid == 0:  # the child: become the program
            os.chdir(cwd)
            os.execve(argv[0], argv, env)
        self.screen = ''

    def read_until(self, text, timeout_s=60.0):
        """Read the screen until ``text`` shows; return whether it did."""
        deadline = time.monotonic() + timeout_s
        while text not in self.screen and time.monotonic() < deadline:
            ready, _, _ = select.select([self.fd], [], [], 0.1)
            if ready:
                try:
                    self.screen += os.read(self.fd, 65536).decode(errors='replace')
                except OSError:  # the program ended
                    break
        return text in self.screen

    def press(self, keys):
        os.write(self.fd, keys)

    def wait(self, timeout_s=60.0):
        """Return the exit code, reading the screen meanwhile; kill after ``timeout_s``."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            pid, status = os.waitpid(self.pid, os.WNOHANG)
            if pid:
                os.close(self.fd)
                return os.waitstatus_to_exitcode(status)
            self.read_until('\0', timeout_s=0.1)
        os.kill(self.pid, signal.SIGKILL)
        os.waitpid(self.pid, 0)
        os.close(self.fd)
        raise AssertionError(f'still running after {timeout_s} s:\n{self.screen[-2000:]}')


def _ctl(command, env):
    argv = shlex.split(command)
    argv[0] = str(BIN / 'p3dx_ctl')
    return subprocess.run(argv, env=env, capture_output=True, text=True, timeout=30)


@pytest.mark.e2e
def test_teleop_with_the_gui_is_driven_and_steered_by_the_ctl_commands(tmp_path):
    """The teleop command in a terminal, offscreen Qt; p3dx_ctl from a second terminal."""
    (command,) = commands_of('teleop')
    env = dict(os.environ, QT_QPA_PLATFORM='offscreen', TERM='xterm')
    for name in ('DISPLAY', 'WAYLAND_DISPLAY'):
        env.pop(name, None)
    terminal = Terminal(shlex.split(command.replace('.venv/bin/', f'{BIN}/'))
                        + [f'results_dir:={tmp_path}'], env, tmp_path)
    try:
        assert terminal.read_until('running', timeout_s=60), terminal.screen[-2000:]
        for line in commands_of('ctl'):
            if line.split()[1] == 'odom':  # live until Ctrl-C
                watcher = subprocess.Popen(shlex.split(line.replace('.venv/bin/', f'{BIN}/')),
                                           env=env, stdout=subprocess.PIPE, text=True)
                first = watcher.stdout.readline()
                watcher.send_signal(signal.SIGINT)
                assert watcher.wait(timeout=20) in (0, 130) and 'omega' in first, first
                watcher.stdout.close()
                continue
            done = _ctl(line, env)
            assert done.returncode == 0, (line, done.stderr)
            if line.split()[1] == 'pause':
                assert _ctl('p3dx_ctl start', env).returncode == 0
        assert _ctl('p3dx_ctl state', env).stdout.strip() == 'running'
    finally:
        terminal.press(b'\x03')  # Ctrl-C on the raw keyboard: the driver quits
        code = terminal.wait()
    assert code == 0, terminal.screen[-2000:]
    assert (latest_run(tmp_path, 'teleop') / 'teleop_trajectory.png').exists()


@pytest.mark.e2e
def test_the_launch_commands_end_by_themselves_or_on_ctrl_c(ros2_env, tmp_path):
    commands = commands_of('launch')
    assert len(commands) == 3, commands
    for index, command in enumerate(commands):
        results = tmp_path / f'results{index}'
        argv = shlex.split(command) + ['show:=false', f'results_dir:={results}']
        if 'teleop.launch.py' in command:
            # Without xterm here, the keyboard node is left out and the rest is ended by
            # Ctrl-C once it runs, as a user would.
            argv += ['teleop:=false', 'gui:=false']
            process = subprocess.Popen(argv, env=ros2_env, stdout=subprocess.PIPE,
                                       stderr=subprocess.STDOUT, text=True,
                                       start_new_session=True)
            for line in process.stdout:
                if 'running' in line:
                    break
            os.killpg(process.pid, signal.SIGINT)
            output, _ = process.communicate(timeout=60)
            assert process.returncode == 0, output[-2000:]
            continue
        if not any(token.startswith('real_time_factor:=') for token in argv):
            argv.append('real_time_factor:=0')
        done = subprocess.run(argv, env=ros2_env, capture_output=True, text=True,
                              timeout=RUN_TIMEOUT_S)
        assert done.returncode == 0, (command, done.stdout[-2000:], done.stderr[-2000:])
        scenario = 'profile' if 'profile.launch.py' in command else 'go_to_pose'
        assert (latest_run(results, scenario) / f'{scenario}_metrics.json').exists()


@pytest.mark.e2e
def test_make_demo_prints_point_1_and_runs_points_3_and_4(tmp_path):
    """``make demo`` as the README's first lines run it, into a folder of the test's own."""
    assert 'make demo' in commands_of('make_demo')
    stamp = Path(sys.prefix) / '.installed'
    if not stamp.exists():
        pytest.skip("make demo needs the Makefile's venv (make venv)")
    # -o: the venv counts as up to date; a test never reinstalls it.
    done = subprocess.run(['make', '--no-print-directory', 'demo', f'VENV={sys.prefix}',
                           f'DEMO_RESULTS={tmp_path}', '-o', str(stamp)], cwd=REPOSITORY,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    assert '10.1453' in done.stdout  # point 1's answer
    for scenario in ('profile', 'go_to_pose'):
        metrics = json.loads((latest_run(tmp_path, scenario)
                              / f'{scenario}_metrics.json').read_text())
        assert metrics['outcome'] == 'completed', scenario


@pytest.mark.e2e
def test_make_report_writes_the_pdf_the_markdown_and_three_videos(tmp_path):
    """The hand-in of issue 14: ``make report``, into a folder of the test's own."""
    pdf_reader, video_reader = pypdf().PdfReader, imageio_ffmpeg().read_frames
    assert commands_of('report') == ['make report']
    if not (Path(sys.prefix) / '.installed').exists():
        pytest.skip("make report needs the Makefile's venv (make venv)")
    done = subprocess.run(['make', '--no-print-directory', 'report', f'VENV={sys.prefix}',
                           f'REPORT_RESULTS={tmp_path}'], cwd=REPOSITORY,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    report = tmp_path / 'report'
    markdown = (report / 'report.md').read_text()
    text = ''.join(page.extract_text() for page in pdf_reader(report / 'report.pdf').pages)
    for heading in ('Punto 1', 'Punto 3', 'Punto 4'):  # in the course's language
        assert heading in markdown and heading in text, heading
    assert '10.1453' in text and 'k_ρ = 2' in text  # point 1's answer, point 4's gains
    for scenario in ('pose_calculator', 'profile', 'go_to_pose'):
        folder = latest_run(tmp_path, scenario)
        metrics = json.loads((folder / f'{scenario}_metrics.json').read_text())
        meta = next(video_reader(str(folder / 'run.mp4')))
        assert meta['size'] == (1280, 720) and meta['codec'] == 'h264', scenario
        duration_s = metrics['sim_duration_s']
        # the run, then its last frame held for 2 s
        assert duration_s + 2.0 < meta['duration'] <= duration_s + 2.1, scenario
        assert f'{folder.name}/run.mp4' in markdown, scenario
