"""
What the package's launch files share (imported by ``launch/*.launch.py`` only).

The product needs no ``launch`` package: only a launch file imports this module.
"""

from launch.actions import EmitEvent, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown


def end_launch_with(scenario_node):
    """
    Return the handler that ends the launch when ``scenario_node`` ends.

    A clean exit (code 0) shuts the launch down, so the simulator and path_plotter get
    SIGINT and ``ros2 launch`` returns 0. Any other code is raised as an error in the
    launch, which then shuts down and returns 1 (launch's own failure code; the node's
    code is in the error line).
    """
    def on_exit(event, _context):
        if event.returncode != 0:
            raise RuntimeError(f'{event.action.name} exited with code {event.returncode}: '
                               'ending the launch')
        return [EmitEvent(event=Shutdown(reason=f'{event.action.name} finished'))]
    return RegisterEventHandler(OnProcessExit(target_action=scenario_node, on_exit=on_exit))
