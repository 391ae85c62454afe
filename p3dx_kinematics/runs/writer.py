"""
The one file writer of the package: atomic PNG, CSV, JSON and text files in a folder.

Every file is written to a temporary file in the same folder, flushed to disk and then
renamed over the target (``os.replace``), so a reader never sees a half-written file and an
interrupted save leaves the previous version intact. The folder is created when missing.
A folder that cannot be created or written raises ``InputError`` naming the path;
``check_writable`` finds that out before a run. The data (CSV, JSON) of a run are written
by ``runs.run_folder.write_run_data`` without importing matplotlib, before its figures
(``plots.run_figures``); the reports and comparisons are written here too.
"""

import csv
import io
import json
import math
import os
from pathlib import Path
import tempfile

from p3dx_kinematics.errors import InputError


class ResultsWriter:
    """Write files atomically into one folder (the names are the caller's: runs.run_folder)."""

    def __init__(self, results_dir):
        """Write into ``results_dir`` (a path; created on the first write)."""
        self.results_dir = Path(results_dir).expanduser()

    def check_writable(self):
        """
        Return None if result files can be written into the folder, else why not (one line).

        It tries: the folder (and its parents) is created when missing, as the first save
        would do, and a probe file is written and removed, so that a folder the permission
        bits allow but the file system refuses (``/proc``, a read-only mount, root, to whom
        every mode bit says yes) is found at start-up, not after the run.
        """
        try:
            directory = self.ensure_directory()
            descriptor, probe = tempfile.mkstemp(dir=directory, prefix='.write_probe.',
                                                 suffix='.tmp')
            os.close(descriptor)
            os.unlink(probe)
        except InputError as error:
            return str(error)
        except OSError as error:
            return (f'results_dir {str(self.results_dir)!r} is not writable '
                    f'({error.strerror or error})')
        return None

    def ensure_directory(self):
        """Create the folder (and its parents) if missing; return its path."""
        try:
            self.results_dir.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise InputError(
                f'results_dir {str(self.results_dir)!r}: cannot create the folder '
                f'({error.strerror or error}); expected a writable folder path') from error
        if not self.results_dir.is_dir():
            raise InputError(f'results_dir {str(self.results_dir)!r} is not a folder')
        return self.results_dir

    def write_bytes(self, name, data):
        """Write ``data`` (bytes) atomically to ``name`` in the folder; return the path."""
        directory = self.ensure_directory()
        target = directory / name
        temp_path = None
        try:
            descriptor, temp_path = tempfile.mkstemp(dir=directory, prefix=f'.{name}.',
                                                     suffix='.tmp')
            with os.fdopen(descriptor, 'wb') as stream:
                stream.write(data)
                stream.flush()
                os.fsync(stream.fileno())
            os.chmod(temp_path, 0o644)
            os.replace(temp_path, target)
            temp_path = None
        except OSError as error:
            raise InputError(f'cannot write {str(target)!r} ({error.strerror or error}); '
                             'expected a writable results_dir') from error
        finally:
            if temp_path is not None:
                try:
                    os.unlink(temp_path)
                except OSError:
                    pass
        return target

    def write_text(self, name, text):
        """Write ``text`` (UTF-8) atomically to ``name``; return the path."""
        return self.write_bytes(name, text.encode('utf-8'))

    def write_json(self, name, data):
        """Write ``data`` as indented JSON (NaN and infinities become null); return the path."""
        text = json.dumps(_json_safe(data), indent=2, allow_nan=False) + '\n'
        return self.write_text(name, text)

    def write_csv(self, name, columns, rows):
        """Write a CSV with a header of ``columns`` and ``rows`` (floats; NaN as ``nan``)."""
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator='\n')
        writer.writerow(columns)
        writer.writerows(rows)
        return self.write_text(name, buffer.getvalue())

    def write_figure(self, name, figure, dpi=130):
        """Render a matplotlib figure as PNG at ``dpi`` and write it atomically."""
        buffer = io.BytesIO()
        figure.savefig(buffer, format='png', dpi=dpi)
        return self.write_bytes(name, buffer.getvalue())


def _json_safe(value):
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {str(k): _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if hasattr(value, 'tolist'):  # numpy arrays and scalars
        return _json_safe(value.tolist())
    return value
