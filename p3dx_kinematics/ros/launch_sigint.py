"""
Ctrl-C never leaves ``ros2 launch`` waiting for ever: no KeyboardInterrupt in its event loop.

Upstream launch (Jazzy) reads SIGINT from ``signal.set_wakeup_fd`` in its asyncio event loop
and shuts the launch down. Python's own SIGINT handler stays installed beside it, so the
same Ctrl-C also raises KeyboardInterrupt wherever launch's main thread happens to be.
Launch catches and ignores it, but raised inside asyncio's own code (a callback taken from
the ready queue and not yet run, a task step half done) it drops that callback: a task is
never woken again, a timer never cancelled. The launch then waits after its processes have
ended ("process has finished cleanly" for each, then nothing; path_plotter's 180 s SIGTERM
timer, or nothing at all, still pending). That happened once in a CI run (the teleop launch,
one Ctrl-C at its start); SIGINTs repeated every 2 ms, as a user's hammered Ctrl-C but
denser, hung 8 launches of 10.

``guard_sigint_in_event_loop`` installs, in the launch process, a SIGINT handler that does
nothing while an asyncio event loop runs in the main thread (launch has the signal from its
wakeup file descriptor all the same: Python writes it for any handler) and calls the handler
it replaced otherwise: before the loop starts and after it ends, Ctrl-C is what it was.
"""

import asyncio
import signal
import threading


def guard_sigint_in_event_loop():
    """
    Install the guard in this process; return whether it is installed (now or before).

    Only from the main thread (Python's rule for signal handlers); a SIGINT that is ignored
    (``SIG_IGN``, a process started in the background) or left to the system default is
    left as it is: there is no Python handler to guard.
    """
    if threading.current_thread() is not threading.main_thread():
        return False
    replaced = signal.getsignal(signal.SIGINT)
    if isinstance(replaced, _SigintGuard):
        return True
    if not callable(replaced):
        return False
    signal.signal(signal.SIGINT, _SigintGuard(replaced))
    return True


class _SigintGuard:
    """A SIGINT handler: nothing inside a running event loop, ``replaced`` outside one."""

    def __init__(self, replaced):
        self.replaced = replaced

    def __call__(self, signum, frame):
        if _event_loop_running():
            return
        self.replaced(signum, frame)


def _event_loop_running():
    """Return whether an asyncio event loop runs in this (the main) thread now."""
    try:
        asyncio.get_running_loop()
    except RuntimeError:
        return False
    return True
