"""
The files, modules and functions the docs name in backticks exist in the tree.

Modules move (issue 24's layout); a page that still says ``results_writer.py`` or
``ros/process.spin`` sends a reader to nothing. Checked, in README.md and docs/*.md:

- a path with a file extension or a trailing ``/`` whose first part is a folder of the
  repository or of one of its packages (``bench/bench_bag.py``, ``ros/process.py``,
  ``p3dx_kinematics/plots/``, ``urdf/p3dx.urdf``) is a tracked file or folder; ``results/``
  is left out: its paths are examples of output;
- a bare Python file name (``angles.py``, ``teleop.launch.py``, ``test_*.py``) names a
  tracked file, a pattern at least one;
- ``module.name`` (``ros/process.run_node``, ``p3dx_sim.physics.pymunk_model.P3dxPhysics``,
  ``ros_harness.Listener``) and ``Class.name`` for a class of the tree
  (``ResultsWriter.write_data``): the module defines or imports the name, the class has
  it as a method, a class attribute or an attribute set on ``self``. Names whose first
  part is neither a module nor a class of the tree (``odom.header.frame_id``,
  ``math.remainder``) are not the tree's, and not checked.
"""

import ast
import fnmatch
import functools
from pathlib import Path, PurePosixPath
import re
import subprocess

import pytest

ROOT = Path(__file__).resolve().parent.parent
PAGES = [ROOT / 'README.md'] + sorted((ROOT / 'docs').glob('*.md'))
PACKAGES = ('p3dx_kinematics', 'p3dx_sim')
SEARCHED = ('', 'p3dx_kinematics/', 'p3dx_sim/', 'test/')
"""Where a relative module path is looked for: the root, each package, the tests."""
OUTPUT_FOLDERS = ('results',)
CODE_SPAN = re.compile(r'`([^`\n]+)`')
DOTTED = re.compile(r'[A-Za-z_][\w/]*(?:\.[A-Za-z_]\w*)+(?:\(\))?')


@functools.lru_cache(maxsize=None)
def tracked_files():
    """Return the repository's tracked files as POSIX paths relative to the root."""
    try:
        listing = subprocess.run(['git', 'ls-files'], cwd=ROOT, capture_output=True,
                                 text=True, check=True).stdout.split('\n')
    except (OSError, subprocess.CalledProcessError):
        pytest.skip('not a git checkout: the tracked files are unknown')
    return frozenset(path for path in listing if path and (ROOT / path).exists())


@functools.lru_cache(maxsize=None)
def tracked_folders():
    """Return every folder that holds a tracked file, relative to the root."""
    return frozenset(str(parent) for path in tracked_files()
                     for parent in PurePosixPath(path).parents if str(parent) != '.')


def top_folders():
    """Return the first parts a checked path may start with: folders of the root and packages."""
    folders = {folder.split('/')[0] for folder in tracked_folders()}
    for package in PACKAGES:
        folders |= {folder.split('/')[1] for folder in tracked_folders()
                    if folder.startswith(package + '/')}
    return folders - set(OUTPUT_FOLDERS)


def path_exists(path):
    """Return whether ``path`` (relative, maybe ending in / or a glob) is tracked somewhere."""
    candidates = [prefix + path.rstrip('/') for prefix in SEARCHED]
    if path.endswith('/'):
        return any(candidate in tracked_folders() for candidate in candidates)
    return any(fnmatch.filter(tracked_files(), candidate) for candidate in candidates)


@functools.lru_cache(maxsize=None)
def python_modules():
    """Return ``{dotted name: file}`` of every tracked Python module, and test's by bare name."""
    modules = {}
    for path in tracked_files():
        if path.endswith('.py'):
            parts = PurePosixPath(path[:-3]).parts
            modules['.'.join(parts)] = path
            if parts[0] in PACKAGES or parts[0] == 'test':
                # ``ros/process``, ``kinematics/se2``: relative to its package, as the docs say.
                modules['.'.join(parts[1:])] = path
    return modules


@functools.lru_cache(maxsize=None)
def module_names(path):
    """Return ``(names defined or imported at the top of a module, {class: its names})``."""
    tree = ast.parse((ROOT / path).read_text(encoding='utf-8'))
    names, classes = set(), {}
    for statement in tree.body:
        names |= bound_names(statement)
        if isinstance(statement, ast.ClassDef):
            members = set()
            for node in ast.walk(statement):
                members |= bound_names(node) if node in statement.body else set()
                if isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store) \
                        and isinstance(node.value, ast.Name) and node.value.id == 'self':
                    members.add(node.attr)
            classes[statement.name] = members
    return names, classes


