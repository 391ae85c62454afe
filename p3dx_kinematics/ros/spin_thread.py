"""
An executor spun in a thread of its own while the main thread runs Qt: ``SpinThread``.

Used where a window must have the main thread: speed_gui's, path_plotter's live window,
``p3dx_demo``'s scenarios. It spins as ``run_node`` does (``ros.process.spin_in_slices``):
in slices of ``SPIN_SLICE_S``, so that a stop request is seen within that time.
"""

import threading

from p3dx_kinematics.ros.process import spin_in_slices
from rclpy.executors import ExternalShutdownException


class SpinThread:
    """
    Spin ``executor`` in a daemon thread until ``stop()``, ``should_stop()`` or shutdown.

    ``should_stop`` (optional) is called in that thread between two slices. ``error`` is
    the exception that ended the spinning, or None. As a context manager it starts on entry
    and stops on exit, where it raises that exception (``ros.process.run_node`` then treats
    an ``InputError`` as in its own spin loop).
    """

    def __init__(self, executor, should_stop=None, name='rclpy_spin'):
        """Prepare to spin ``executor`` in the thread ``name``."""
        self.executor = executor
        self.error = None
        self._should_stop = should_stop
        self._stop_requested = threading.Event()
        self._thread = threading.Thread(target=self._spin, name=name, daemon=True)

    def start(self):
        """Start spinning; return self."""
        self._thread.start()
        return self

    @property
    def running(self):
        """Return whether the thread is still spinning."""
        return self._thread.is_alive()

    def stop(self):
        """Ask the thread to end after its current slice, and wait until it has."""
        self._stop_requested.set()
        self._thread.join()

    def join(self, timeout_s):
        """Wait up to ``timeout_s`` [s] for the thread to end by itself."""
        self._thread.join(timeout_s)

    def _stopping(self):
        return self._stop_requested.is_set() or (
            self._should_stop is not None and self._should_stop())

    def _spin(self):
        try:
            spin_in_slices(self.executor, self._stopping)
        except ExternalShutdownException:
            pass
        except Exception as error:  # noqa: B902 - handed to the main thread
            self.error = error

    def __enter__(self):
        """Start spinning; return self."""
        return self.start()

    def __exit__(self, exc_type, _exc, _traceback):
        """Stop spinning; raise the exception that ended it, if any and none is on its way."""
        self.stop()
        if exc_type is None and self.error is not None:
            raise self.error
        return False
