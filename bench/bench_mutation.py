"""
Mutation testing of the core modules with cosmic-ray: how many planted bugs the unit tests catch.

``make mutation`` runs it (it installs cosmic-ray from requirements-dev.txt first). Each core
module is mutated in a copy of the source tree of its own, so the checkout is never touched
and two modules run side by side; each mutant runs the module's fast unit tests only, with a
timeout, and stops at the first failure. A mutant is killed when a test fails (or the run
times out), survives when every test passes.

Left out, because Python would reject them before any test runs (or they only repeat
another mutant): arithmetic replaced by bitwise, shift, modulo, floor-division and power
operators, ``is``/``is not`` for comparisons, and ``not``/``~`` for unary operators.

Prints the kill rate of each module and every surviving mutant (file, line, operator, diff);
the numbers go to docs/testing.md. Usage: ``python bench/bench_mutation.py [module ...]``.
"""

from concurrent.futures import ThreadPoolExecutor
import json
import os
from pathlib import Path
import shlex
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = Path(__file__).resolve().parent.parent
BIN = Path(sys.executable).parent
# Each core module and the fast unit tests that specify it.
MODULES = {
    'kinematics.angles': ['test_kinematics_core.py'],
    'kinematics.se2': ['test_kinematics_core.py', 'test_command_history.py'],
    'kinematics.wheel_model': ['test_kinematics_core.py', 'test_command_history.py',
                               'test_polar_control.py'],
    'control.profiles': ['test_profiles.py'],
    'control.polar_control': ['test_polar_control.py'],
    'kinematics.command_history': ['test_command_history.py', 'test_profiles.py'],
    'number_expressions': ['test_pose_calculator.py'],
}


def module_path(module):
    """Return the file of ``module`` (a name below p3dx_kinematics), relative to the root."""
    return 'p3dx_kinematics/' + module.replace('.', '/') + '.py'


COPIED = ['p3dx_kinematics', 'test', 'resources', 'package.xml', 'pytest.ini', 'setup.cfg']
# The launch and ROS plugins cost seconds per pytest start and are not needed here.
PYTEST_OPTIONS = ('-x -q -p no:cacheprovider -p no:launch_testing -p no:launch_pytest '
                  '-p no:launch_ros -p no:pytest_cov -p no:rerunfailures -p no:repeat')
TIMEOUT_S = 60.0
EXCLUDED_OPERATORS = [
    'core/ReplaceBinaryOperator_.*_(BitAnd|BitOr|BitXor|LShift|RShift|Mod|FloorDiv|Pow)$',
    'core/ReplaceComparisonOperator_.*_(Is|IsNot)$',
    'core/ReplaceUnaryOperator_.*_(Invert|Not)$',
]
CONFIG = """[cosmic-ray]
module-path = "{module_path}"
timeout = {timeout}
excluded-modules = []
test-command = "{test_command}"

[cosmic-ray.distributor]
name = "local"

[cosmic-ray.filters.operators-filter]
exclude-operators = {excluded}
"""


def cosmic_ray(tool, *arguments, cwd, env):
    """Run a cosmic-ray command in ``cwd``; raise with its output if it fails."""
    done = subprocess.run([str(BIN / tool), *arguments], cwd=cwd, env=env,
                          capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f'{tool} {" ".join(arguments)} failed in {cwd}:\n'
                           f'{done.stdout}{done.stderr}')
    return done.stdout


