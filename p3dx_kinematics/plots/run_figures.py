"""
The figures of a run folder, written as PNG files: trajectory, error and controller.

``write_run_figures`` comes after the run's data files (``runs.run_folder.write_run_data``): it
imports matplotlib and renders for a second or so, which a user in a hurry to stop may
interrupt without losing the CSV and the JSON.
"""

from p3dx_kinematics.plots.controller_figure import controller_figure
from p3dx_kinematics.plots.error_figure import error_figure
from p3dx_kinematics.plots.figure_style import RENDER_LOCK
from p3dx_kinematics.plots.trajectory_figure import trajectory_figure
from p3dx_kinematics.runs.run_folder import figure_name


def write_run_figures(writer, recording, error_plot=True):
    """
    Write ``<scenario>_trajectory.png`` (and ``_error.png``) with ``writer``; return the paths.

    ``writer`` is the run folder's ResultsWriter, ``recording`` its RunRecording;
    ``error_plot`` false (teleop) skips the error figure. A run with a goal and an exact
    stream (go_to_pose and its ideal twin) also gets ``<scenario>_controller.png``.
    """
    scenario = recording.scenario
    paths = {}
    with RENDER_LOCK:
        paths['trajectory_png'] = writer.write_figure(
            figure_name(scenario, 'trajectory'), trajectory_figure(recording))
        if error_plot:
            paths['error_png'] = writer.write_figure(
                figure_name(scenario, 'error'), error_figure(recording))
        if recording.goal is not None and recording.has_exact:
            paths['controller_png'] = writer.write_figure(
                figure_name(scenario, 'controller'), controller_figure(recording))
    return paths