def bound_names(statement):
    """Return the names a top-level statement binds."""
    if isinstance(statement, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
        return {statement.name}
    if isinstance(statement, (ast.Import, ast.ImportFrom)):
        return {(alias.asname or alias.name).split('.')[0] for alias in statement.names}
    targets = statement.targets if isinstance(statement, ast.Assign) else \
        [statement.target] if isinstance(statement, (ast.AnnAssign, ast.AugAssign)) else []
    return {node.id for target in targets for node in ast.walk(target)
            if isinstance(node, ast.Name)}


@functools.lru_cache(maxsize=None)
def tree_classes():
    """Return ``{class name: [module files]}`` of the top-level classes of the tree."""
    classes = {}
    for path in set(python_modules().values()):
        for name in module_names(path)[1]:
            classes.setdefault(name, []).append(path)
    return classes


def dotted_problem(span):
    """Return why ``module.name`` or ``Class.name`` names nothing in the tree, or None."""
    parts = span.removesuffix('()').replace('/', '.').split('.')
    modules = python_modules()
    for split in range(len(parts), 0, -1):
        module = '.'.join(parts[:split])
        if module in modules:
            return attribute_problem(modules[module], None, parts[split:], span)
    if parts[0] in tree_classes():
        found = [attribute_problem(path, parts[0], parts[1:], span)
                 for path in tree_classes()[parts[0]]]
        return None if None in found else found[0]
    return None  # not the tree's name (a message field, the standard library, rclpy)


def attribute_problem(path, class_name, attributes, span):
    """Return why ``attributes`` are not in module ``path`` (in ``class_name``), or None."""
    names, classes = module_names(path)
    if not attributes:
        return None
    if class_name is None:
        if attributes[0] not in names:
            return f'`{span}`: {path} has no {attributes[0]}'
        class_name, attributes = attributes[0], attributes[1:]
        if not attributes or class_name not in classes:
            return None
    if attributes[0] not in classes[class_name]:
        return f'`{span}`: class {class_name} of {path} has no {attributes[0]}'
    return None


def span_problem(span):
    """Return why a code span names a file, module or function that is not there, or None."""
    if ' ' in span or '<' in span:
        return None
    if '/' not in span and span.endswith('.py'):
        matches = fnmatch.filter((PurePosixPath(path).name for path in tracked_files()), span)
        return None if matches else f'`{span}`: no such file in the tree'
    if span in {PurePosixPath(path).name for path in tracked_files()}:
        return None  # a file of the tree by its name (setup.cfg), not module.name
    module = span.split('.')[0].replace('/', '.')
    if DOTTED.fullmatch(span) and not span.endswith('.py') \
            and ('/' not in span or module in python_modules()):
        return dotted_problem(span)
    if '/' in span and span.split('/')[0] in top_folders() \
            and (span.endswith('/') or re.search(r'\.\w+$', span)):
        return None if path_exists(span) else f'`{span}`: no such file, folder or module'
    return None


@pytest.mark.parametrize('page', PAGES, ids=lambda page: page.name)
def test_every_file_module_and_function_a_page_names_exists(page):
    """Each code span of the page that names a part of the tree names one that is there."""
    problems = []
    for number, line in enumerate(page.read_text(encoding='utf-8').splitlines(), start=1):
        for span in CODE_SPAN.findall(line):
            problem = span_problem(span.strip())
            if problem:
                problems.append(f'{page.relative_to(ROOT)}:{number}: {problem}')
    assert not problems, '\n'.join(problems)


def test_the_checker_tells_stale_names_from_present_ones():
    """Hand cases: today's names pass, moved or misspelt ones fail, foreign ones pass."""
    assert span_problem('ros/process.py') is None
    assert span_problem('p3dx_kinematics/plots/') is None
    assert span_problem('ros/process.run_node') is None
    assert span_problem('p3dx_sim.physics.pymunk_model.P3dxPhysics') is None
    assert span_problem('RunKeeper.missing_for_save') is None
    assert span_problem('test_*.py') is None
    assert 'no such file' in span_problem('p3dx_kinematics/results_writer.py')
    assert 'no such file' in span_problem('plotting.py')
    assert 'has no spin' in span_problem('ros/process.spin')
    assert 'has no flush' in span_problem('ResultsWriter.flush')
    assert 'no such file, folder or module' in span_problem('nodes/demo.main')
    assert span_problem('odom.header.frame_id') is None
    assert span_problem('p3dx_sim/config') is None
    assert span_problem('results/report/report.md') is None
