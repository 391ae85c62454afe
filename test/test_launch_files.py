"""
The launch files, checked without the launch package (not installable from PyPI).

Each file is parsed, not run, with the functions of ros/launch_support it reaches (the part
the three share): every Node it starts must be an executable that setup.py declares, every
parameter it sets must be declared by that node, every node but the simulator must run on
simulation time, and the arguments docs/running.md documents exist.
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


def calls(tree, name):
    """Return the calls of ``name`` (a plain name, as the launch files write them) in ``tree``."""
    return [call for call in ast.walk(tree)
            if isinstance(call, ast.Call) and getattr(call.func, 'id', None) == name]


def support_functions():
    """Return {name: FunctionDef} of launch_support's module-level functions."""
    return {function.name: function for function in ast.parse(LAUNCH_SUPPORT.read_text()).body
            if isinstance(function, ast.FunctionDef)}


def launch_trees(path):
    """Return the launch file's tree and those of the launch_support functions it reaches."""
    functions = support_functions()
    trees, names, todo = [ast.parse(path.read_text())], set(), [0]
    while todo:
        tree = trees[todo.pop()]
        for call in ast.walk(tree):
            name = getattr(getattr(call, 'func', None), 'id', None)
            if isinstance(call, ast.Call) and name in functions and name not in names:
                names.add(name)
                trees.append(functions[name])
                todo.append(len(trees) - 1)
    return trees


def launched_nodes(path):
    """Return [(executable, parameter names, keyword names)] of the package's nodes started."""
    nodes = []
    for call in (call for tree in launch_trees(path) for call in calls(tree, 'Node')):
        keywords = {k.arg: k.value for k in call.keywords}
        if keywords['package'].value != 'p3dx_kinematics':
            continue
        parameters = set()
        for entry in getattr(keywords.get('parameters'), 'elts', []):
            parameters |= {key.value for key in entry.keys}
        nodes.append((keywords['executable'].value, parameters, keywords))
    return nodes


def declared_arguments(path):
    """Return the arguments ``path`` declares, also through launch_support's functions."""
    return {call.args[0].value for tree in launch_trees(path)
            for call in calls(tree, 'DeclareLaunchArgument')}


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
def test_launch_file_holds_its_scenario_and_takes_the_rest_from_launch_support(path):
    tree = ast.parse(path.read_text())
    own = {keyword.value.value for call in calls(tree, 'Node') for keyword in call.keywords
           if keyword.arg == 'executable'}
    assert len(calls(tree, 'scenario_launch')) == 1
    assert own and not own & {'simulator', 'path_plotter'}
    assert {'simulator', 'path_plotter'} < {executable for executable, _, _ in
                                            launched_nodes(path)}


@pytest.mark.parametrize('path', LAUNCH_FILES, ids=lambda p: p.name)
def test_docs_running_lists_every_argument_the_launch_file_declares(path):
    documented = documented_arguments()
    assert documented.get('all three', set()) | documented.get(path.name, set()) == \
        declared_arguments(path)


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