def mutate(module):
    """Mutate one module in a tree of its own; return its results (counts and survivors)."""
    tests = ' '.join(f'test/{name}' for name in MODULES[module])
    work = Path(tempfile.mkdtemp(prefix=f'mutation_{module.replace(".", "_")}_'))
    try:
        for name in COPIED:
            source = ROOT / name
            if source.is_dir():
                shutil.copytree(source, work / name,
                                ignore=shutil.ignore_patterns('__pycache__'))
            else:
                shutil.copy2(source, work / name)
        # The copy, not the editable install of the checkout, is what the tests import.
        env = dict(os.environ, PYTHONPATH=str(work), MPLBACKEND='Agg',
                   QT_QPA_PLATFORM='offscreen')
        test_command = f'{shlex.quote(sys.executable)} -m pytest {PYTEST_OPTIONS} {tests}'
        (work / 'cosmic-ray.toml').write_text(CONFIG.format(
            module_path=module_path(module), timeout=TIMEOUT_S, test_command=test_command,
            excluded=json.dumps(EXCLUDED_OPERATORS)))
        start = time.monotonic()
        cosmic_ray('cosmic-ray', 'init', 'cosmic-ray.toml', 'session.sqlite', cwd=work, env=env)
        cosmic_ray('cr-filter-operators', 'session.sqlite', 'cosmic-ray.toml', cwd=work,
                   env=env)
        cosmic_ray('cosmic-ray', 'baseline', 'cosmic-ray.toml', cwd=work, env=env)
        cosmic_ray('cosmic-ray', 'exec', 'cosmic-ray.toml', 'session.sqlite', cwd=work,
                   env=env)
        dump = cosmic_ray('cosmic-ray', 'dump', 'session.sqlite', cwd=work, env=env)
        return summarise(module, dump, time.monotonic() - start)
    finally:
        shutil.rmtree(work, ignore_errors=True)


def summarise(module, dump, elapsed_s):
    """Count the outcomes in a ``cosmic-ray dump``; list the survivors."""
    counts = {'killed': 0, 'survived': 0, 'incompetent': 0}
    survivors = []
    for line in dump.splitlines():
        item, result = json.loads(line)
        if result is None or result['worker_outcome'] == 'skipped':
            continue
        outcome = result['test_outcome'] or 'incompetent'
        counts[outcome] += 1
        if outcome == 'survived':
            mutation = item['mutations'][0]
            survivors.append({'line': mutation['start_pos'][0],
                              'operator': mutation['operator_name'],
                              'diff': result['diff']})
    survivors.sort(key=lambda survivor: survivor['line'])
    return {'module': module, 'elapsed_s': elapsed_s, 'survivors': survivors, **counts}


def main(argv):
    """Mutate the modules named on the command line (default: all), two at a time."""
    modules = argv[1:] or list(MODULES)
    unknown = sorted(set(modules) - set(MODULES))
    if unknown:
        print(f'unknown module(s) {", ".join(unknown)}; known: {", ".join(MODULES)}',
              file=sys.stderr)
        return 2
    # The biggest first, so that the two workers end at about the same time.
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(mutate, sorted(
            modules, key=lambda m: -(ROOT / module_path(m)).stat().st_size)))
    for result in results:
        for survivor in result['survivors']:
            print(f'survived: {module_path(result["module"])}:{survivor["line"]} '
                  f'{survivor["operator"]}')
            print('    ' + '\n    '.join(
                line for line in survivor['diff'].splitlines()
                if line.startswith(('+', '-')) and not line.startswith(('+++', '---'))))
    print(f'\n{"module":<27} {"mutants":>7} {"killed":>7} {"survived":>8} '
          f'{"incompetent":>11} {"kill rate":>9} {"time":>7}')
    total_killed = total_survived = total = 0
    for result in sorted(results, key=lambda r: list(MODULES).index(r['module'])):
        mutants = result['killed'] + result['survived'] + result['incompetent']
        rate = result['killed'] / mutants if mutants else float('nan')
        total_killed += result['killed']
        total_survived += result['survived']
        total += mutants
        print(f'{result["module"]:<27} {mutants:>7} {result["killed"]:>7} '
              f'{result["survived"]:>8} {result["incompetent"]:>11} {rate:>9.1%} '
              f'{result["elapsed_s"]:>6.0f}s')
    print(f'{"all":<27} {total:>7} {total_killed:>7} {total_survived:>8} '
          f'{total - total_killed - total_survived:>11} {total_killed / total:>9.1%}')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
