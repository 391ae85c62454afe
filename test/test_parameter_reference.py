"""
docs/reference.md's parameter tables against the parameters each node declares.

Every node is built in this process with its default parameters and asked, as
``ros2 param describe`` asks it, for each parameter: type, value (the default), range,
description. The tables must list exactly the declared parameters (rclpy's own
``use_sim_time`` and ``start_type_description_service`` aside), each with that default
and that range, and say in their ``at runtime`` column what a ``ros2 param set`` of the
parameter's own value does: ``changeable`` (accepted) or ``read-only`` (refused). The
shorter tables of the component pages (docs/simulator.md, teleop.md, profile_follower.md,
path_plotter.md) may leave parameters out, but those they show are declared and their
leading default is the declared one.

How a table cell is read:

- ``default``: ``true``/``false``; a number (``0.5``, ``−3.0``, ``π/2``; one with a decimal
  point is a double, a whole number an integer) that stands for the declared value rounded
  to its printed digits; a list ``[0.0, 0.0, 0.0]``; a string in backticks or ``''``; a
  note in parentheses after the value is not compared. A simulator motor figure may give
  one value per preset, ``20.0 (`vrep`), 1.0``: the value of each named ``motor_model``,
  then that of the others. A default the node computes at start-up is written in words and
  listed in ``DESCRIBED_DEFAULTS`` with what it means in this test's process.
- ``range``: ``low–high`` (en dash) or ``low < name ≤ high`` is the declared range (both
  ends; rclpy's ranges are inclusive, the node checks an open end itself); any other text
  (``three finite numbers``, the choices of a string) or an empty cell means the node
  declares no range.
"""

import math
from pathlib import Path
import re

from p3dx_kinematics.nodes.go_to_pose import GoToPoseNode
from p3dx_kinematics.nodes.path_plotter import PathPlotterNode
from p3dx_kinematics.nodes.profile_follower import ProfileFollowerNode
from p3dx_kinematics.nodes.speed_gui import SpeedGuiNode
from p3dx_kinematics.nodes.teleop_keyboard import TeleopKeyboardNode
from p3dx_kinematics.teleop.keys import QueueKeySource
from p3dx_sim.ros.simulator_node import SimulatorNode
import pytest
from rcl_interfaces.msg import ParameterType
from rclpy.parameter import Parameter

ROOT = Path(__file__).resolve().parent.parent
REFERENCE = ROOT / 'docs' / 'reference.md'
RCLPY_PARAMETERS = {'use_sim_time', 'start_type_description_service'}
NUMBER = r'[−-]?(?:\d+(?:\.\d*)?(?:⁻?[⁰¹²³⁴⁵⁶⁷⁸⁹]+)?|π)(?:/\d+)?'
SUPERSCRIPTS = str.maketrans('⁰¹²³⁴⁵⁶⁷⁸⁹⁻', '0123456789-')


def source_checkout_results():
    """Return what the docs call the default results_dir, for the package this test imports."""
    import p3dx_kinematics
    package_root = Path(p3dx_kinematics.__file__).resolve().parent.parent
    if (package_root / 'package.xml').is_file() and (package_root / 'setup.py').is_file():
        return str(package_root / 'results')
    return str(Path.cwd() / 'results')


# (executable, parameter) -> (the default cell's words, the value they mean here).
DESCRIBED_DEFAULTS = {
    ('path_plotter', 'results_dir'): (
        'the package `results/` in a source checkout, else `./results`',
        source_checkout_results),
    # conftest.py removes DISPLAY and WAYLAND_DISPLAY: no display, so no window.
    ('path_plotter', 'show'): (
        'true only when `DISPLAY` or `WAYLAND_DISPLAY` is set and Qt can open a window',
        lambda: False),
}


# ---------------------------------------------------------------- reading the tables

def table_cells(line):
    r"""Return the cells of a Markdown table row (``\|`` is a pipe inside a cell)."""
    cells = re.split(r'(?<!\\)\|', line.strip())
    return [cell.strip().replace('\\|', '|') for cell in cells[1:-1]]


