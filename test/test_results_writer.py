"""Specification of the results writer: atomic files, created folder, clear errors."""

import csv
import json
import math
import os

from p3dx_kinematics.errors import InputError
from p3dx_kinematics.runs.writer import ResultsWriter
import pytest


def test_missing_folder_is_created_and_no_temporary_file_is_left(tmp_path):
    writer = ResultsWriter(tmp_path / 'a' / 'b')
    assert writer.check_writable() is None
    path = writer.write_text('x_metrics.json', '{}')
    assert path == tmp_path / 'a' / 'b' / 'x_metrics.json'
    assert path.read_text() == '{}'
    assert sorted(p.name for p in path.parent.iterdir()) == ['x_metrics.json']


def test_json_turns_nan_into_null_and_keeps_numbers(tmp_path):
    writer = ResultsWriter(tmp_path)
    path = writer.write_json('m.json', {'a': math.nan, 'b': [1.5, math.inf], 'c': 'x'})
    assert json.loads(path.read_text()) == {'a': None, 'b': [1.5, None], 'c': 'x'}


def test_csv_has_header_and_nan_cells(tmp_path):
    path = ResultsWriter(tmp_path).write_csv('t.csv', ['t_s', 'v'], [[0.0, 1.25], [0.1, math.nan]])
    with open(path, newline='') as stream:
        rows = list(csv.reader(stream))
    assert rows == [['t_s', 'v'], ['0.0', '1.25'], ['0.1', 'nan']]


def test_folder_under_a_regular_file_is_reported_with_its_path(tmp_path):
    blocker = tmp_path / 'not_a_folder'
    blocker.write_text('x')
    writer = ResultsWriter(blocker / 'results')
    problem = writer.check_writable()
    assert problem is not None and str(blocker / 'results') in problem
    with pytest.raises(InputError) as error:
        writer.write_text('a.csv', 'x')
    assert str(blocker / 'results') in str(error.value)


def test_failed_rename_keeps_the_previous_file_and_removes_the_temporary(tmp_path, monkeypatch):
    writer = ResultsWriter(tmp_path)
    path = writer.write_text('r.csv', 'old complete content')

    def broken_replace(source, target):
        raise OSError(28, 'No space left on device')

    monkeypatch.setattr(os, 'replace', broken_replace)
    with pytest.raises(InputError) as error:
        writer.write_text('r.csv', 'new')
    assert str(path) in str(error.value)
    assert path.read_text() == 'old complete content'
    assert [p.name for p in tmp_path.iterdir()] == ['r.csv']
