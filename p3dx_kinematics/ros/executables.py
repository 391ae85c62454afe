"""
The entry points of the package's ROS executables: the signal latch first, then the rest.

``setup.py`` points each console script here. Its first act, before rclpy, numpy or Qt
load (about 0.3 s), is to install the process's ``SignalLatch``, so that a Ctrl-C during
those imports is a request like any other, never a KeyboardInterrupt traceback and exit
code -2: the executable then says so in one line and exits as it would right after
start-up (0 for the nodes that run until stopped, 128 + the signal for the others),
having started nothing. Once ``main()`` has returned, the signals are ignored: the exit
code is decided, and Python's finalization (which restores the default handlers while
rclpy's objects are torn down) cannot be cut short into an exit code -2.
"""

import importlib
import signal

from p3dx_kinematics.ros.signal_latch import say, SignalLatch


MAIN_MODULES = {
    'simulator': 'p3dx_sim.ros.simulator_node',
    'path_plotter': 'p3dx_kinematics.nodes.path_plotter',
    'speed_gui': 'p3dx_kinematics.nodes.speed_gui',
    'teleop_keyboard': 'p3dx_kinematics.nodes.teleop_keyboard',
    'profile_follower': 'p3dx_kinematics.nodes.profile_follower',
    'go_to_pose': 'p3dx_kinematics.nodes.go_to_pose',
    'p3dx_demo': 'p3dx_kinematics.apps.p3dx_demo',
    'p3dx_ctl': 'p3dx_kinematics.apps.p3dx_ctl',
}
"""The module whose ``main()`` each executable runs."""
RUN_UNTIL_STOPPED = ('simulator', 'path_plotter', 'speed_gui')
"""The executables that exit 0 when a signal stops them (the others: 128 + the signal)."""


def _run(program):
    latch = SignalLatch.obtain()[0]
    try:
        main = importlib.import_module(MAIN_MODULES[program]).main
        if latch.stop_requested:
            say(f'{program}: {signal.Signals(latch.received).name} during start-up: nothing '
                'was started')
            return 0 if program in RUN_UNTIL_STOPPED else latch.exit_code
        return main()
    finally:
        # Only the exit is left. Python's finalization puts the default handlers back, and
        # a signal then would kill the process (exit -2) while rclpy's objects go away;
        # ignored ones it leaves alone (blocking would hold in one thread only).
        for number in SignalLatch.SIGNALS:
            signal.signal(number, signal.SIG_IGN)


def simulator():
    """Run the ``simulator`` executable."""
    return _run('simulator')


def path_plotter():
    """Run the ``path_plotter`` executable."""
    return _run('path_plotter')


def speed_gui():
    """Run the ``speed_gui`` executable."""
    return _run('speed_gui')


def teleop_keyboard():
    """Run the ``teleop_keyboard`` executable."""
    return _run('teleop_keyboard')


def profile_follower():
    """Run the ``profile_follower`` executable."""
    return _run('profile_follower')


def go_to_pose():
    """Run the ``go_to_pose`` executable."""
    return _run('go_to_pose')


def p3dx_demo():
    """Run the ``p3dx_demo`` executable."""
    return _run('p3dx_demo')


def p3dx_ctl():
    """Run the ``p3dx_ctl`` executable."""
    return _run('p3dx_ctl')
