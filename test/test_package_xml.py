"""
package.xml declares what the package imports, and the licence files say what it says.

Every third-party import of the package's modules (``p3dx_kinematics/``, ``p3dx_sim/``,
``launch/``) is an ``exec_depend`` of package.xml, or one of the pip-only packages that
package.xml names in its comments; every third-party import of ``test/`` is a dependency too
(``test_depend`` or ``exec_depend``) or a pip-only one. And no dependency is declared that
nothing uses.
"""

import ast
from pathlib import Path
import re
import sys
import xml.etree.ElementTree as ElementTree

import pytest

ROOT = Path(__file__).resolve().parent.parent
OWN = {'p3dx_kinematics', 'p3dx_sim'}
# Import name -> rosdep key, where they differ (a ROS package's key is its own name).
ROSDEP_KEYS = {
    'numpy': 'python3-numpy', 'matplotlib': 'python3-matplotlib', 'PyQt5': 'python3-pyqt5',
    'yaml': 'python3-yaml', 'PIL': 'python3-pil', 'pytest': 'python3-pytest',
    'babel': 'python3-babel',
    'rosbags': 'python3-rosbags-pip', 'mcap': 'mcap-ros2-support',
    'mcap_ros2': 'mcap-ros2-support',
}
# Pip-only imports (no usable rosdep key) -> the pip package package.xml's comment names.
PIP_ONLY = {'pymunk': 'pymunk', 'imageio_ffmpeg': 'imageio-ffmpeg', 'fpdf': 'fpdf2',
            'uharfbuzz': 'uharfbuzz'}
PIP_ONLY_TESTS = {'pypdf': 'pypdf', 'imageio_ffmpeg': 'imageio-ffmpeg'}
# Dependencies that are no Python import: what they are for.
NOT_IMPORTED = {
    'xterm': "teleop.launch.py's default prefix",
    'ros2launch': 'ros2 launch, in the tests', 'ros2run': 'ros2 run, in the tests',
    'ros2topic': 'ros2 topic, in the tests', 'ros2service': 'ros2 service, in the tests',
    'ros2param': 'ros2 param, in the tests', 'ros2pkg': 'ros2 pkg, in the tests',
    'python3-colcon-common-extensions': 'colcon, in test_colcon.py',
    'ament_flake8': 'python -m ament_flake8.main, in test_flake8.py',
    'python3-pytest-timeout': "pytest's plugin for pytest.ini's timeout",
}


def manifest():
    """Return ``{dependency tag: set of keys}`` and the comments of package.xml."""
    text = (ROOT / 'package.xml').read_text()
    dependencies = {}
    for element in ElementTree.fromstring(text):
        if element.tag.endswith('depend'):
            dependencies.setdefault(element.tag, set()).add(element.text.strip())
    return dependencies, ' '.join(re.findall(r'<!--(.*?)-->', text, re.S))


def third_party_imports(*folders):
    """Return ``{top-level module: [files]}`` of the imports in the Python files of folders."""
    # The scripts of docs/ and bench/ that tests put on sys.path are the repository's own.
    local = {path.stem for folder in (*folders, 'docs', 'bench')
             for path in (ROOT / folder).rglob('*.py')}
    found = {}
    for folder in folders:
        for path in sorted((ROOT / folder).rglob('*.py')):
            for node in ast.walk(ast.parse(path.read_text(), str(path))):
                if isinstance(node, ast.Import):
                    names = [alias.name for alias in node.names]
                elif isinstance(node, ast.ImportFrom) and node.level == 0:
                    names = [node.module]
                else:
                    continue
                for name in names:
                    top = name.split('.')[0]
                    if top not in sys.stdlib_module_names and top not in OWN | local:
                        found.setdefault(top, []).append(str(path.relative_to(ROOT)))
    # A module that a test asks pytest.importorskip for is an import too.
    for folder in folders:
        for path in (ROOT / folder).rglob('*.py'):
            for name in re.findall(r"importorskip\(\s*'([\w.]+)'", path.read_text()):
                top = name.split('.')[0]
                if top not in OWN:
                    found.setdefault(top, []).append(str(path.relative_to(ROOT)))
    return found


def undeclared(imports, declared, pip_only, comments):
    problems = []
    for module, files in sorted(imports.items()):
        if module in pip_only:
            if pip_only[module] not in comments:
                problems.append(f'{module}: pip-only, but package.xml does not name '
                                f'{pip_only[module]} in a comment')
        elif ROSDEP_KEYS.get(module, module) not in declared:
            problems.append(f'{module} (in {files[0]}): not in package.xml; declare '
                            f'{ROSDEP_KEYS.get(module, module)} or list it as pip-only')
    return problems


def test_every_import_of_the_package_is_an_exec_depend_or_a_named_pip_package():
    dependencies, comments = manifest()
    declared = dependencies.get('exec_depend', set()) | dependencies.get('depend', set())
    imports = third_party_imports('p3dx_kinematics', 'p3dx_sim', 'launch')
    assert undeclared(imports, declared, PIP_ONLY, comments) == []


def test_every_import_of_the_tests_is_a_dependency_or_a_named_pip_package():
    dependencies, comments = manifest()
    declared = set().union(*dependencies.values())
    imports = third_party_imports('test')
    assert undeclared(imports, declared, {**PIP_ONLY, **PIP_ONLY_TESTS}, comments) == []


def test_every_dependency_is_used():
    dependencies, _ = manifest()
    used = {ROSDEP_KEYS.get(module, module)
            for module in third_party_imports('p3dx_kinematics', 'p3dx_sim', 'launch', 'test')}
    unused = set().union(*dependencies.values()) - used - set(NOT_IMPORTED)
    assert unused == set()


@pytest.mark.parametrize('key', ['builtin_interfaces', 'xterm', 'python3-rosbags-pip'])
def test_the_dependencies_the_issue_named_are_exec_depends(key):
    assert key in manifest()[0]['exec_depend']


def test_launch_testing_is_a_test_depend():
    assert 'launch_testing' in manifest()[0]['test_depend']


def test_the_licence_is_apache_2_0_in_full_in_every_place_that_names_it():
    license_text = (ROOT / 'LICENSE').read_text()
    assert license_text.split()[:4] == ['Apache', 'License', 'Version', '2.0,']
    assert 'END OF TERMS AND CONDITIONS' in license_text
    assert len(license_text.splitlines()) == 202  # the whole text, appendix included
    root = ElementTree.parse(ROOT / 'package.xml').getroot()
    assert [element.text for element in root.iter('license')] == ['Apache-2.0']
    assert "license='Apache-2.0'" in (ROOT / 'setup.py').read_text()
    notice = (ROOT / 'NOTICE').read_text()
    assert 'SPDX-License-Identifier: Apache-2.0' in notice and 'LICENSE' in notice
