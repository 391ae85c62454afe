"""
Where the package's input files (``resources/``) and outputs (``results/``) live.

Works from a source checkout (including ``pip install -e .``) and from an installed package
(colcon install space or a venv), where the resources sit in ``share/p3dx_kinematics``.
"""

from pathlib import Path
import sys

PACKAGE_NAME = 'p3dx_kinematics'
_SOURCE_ROOT = Path(__file__).resolve().parent.parent


def source_checkout_root():
    """Return the repository root when running from a source checkout, else None."""
    if (_SOURCE_ROOT / 'package.xml').is_file() and (_SOURCE_ROOT / 'resources').is_dir():
        return _SOURCE_ROOT
    return None


def share_directory():
    """Return the installed ``share/p3dx_kinematics`` directory, or None if not installed."""
    try:
        from ament_index_python.packages import get_package_share_directory, \
            PackageNotFoundError
        try:
            return Path(get_package_share_directory(PACKAGE_NAME))
        except PackageNotFoundError:
            pass
    except ImportError:
        pass
    candidate = Path(sys.prefix) / 'share' / PACKAGE_NAME
    return candidate if candidate.is_dir() else None


def resources_directory():
    """Return the directory of the shipped input files (source checkout first)."""
    root = source_checkout_root()
    if root is not None:
        return root / 'resources'
    share = share_directory()
    return share / 'resources' if share is not None else Path('resources')


def default_results_directory():
    """Return the package's ``results/`` in a source checkout, else ``./results``."""
    root = source_checkout_root()
    return root / 'results' if root is not None else Path.cwd() / 'results'


def find_resource(name_or_path):
    """
    Resolve a bare file name in ``resources/``; anything with a directory part is a path.

    Returns a Path that may not exist; callers report a missing file themselves.
    """
    candidate = Path(name_or_path).expanduser()
    if candidate.parent == Path('.') and not candidate.is_file():
        return resources_directory() / candidate.name
    return candidate


def available_resources(suffix=''):
    """Return the sorted names of the shipped resource files ending in ``suffix``."""
    directory = resources_directory()
    if not directory.is_dir():
        return []
    return sorted(p.name for p in directory.iterdir() if p.is_file() and p.name.endswith(suffix))
