"""
The launch files, checked without the launch package (not installable from PyPI).

Each file is parsed, not run: every Node it starts must be an executable that setup.py
declares, every parameter it sets must be declared by that node, every node but the
simulator must run on simulation time, and the arguments the README documents exist.
"""

import ast
import importlib
import inspect
from pathlib import Path
import re

from p3dx_kinematics.ros import executables
import pytest
from rclpy.node import Node

ROOT = Path(__file__).resolve().parent.parent
LAUNCH_FILES = sorted((ROOT / 'launch').glob('*.launch.py'))
LAUNCH_SUPPORT = ROOT / 'p3dx_kinematics' / 'ros' / 'launch_support.py'
COMMON_ARGUMENTS = {'real_time_factor', 'results_dir', 'show'}


def console_scripts():
    """Return {executable: 'module:function'} from setup.py."""
    text = (ROOT / 'setup.py').read_text()
    return dict(re.findall(r"'(\w+) = ([\w.]+:\w+)'", text))


def launched_nodes(path):
    """Return [(executable, parameter names, keyword names)] of every Node(...) call."""
    nodes = []
    for call in ast.walk(ast.parse(path.read_text())):
        if not (isinstance(call, ast.Call) and getattr(call.func, 'id', None) == 'Node'):
            continue
        keywords = {k.arg: k.value for k in call.keywords}
        parameters = set()
        for entry in getattr(keywords.get('parameters'), 'elts', []):
            parameters |= {key.value for key in entry.keys}
        nodes.append((keywords['executable'].value, parameters, keywords))
    return nodes


def declared_arguments(path):
    """Return the names of the DeclareLaunchArgument calls."""
    return {call.args[0].value for call in ast.walk(ast.parse(path.read_text()))
            if isinstance(call, ast.Call) and getattr(call.func, 'id', None) ==
            'DeclareLaunchArgument'}


def all_declared_arguments(path):
    """Return the arguments ``path`` declares, also through launch_support's helpers."""
    helpers = {}
    for function in ast.parse(LAUNCH_SUPPORT.read_text()).body:
        if isinstance(function, ast.FunctionDef):
            helpers[function.name] = {
                call.args[0].value for call in ast.walk(function)
                if isinstance(call, ast.Call)
                and getattr(call.func, 'id', None) == 'DeclareLaunchArgument'}
    used = {call.func.id for call in ast.walk(ast.parse(path.read_text()))
            if isinstance(call, ast.Call) and getattr(call.func, 'id', None) in helpers}
    return declared_arguments(path).union(*(helpers[name] for name in used))


def documented_arguments():
    """Return {launch file name or 'all three': argument names} of running.md's table."""
    text = (ROOT / 'docs' / 'running.md').read_text()
    table = text.split('Launch-file arguments', 1)[1].split('\n\n', 2)[1]
    documented = {}
    for row in table.splitlines()[2:]:
        launch_file, arguments = (cell.strip() for cell in row.strip('|').split('|')[:2])
        documented.setdefault(launch_file.strip('`'), set()).update(
            re.findall(r'`(\w+)`', arguments))
    return documented


def node_class(entry_point):
    """Return the Node subclass defined in the module whose main a console script runs."""
    module_name, function = entry_point.split(':')
    if module_name == executables.__name__:
        module_name = executables.MAIN_MODULES[function]
    module = importlib.import_module(module_name)
    classes = [c for _, c in inspect.getmembers(module, inspect.isclass)
               if issubclass(c, Node) and c is not Node and c.__module__ == module.__name__]
    assert len(classes) == 1, f'{module.__name__} should define exactly one Node class'
    return classes[0]


def test_there_is_a_launch_file_per_scenario():
    assert {p.name for p in LAUNCH_FILES} == {
        'teleop.launch.py', 'profile.launch.py', 'go_to_pose.launch.py'}


@pytest.mark.parametrize('path', LAUNCH_FILES, ids=lambda p: p.name)
def test_launch_file_declares_the_common_arguments(path):
    assert COMMON_ARGUMENTS <= declared_arguments(path)
    assert 'def generate_launch_description' in path.read_text()


@pytest.mark.parametrize('path', LAUNCH_FILES, ids=lambda p: p.name)
def test_docs_running_lists_every_argument_the_launch_file_declares(path):
    documented = documented_arguments()
    assert documented.get('all three', set()) | documented.get(path.name, set()) == \
        all_declared_arguments(path)


@pytest.mark.parametrize('path', LAUNCH_FILES, ids=lambda p: p.name)
def test_launched_executables_exist_and_use_sim_time(path):
    scripts = console_scripts()
    nodes = launched_nodes(path)
    assert nodes
    for executable, parameters, _ in nodes:
        assert executable in scripts, f'{path.name}: {executable} is not in setup.py'
        if executable == 'simulator':
            assert 'use_sim_time' not in parameters
        else:
            assert 'use_sim_time' in parameters, f'{path.name}: {executable} not on sim time'


@pytest.mark.parametrize('path', LAUNCH_FILES, ids=lambda p: p.name)
def test_launched_parameters_are_declared_by_the_node(path, ros_context):
    scripts = console_scripts()
    for executable, parameters, _ in launched_nodes(path):
        node = node_class(scripts[executable])(context=ros_context)
        try:
            undeclared = {p for p in parameters if not node.has_parameter(p)}
        finally:
            node.destroy_node()
        assert not undeclared, f'{path.name}: {executable} does not declare {undeclared}'


def test_setup_installs_the_launch_files():
    assert "glob('launch/*.launch.py')" in (ROOT / 'setup.py').read_text()


@pytest.mark.parametrize('path', LAUNCH_FILES, ids=lambda p: p.name)
def test_every_launch_argument_parameter_has_an_explicit_type(path):
    # launch_ros reads a bare LaunchConfiguration value as YAML: results_dir:='' would
    # become None (a TypeError at launch) and profile:=123 an integer.
    for executable, _, keywords in launched_nodes(path):
        for entry in getattr(keywords.get('parameters'), 'elts', []):
            for key, value in zip(entry.keys, entry.values):
                bare = isinstance(value, ast.Call) and getattr(
                    value.func, 'id', None) == 'LaunchConfiguration'
                assert not bare, (f'{path.name}: {executable} parameter {key.value} needs '
                                  'ParameterValue(..., value_type=...)')