def parameter_tables(text):
    """
    Return ``{executable: {'node': name, 'rows': [(line number, {column: cell})]}}``.

    A section is a ``### `executable``` heading (with ``(node `name`)`` when the node has
    another name) and ends at the next heading; its parameter table is the first table of
    the section whose first column is ``parameter``.
    """
    tables = {}
    section = header = None
    for number, line in enumerate(text.splitlines(), start=1):
        if line.startswith('#'):
            heading = re.fullmatch(r'### `([^`]+)`(?: \(node `([^`]+)`\))?\s*', line)
            section = heading and {'node': heading.group(2) or heading.group(1), 'rows': []}
            if section:
                tables[heading.group(1)] = section
            header = None
        elif section is None or not line.startswith('|'):
            if header:
                section = None  # the parameter table has ended: the section has no other
            header = None
        elif header is None:
            header = table_cells(line) if table_cells(line)[0] == 'parameter' else []
        elif header and not re.fullmatch(r'[|:\- ]+', line):
            cells = table_cells(line)
            assert len(cells) == len(header), \
                f'{REFERENCE.name}:{number}: {len(cells)} cells, the header has {len(header)}'
            section['rows'].append((number, dict(zip(header, cells))))
    return {name: table for name, table in tables.items() if table['rows']}


def number_and_tolerance(text):
    """Return the value of a number as the docs print it, and half a unit of its last digit."""
    text = text.replace('−', '-').strip()
    divisor = 1
    if '/' in text:
        text, divisor_text = text.split('/')
        divisor = int(divisor_text)
    sign = -1.0 if text.startswith('-') else 1.0
    text = text.lstrip('-')
    if text == 'π':
        return sign * math.pi / divisor, 1e-12
    power = re.match(r'^10([⁰¹²³⁴⁵⁶⁷⁸⁹⁻]+)$', text)
    if power:
        return sign * 10.0 ** int(power.group(1).translate(SUPERSCRIPTS)), 0.0
    decimals = len(text.split('.')[1]) if '.' in text else 0
    return sign * float(text) / divisor, 0.5 * 10.0 ** -decimals / divisor


def documented_value(text):
    """Return ``(ParameterType, value, tolerance)`` for a default cell's value (no note)."""
    text = text.strip()
    if text in ('true', 'false'):
        return ParameterType.PARAMETER_BOOL, text == 'true', 0.0
    if text in ("''", "`''`"):
        return ParameterType.PARAMETER_STRING, '', 0.0
    if re.fullmatch(r'`[^`]*`', text):
        return ParameterType.PARAMETER_STRING, text[1:-1], 0.0
    if text.startswith('[') and text.endswith(']'):
        items = [number_and_tolerance(item) for item in text[1:-1].split(',')]
        kinds = {'.' in item or 'π' in item for item in text[1:-1].split(',')}
        kind = ParameterType.PARAMETER_DOUBLE_ARRAY if kinds == {True} \
            else ParameterType.PARAMETER_INTEGER_ARRAY
        return kind, [value for value, _ in items], max(tolerance for _, tolerance in items)
    if re.fullmatch(NUMBER, text):
        value, tolerance = number_and_tolerance(text)
        kind = ParameterType.PARAMETER_DOUBLE if '.' in text or 'π' in text \
            else ParameterType.PARAMETER_INTEGER
        return kind, value, tolerance
    return None


def documented_defaults(cell):
    """
    Return ``{preset or None: value cell}`` of a default cell.

    ``20.0 (`vrep`), 1.0`` gives ``{'vrep': '20.0', None: '1.0'}``; a plain value, with or
    without a note in parentheses, gives ``{None: value}``.
    """
    parts = re.split(r',\s*(?![^\[]*\])', cell) if re.search(r'\(`[^`]+`\),', cell) \
        else [cell]
    defaults = {}
    for part in parts:
        preset = re.fullmatch(r'(.+?)\s*\(`([^`]+)`\)', part.strip())
        if preset:
            defaults[preset.group(2)] = preset.group(1)
        else:
            defaults[None] = re.sub(r'\s*\([^()]*\)$', '', part.strip())
    return defaults


