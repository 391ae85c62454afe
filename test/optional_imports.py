"""
The test-only readers that are pip packages without a rosdep key on Ubuntu 24.04.

A test that needs one calls its function, which skips the test, saying why and how to get
it, where the package is missing (``colcon test`` on a ROS install from rosdep alone); the
rest of the suite runs.
"""

import pytest


def pypdf():
    """Return the pypdf module (reads the report's PDF back), or skip the test."""
    return pytest.importorskip(
        'pypdf', reason='reads the PDF back: pip install pypdf (requirements.txt; rosdep '
                        'has no python3-pypdf for Ubuntu 24.04)')


def imageio_ffmpeg():
    """Return the imageio_ffmpeg module (decodes the videos' frames), or skip the test."""
    return pytest.importorskip(
        'imageio_ffmpeg', reason='decodes the videos: pip install imageio-ffmpeg '
                                 '(requirements.txt; rosdep has no key for it)')