def documented_range(cell, name):
    """Return ``(low, high)`` as ``(value, tolerance)`` pairs, or None for no declared range."""
    cell = cell.strip()
    span = re.fullmatch(rf'({NUMBER})\s*–\s*({NUMBER})', cell)
    if span is None:
        span = re.fullmatch(rf'({NUMBER})\s*[<≤]\s*`?{re.escape(name)}`?\s*[<≤]\s*({NUMBER})',
                            cell)
    if span is None:
        return None
    return number_and_tolerance(span.group(1)), number_and_tolerance(span.group(2))


def documented_parameters(row):
    """Return the parameter names of a row (one or several, in backticks)."""
    names = re.findall(r'`([^`]+)`', row['parameter'])
    assert names, f'no parameter name in backticks in {row["parameter"]!r}'
    return names


# ---------------------------------------------------------------- building the nodes

def build_simulator(context, motor_model=None):
    """Return the simulator node, with ``motor_model`` when given."""
    overrides = [] if motor_model is None else [Parameter('motor_model', value=motor_model)]
    return SimulatorNode(context=context, parameter_overrides=overrides)


BUILDERS = {
    'simulator': build_simulator,
    'teleop_keyboard': lambda context: TeleopKeyboardNode(key_source=QueueKeySource(),
                                                          context=context),
    'speed_gui': lambda context: SpeedGuiNode(context=context),
    'profile_follower': lambda context: ProfileFollowerNode(context=context),
    'go_to_pose': lambda context: GoToPoseNode(context=context),
    'path_plotter': lambda context: PathPlotterNode(context=context),
}


@pytest.fixture(scope='module')
def tables():
    """Return the parameter tables of docs/reference.md."""
    return parameter_tables(REFERENCE.read_text(encoding='utf-8'))


def declared(node):
    """Return ``{name: (descriptor, value)}`` of the node's own parameters."""
    names = sorted(set(node.list_parameters([], 0).names) - RCLPY_PARAMETERS)
    descriptors = node.describe_parameters(names)
    return {name: (descriptor, node.get_parameter(name).value)
            for name, descriptor in zip(names, descriptors)}


def refused_when_set_to_itself(node, name):
    """Return whether ``ros2 param set`` of the parameter's current value is refused."""
    current = node.get_parameter(name)
    [result] = node.set_parameters([Parameter(name, current.type_, current.value)])
    return not result.successful


def value_mismatch(kind, value, tolerance, descriptor, actual):
    """Return why the declared (type, value) differs from the documented one, or None."""
    if descriptor.type != kind:
        return f'type {Parameter.Type(descriptor.type).name}, documented as ' \
               f'{Parameter.Type(kind).name}'
    if isinstance(value, list):
        if len(value) != len(actual) or any(
                abs(a - b) > tolerance for a, b in zip(actual, value)):
            return f'default {list(actual)!r}, documented {value!r}'
        return None
    if isinstance(value, float) and not isinstance(value, bool):
        return None if abs(actual - value) <= tolerance else \
            f'default {actual!r}, documented {value!r}'
    return None if actual == value else f'default {actual!r}, documented {value!r}'


def range_mismatch(descriptor, documented):
    """Return why the declared range differs from the documented one, or None."""
    ranges = list(descriptor.floating_point_range) + list(descriptor.integer_range)
    declared_range = (ranges[0].from_value, ranges[0].to_value) if ranges else None
    documented_ends = None if documented is None else tuple(end for end, _ in documented)
    if documented is None or declared_range is None:
        return None if documented_ends == declared_range else \
            f'range {declared_range}, documented {documented_ends}'
    if any(abs(end - value) > max(tolerance, 1e-12 * abs(value))
           for end, (value, tolerance) in zip(declared_range, documented)):
        return f'range {declared_range}, documented {documented_ends}'
    return None


def documented_presets(table):
    """Return the motor presets a table names (its motor_model choices, its defaults)."""
    presets = set()
    for _line, row in table['rows']:
        presets |= {preset for preset in documented_defaults(row['default']) if preset}
        if 'motor_model' in documented_parameters(row):
            presets |= set(re.findall(r'`([^`]+)`', row.get('range', '')))
    return sorted(presets)


def test_every_node_with_parameters_has_a_table(tables):
    """Each executable's section has a parameter table, and each table belongs to a node."""
    assert set(tables) == set(BUILDERS)


@pytest.mark.parametrize('executable', sorted(BUILDERS))
def test_the_table_lists_exactly_the_declared_parameters(ros_context, tables, executable):
    """Every declared parameter has a row, with its default, range and runtime behaviour."""
    table = tables[executable]
    rows = {}
    for line, row in table['rows']:
        for name in documented_parameters(row):
            assert name not in rows, f'{REFERENCE.name}:{line}: {executable} {name} twice'
            rows[name] = (line, row)
    node = BUILDERS[executable](ros_context)
    assert node.get_name() == table['node'], \
        f'{executable}: the node is {node.get_name()}, documented {table["node"]}'
    where = f'{executable} (node {node.get_name()})'
    parameters = declared(node)
    problems = [f'{where}: {name} is declared (default {parameters[name][1]!r}) but has no row'
                for name in sorted(set(parameters) - set(rows))]
    problems += [f'{REFERENCE.name}:{rows[name][0]}: {where}: {name} is documented but not '
                 'declared' for name in sorted(set(rows) - set(parameters))]
    for name in sorted(set(rows) & set(parameters)):
        line, row = rows[name]
        problems += [f'{REFERENCE.name}:{line}: {where} {name}: {problem}' for problem in
                     row_problems(executable, name, row, None, *parameters[name], node)]
    assert not problems, '\n'.join(problems)


def test_the_defaults_of_each_motor_preset(ros_context, tables):
    """A simulator figure documented per motor_model is that preset's default."""
    table = tables['simulator']
    presets = documented_presets(table)
    assert presets == ['custom', 'p3dx', 'vrep']
    problems = []
    for preset in presets:
        node = build_simulator(ros_context, preset)
        parameters = declared(node)
        for line, row in table['rows']:
            if len(documented_defaults(row['default'])) == 1:
                continue
            for name in documented_parameters(row):
                problems += [
                    f'{REFERENCE.name}:{line}: simulator motor_model {preset} {name}: {problem}'
                    for problem in row_problems('simulator', name, row, preset,
                                                *parameters[name], node)]
        node.destroy_node()
    assert not problems, '\n'.join(problems)


def row_problems(executable, name, row, preset, descriptor, actual, node):
    """Return what is wrong with one row against the declared parameter."""
    problems = []
    if not descriptor.description.strip():
        problems.append('declared without a description')
    defaults = documented_defaults(row['default'])
    model = node.get_parameter('motor_model').value if node.has_parameter('motor_model') \
        else None
    cell = defaults.get(model, defaults.get(None))
    described = DESCRIBED_DEFAULTS.get((executable, name))
    if preset is not None and name == 'motor_model':
        pass  # given to this node, not its default
    elif described is not None:
        words, meaning = described
        if row['default'] != words:
            problems.append(f'default cell {row["default"]!r}, this test knows {words!r}')
        elif actual != meaning():
            problems.append(f'default {actual!r}, documented {words!r} = {meaning()!r}')
    else:
        value = documented_value(cell)
        if value is None:
            problems.append(f'default cell {cell!r} is not a value this test reads')
        else:
            mismatch = value_mismatch(*value, descriptor, actual)
            if mismatch:
                problems.append(mismatch)
    mismatch = range_mismatch(descriptor, documented_range(row.get('range', ''), name))
    if mismatch:
        problems.append(mismatch)
    runtime = row.get('at runtime', '')
    refused = refused_when_set_to_itself(node, name)
    if runtime not in ('read-only', 'changeable'):
        problems.append(f'at runtime {runtime!r}: expected read-only or changeable')
    elif refused != (runtime == 'read-only'):
        problems.append(f'documented {runtime}, but a set is '
                        f'{"refused" if refused else "accepted"}')
    if descriptor.read_only and runtime != 'read-only':
        problems.append(f'declared read_only, documented {runtime!r}')
    return problems


COMPONENT_PAGES = {
    'simulator.md': 'simulator', 'teleop.md': 'teleop_keyboard',
    'profile_follower.md': 'profile_follower', 'path_plotter.md': 'path_plotter',
}
"""The pages whose own parameter tables (a shorter form of reference.md's) show a node's."""
LEADING_VALUE = re.compile(rf"\s*(true|false|''|`[^`]*`|\[[^\]]*\]|{NUMBER})(?=$|[\s,;(])")


def page_tables(text):
    """Return ``[(line number, {column: cell})]`` of every parameter table of a page."""
    rows, header = [], None
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.startswith('|'):
            header = None
        elif header is None:
            header = table_cells(line) if table_cells(line)[0] == 'parameter' else []
        elif header and not re.fullmatch(r'[|:\- ]+', line):
            rows.append((number, dict(zip(header, table_cells(line)))))
    return rows


@pytest.mark.parametrize('page', sorted(COMPONENT_PAGES))
def test_the_component_pages_show_declared_parameters_with_their_defaults(ros_context, page):
    """A component page's parameter rows name declared parameters, with their defaults."""
    executable = COMPONENT_PAGES[page]
    node = BUILDERS[executable](ros_context)
    parameters = declared(node)
    rows = page_tables((ROOT / 'docs' / page).read_text(encoding='utf-8'))
    assert rows, f'docs/{page}: no parameter table'
    problems = []
    for line, row in rows:
        for name in documented_parameters(row):
            here = f'docs/{page}:{line}: {executable} {name}'
            if name in RCLPY_PARAMETERS:
                continue
            if name not in parameters:
                problems.append(f'{here}: documented but not declared')
                continue
            leading = LEADING_VALUE.match(row['default'])
            if leading is None or re.search(r'\bwhen\b', row['default']):
                continue  # a default in words or by condition: reference.md's are checked
            mismatch = value_mismatch(*documented_value(leading.group(1)), *parameters[name])
            if mismatch:
                problems.append(f'{here}: {mismatch}')
    assert not problems, '\n'.join(problems)


def test_the_reader_takes_the_forms_the_tables_use():
    """The cell reader on the forms the header docstring lists, against hand values."""
    assert documented_value('π/2') == (ParameterType.PARAMETER_DOUBLE, math.pi / 2, 1e-12)
    assert documented_value('−3.0') == (ParameterType.PARAMETER_DOUBLE, -3.0, 0.05)
    assert documented_value('0') == (ParameterType.PARAMETER_INTEGER, 0.0, 0.5)
    assert documented_value('`vrep`') == (ParameterType.PARAMETER_STRING, 'vrep', 0.0)
    assert documented_value("''") == (ParameterType.PARAMETER_STRING, '', 0.0)
    kind, values, tolerance = documented_value('[40.0, 40.0, π/2]')
    assert kind == ParameterType.PARAMETER_DOUBLE_ARRAY
    assert values == [40.0, 40.0, math.pi / 2] and tolerance == 0.05
    assert documented_defaults('20.0 (`vrep`), 1.0') == {'vrep': '20.0', None: '1.0'}
    assert documented_defaults("'' (random)") == {None: "''"}
    assert documented_defaults('[0.0, 0.0, 0.0]') == {None: '[0.0, 0.0, 0.0]'}
    assert documented_range('0.001–1', 'x') == ((0.001, 0.0005), (1.0, 0.5))
    assert documented_range('0.1–10⁶', 'x') == ((0.1, 0.05), (1e6, 0.0))
    assert documented_range('0 < speed ≤ 1.2', 'speed') == ((0.0, 0.5), (1.2, 0.05))
    assert documented_range('−1000–1000', 'x') == ((-1000.0, 0.5), (1000.0, 0.5))
    assert documented_range('three finite numbers', 'x') is None
    assert table_cells(r'| `a` | limit of \|v\| |') == ['`a`', 'limit of |v|']


def test_the_reader_finds_each_sections_first_parameter_table():
    """Headings name the executable and node; a later table of the section is not read."""
    text = '\n'.join([
        '### `simulator` (node `p3dx_sim`)', '',
        '| parameter | default | range |', '|---|---|---|', '| `a`, `b` | 1.0 | 0–2 |', '',
        '| parameter | default | range |', '|---|---|---|', '| `c` | 1.0 | |', '',
        '### `speed_gui`', '', 'no table', '## Outputs', '| parameter | default |',
        '|---|---|', '| `d` | 2 |'])
    assert parameter_tables(text) == {'simulator': {'node': 'p3dx_sim', 'rows': [
        (5, {'parameter': '`a`, `b`', 'default': '1.0', 'range': '0–2'})]}}
