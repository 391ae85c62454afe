"""Specification of the figures: artists follow the recording, PNGs have the report size."""

import math

from matplotlib.backends.backend_agg import FigureCanvasAgg
import matplotlib.image
import numpy as np
from p3dx_kinematics.gui.live_window import (
    fitted_window_size, LIVE_CHROME_PX, live_figure_dpi, LiveWindow, WINDOW_DECORATION_PX)
from p3dx_kinematics.plots import trajectory_figure as trajectory_module
from p3dx_kinematics.plots.error_figure import error_figure, ErrorPlot
from p3dx_kinematics.plots.figure_style import (
    event_key, FIGURE_DPI, figure_title, MAX_MARKED_EVENTS, time_label_groups)
from p3dx_kinematics.plots.run_figures import write_run_figures
from p3dx_kinematics.plots.trajectory_figure import trajectory_figure, TrajectoryPlot
from p3dx_kinematics.runs.recording import RunRecording
from p3dx_kinematics.runs.run_folder import write_run_data
from p3dx_kinematics.runs.writer import ResultsWriter
import pytest

EXPECTED_PNG_SHAPE = (780, 1040)  # 8 x 6 in at 130 dpi


def make_recording(scenario='go_to_pose', samples=200, with_goal=True):
    recording = RunRecording(scenario, title='goal [2.0, 1.0, 90 deg], k_rho=0.3')
    for t in np.linspace(0.0, 10.0, samples):
        recording.add_sim_pose(t, [0.2 * t, 0.1 * t + 0.01, 0.5 * t])
        recording.add_exact_pose(t, [0.2 * t, 0.1 * t, 0.5 * t])
    if with_goal:
        recording.set_goal([2.0, 1.0, math.pi / 2])
    return recording


def test_trajectory_plot_shows_both_paths_current_poses_start_and_goal():
    recording = make_recording()
    plot = TrajectoryPlot()
    plot.update(recording)
    np.testing.assert_allclose(plot.sim_line.get_xdata(), recording.sim.poses[:, 0])
    np.testing.assert_allclose(plot.exact_line.get_ydata(), recording.exact.poses[:, 1])
    assert plot.sim_line.get_linestyle() == '-'
    assert plot.exact_line.get_linestyle() == '--'
    assert plot.sim_line.get_color() != plot.exact_line.get_color()
    np.testing.assert_allclose(plot.sim_pose.get_xydata(), [recording.sim.poses[-1, :2]])
    np.testing.assert_allclose(plot.start_marker.get_xydata(), [recording.sim.poses[0, :2]])
    np.testing.assert_allclose(plot.goal_marker.get_xydata(), [[2.0, 1.0]])
    assert plot.sim_arrow.get_visible() and plot.goal_arrow.get_visible()
    np.testing.assert_allclose(plot.sim_arrow.U, [math.cos(recording.sim.poses[-1, 2])])
    assert plot.axes.get_xlabel() == 'x [m]' and plot.axes.get_ylabel() == 'y [m]'
    assert plot.axes.get_aspect() == 1.0
    assert 'Go to pose' in plot.axes.get_title() and 'k_rho=0.3' in plot.axes.get_title()
    labels = [text.get_text() for text in plot.figure.legends[0].get_texts()]
    assert len(labels) == 5 and 'goal' in labels and 'exact model (ideal_odom)' in labels
    x_low, x_high = plot.axes.get_xlim()
    assert x_low < 0.0 and x_high > 2.0


def test_titles_name_the_simulator_motor_model_when_the_recording_knows_it():
    recording = make_recording()
    assert 'motor model' not in figure_title(recording, 'trajectory')
    recording.set_simulator({'motor_model': 'p3dx', 'step_size_s': 0.02})
    title = figure_title(recording, 'trajectory')
    assert title.endswith('k_rho=0.3, simulator motor model p3dx')
    assert recording.copy().motor_model == recording.new_run().motor_model == 'p3dx'
    assert recording.metrics()['simulator'] == {'motor_model': 'p3dx', 'step_size_s': 0.02}


def test_update_reuses_the_same_artists():
    recording = make_recording(samples=10)
    plot = TrajectoryPlot()
    plot.update(recording)
    lines = list(plot.axes.lines)
    recording.add_sim_pose(20.0, [5.0, 5.0, 0.0])
    plot.update(recording)
    assert list(plot.axes.lines) == lines
    assert plot.sim_line.get_xdata()[-1] == 5.0


def test_error_plot_has_a_goal_panel_only_with_a_goal():
    with_goal = ErrorPlot(with_goal=True)
    with_goal.update(make_recording())
    assert [ax.get_ylabel() for ax in with_goal.axes] == [
        'position error [m]', 'heading error [deg]', 'distance to goal [m]']
    assert with_goal.axes[-1].get_xlabel() == 'simulation time [s]'
    np.testing.assert_allclose(with_goal.position_line.get_ydata(), 0.01, atol=1e-12)
    assert 'final 0.010 m' in with_goal.summary.get_text()
    without = ErrorPlot()
    without.update(make_recording(scenario='profile', with_goal=False))
    assert len(without.axes) == 2


def test_an_empty_recording_shows_nothing_and_then_the_first_sample():
    recording = RunRecording('teleop')
    trajectory, error = TrajectoryPlot(), ErrorPlot()
    trajectory.update(recording)
    error.update(recording)
    for line in (trajectory.sim_line, trajectory.exact_line, trajectory.start_marker,
                 trajectory.goal_marker, error.position_line, error.heading_line):
        assert len(line.get_xdata()) == 0
    assert not any(arrow.get_visible() for arrow in
                   (trajectory.sim_arrow, trajectory.exact_arrow, trajectory.goal_arrow))
    assert not trajectory.figure.legends and not error.summary.get_visible()
    assert not trajectory.data_outside_view() and not error.data_outside_view()
    # The same artists then show the first sample.
    recording.add_sim_pose(0.0, [1.0, 2.0, 0.0])
    trajectory.update(recording)
    np.testing.assert_allclose(trajectory.start_marker.get_xydata(), [[1.0, 2.0]])
    np.testing.assert_allclose(trajectory.sim_pose.get_xydata(), [[1.0, 2.0]])
    assert trajectory.sim_arrow.get_visible() and not trajectory.exact_arrow.get_visible()


def test_pngs_are_valid_images_of_the_report_size(tmp_path):
    recording = make_recording()
    writer = ResultsWriter(tmp_path)
    paths = {**write_run_data(tmp_path, recording), **write_run_figures(writer, recording)}
    assert set(paths) == {'trajectory_png', 'error_png', 'controller_png', 'trajectory_csv',
                          'metrics_json'}
    for key in ('trajectory_png', 'error_png'):
        image = matplotlib.image.imread(paths[key])
        assert image.shape[:2] == EXPECTED_PNG_SHAPE
        assert image.std() > 0.01  # not blank
    assert 'error_png' not in write_run_figures(
        ResultsWriter(tmp_path / 't'), make_recording('teleop', with_goal=False),
        error_plot=False)


def test_view_grows_only_when_data_leaves_it():
    recording = make_recording(samples=50)
    for plot in (TrajectoryPlot(), ErrorPlot(with_goal=True)):
        plot.update(recording)
        assert not plot.data_outside_view()
        bigger = recording.copy()
        bigger.add_sim_pose(30.0, [40.0, -40.0, 0.0])
        bigger.add_exact_pose(30.0, [40.0, -40.0, 0.0])
        plot.update(bigger, rescale=False)
        assert plot.data_outside_view()
        plot.rescale(headroom=0.3)
        assert not plot.data_outside_view()


def test_live_window_blits_offscreen_and_quits():
    recording = make_recording(samples=2000)
    ticks = []

    def snapshot():
        ticks.append(1)
        return recording if len(ticks) < 4 else None

    window = LiveWindow(snapshot, lambda: len(ticks) >= 5, with_error=True,
                        with_goal=True, redraw_rate_hz=50.0)
    # No periodic re-layout during this test, however slow the machine: that one is
    # specified below with explicit times.
    window.LAYOUT_PERIOD_S = math.inf
    window.run()
    assert len(ticks) == 5  # it quits at the first poll after the fifth snapshot
    assert window.redraw_count == 3
    assert window.full_redraw_count == 1  # then only the dynamic artists, blitted
    np.testing.assert_allclose(window.plots[0].sim_line.get_xdata()[-1], 2.0)


def test_live_window_lays_out_again_only_after_the_layout_period():
    recording = make_recording(samples=100)
    window = LiveWindow(lambda: None, lambda: True, with_error=True, with_goal=True)
    period = window.LAYOUT_PERIOD_S
    # Redraw times [s] on the caller's clock: the first redraw lays out, the next ones within
    # the period blit, the first one past it lays out (and draws in full) again.
    for start, full_count in ((100.0, 1), (100.5, 1), (100.0 + period, 1),
                              (100.0 + period + 0.01, 2), (100.0 + 1.5 * period, 2)):
        window._redraw(recording, start)
        assert window.full_redraw_count == full_count, start
    assert window.redraw_count == 5


def test_live_window_keeps_the_users_view_until_home():
    recording = make_recording(samples=100)
    window = LiveWindow(lambda: None, lambda: True, with_error=False)
    window._redraw(recording, 10.0)  # redraw times [s] well within the layout period
    assert window.full_redraw_count == 1
    trajectory = window.plots[0]
    window.toolbars[0].back()  # any toolbar navigation: the user takes over the view
    assert window.following == [False]
    limits = trajectory.axes.get_xlim()
    far = recording.copy()
    far.add_sim_pose(50.0, [100.0, 100.0, 0.0])
    window._redraw(far, 10.1)
    assert window.full_redraw_count == 1 and trajectory.axes.get_xlim() == limits
    window.toolbars[0].home()  # follow the data again
    window._redraw(far, 10.2)
    assert window.full_redraw_count == 2 and trajectory.axes.get_xlim()[1] > 100.0


def test_repeated_rescale_and_draw_keeps_the_view_stable():
    # The heading arrows have a fixed size in inches: they must not feed the data limits.
    plot = TrajectoryPlot()
    canvas = FigureCanvasAgg(plot.figure)
    plot.update(make_recording(samples=50), rescale=False)
    views = []
    for _ in range(4):
        plot.rescale(headroom=0.3)
        canvas.draw()
        views.append(plot.axes.get_xlim() + plot.axes.get_ylim())
    np.testing.assert_allclose(views[-1], views[1], rtol=1e-9)


def test_the_trajectory_legend_works_without_outside_placement(monkeypatch, tmp_path):
    # matplotlib < 3.7 (Ubuntu 24.04's apt package) has no loc='outside ...'.
    monkeypatch.setattr(trajectory_module, 'OUTSIDE_LEGEND_SUPPORTED', False)
    figure = trajectory_figure(make_recording(with_goal=True))
    assert not figure.legends and figure.axes[0].get_legend() is not None
    figure.savefig(tmp_path / 'inside.png')


def test_live_window_holds_after_the_run_until_closed_and_shows_the_status():
    from PyQt5 import QtCore
    recording = make_recording(samples=50)
    recording.sim_twists.add(recording.sim.times_s[-1], 0.25, -0.5)
    polls = []

    def run_over():
        polls.append(1)
        return len(polls) >= 3

    window = LiveWindow(lambda: recording, lambda: False, with_error=True,
                        run_over=run_over, hold=True, redraw_rate_hz=50.0)
    # The user closes the window once it holds (or after 200 looks): that ends run().
    looks = []

    def user():
        looks.append(1)
        if window.holding and len(polls) == 3 or len(looks) > 200:
            window.window.close()
            window._app.quit()
    closer = QtCore.QTimer()
    closer.timeout.connect(user)
    closer.start(50)
    window.run()
    closer.stop()
    assert window.holding and len(polls) == 3  # no more polls once held
    status = window.status.text()
    assert 'sim time    10.00 s' in status and 'v +0.250 m/s' in status
    assert 'omega -0.500 rad/s' in status and 'run over' in status


def test_time_marks_where_the_robot_stood_share_one_label_with_their_span():
    # Stands at the origin for marks 5, 10 and 15 s, then drives 2 m along x by 20 and 25 s.
    poses = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.01, 0.0, 2.0],
                      [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]])
    groups = time_label_groups(np.array([5.0, 10.0, 15.0, 20.0, 25.0]),
                               np.arange(5), poses)
    assert groups == [(5.0, 15.0, 0), (20.0, 20.0, 3), (25.0, 25.0, 4)]


def test_time_marks_apart_keep_their_own_labels():
    poses = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]])
    assert time_label_groups(np.array([1.0, 2.0, 3.0]), np.arange(3), poses) == [
        (1.0, 1.0, 0), (2.0, 2.0, 1), (3.0, 3.0, 2)]


def _error_peak_recording(peak_s):
    """Return a go_to_pose run whose robot strays 0.1 m from the exact one at ``peak_s``."""
    recording = RunRecording('go_to_pose')
    for t in np.linspace(0.0, 10.0, 201):
        offset = 0.1 * math.exp(-(t - peak_s) ** 2)
        recording.add_sim_pose(t, [0.2 * t, offset, 0.0])
        recording.add_exact_pose(t, [0.2 * t, 0.0, 0.0])
    recording.set_goal([2.0, 0.0, 0.0])
    return recording


def test_the_error_figures_statistics_box_never_covers_the_largest_error():
    for peak_s in (0.5, 5.0, 9.5):  # the largest error early, in the middle, at the end
        figure = error_figure(_error_peak_recording(peak_s))
        canvas = FigureCanvasAgg(figure)
        canvas.draw()
        axes = figure.axes[0]
        box = axes.texts[0].get_bbox_patch().get_window_extent(canvas.get_renderer())
        line = axes.lines[0]
        peak = int(np.nanargmax(line.get_ydata()))
        x, y = axes.transData.transform((line.get_xdata()[peak], line.get_ydata()[peak]))
        assert not (box.x0 <= x <= box.x1 and box.y0 <= y <= box.y1), peak_s
        # and the whole curve stays under the box
        top = axes.transData.transform((0.0, np.nanmax(line.get_ydata())))[1]
        assert top < box.y0


def test_the_controller_figure_says_when_alpha_and_beta_are_the_reversed_robots():
    from p3dx_kinematics.plots.controller_figure import controller_figure

    for v_cmd, note in ((-0.5, 'reversed robot'), (0.5, '')):
        recording = make_recording()
        for t in recording.sim.times_s:
            recording.wheel_commands.add(t, v_cmd / 0.0975, v_cmd / 0.0975)
        angles = controller_figure(recording).axes[1]
        assert (note in angles.get_title(loc='left')) and bool(note) == bool(
            angles.get_title(loc='left'))


def numbered_marks(plot):
    """Return the event numbers a trajectory plot draws on the path."""
    return [label.get_text() for label in plot._labels if label.get_text().isdigit()]


def test_up_to_twenty_events_are_numbered_on_the_figures_more_are_only_counted():
    few, many = make_recording(), make_recording()
    few.add_events([(1.0, 'first'), (4.0, 'second'), (7.0, 'third')])
    many.add_events([(0.02 * k, f'segment {k}') for k in range(MAX_MARKED_EVENTS + 1)])
    trajectory, errors = TrajectoryPlot(), ErrorPlot()
    trajectory.update(few)
    errors.update(few)
    assert numbered_marks(trajectory) == ['1', '2', '3']
    assert len(errors._event_artists) == 3 * len(errors.axes) + 3  # lines and numbers
    key = event_key(few.events, 0.0)
    assert key.splitlines() == ['1  first (t = 1 s)', '2  second (t = 4 s)',
                                '3  third (t = 7 s)']
    trajectory.update(many)
    errors.update(many)
    assert numbered_marks(trajectory) == [] and errors._event_artists == []
    assert event_key(many.events, 0.0).startswith(
        f'{MAX_MARKED_EVENTS + 1} events: too many to mark')


def test_the_live_window_fits_a_1366_by_768_laptop_screen_and_scales_its_figures():
    from PyQt5.QtCore import QRect

    laptop = QRect(0, 0, 1366, 768 - 40)  # the screen without a 40 px panel
    width, height = fitted_window_size(2, laptop)
    decoration_w, decoration_h = WINDOW_DECORATION_PX
    assert width + decoration_w <= 1366 and height + decoration_h <= 728
    # On a large screen it keeps the size it asks for; without a screen too.
    assert fitted_window_size(2, QRect(0, 0, 2560, 1440)) == (1800, 760)
    assert fitted_window_size(1, None) == (900, 760)
    # A smaller pane draws the figure at a lower dpi: the 8 x 6 in figure whole, in it.
    dpi = live_figure_dpi(width / 2, height - LIVE_CHROME_PX)
    assert dpi * 8.0 <= width / 2 and dpi * 6.0 <= height - LIVE_CHROME_PX
    assert live_figure_dpi(900, 760 - LIVE_CHROME_PX) == pytest.approx(112.5)
    assert live_figure_dpi(4000, 3000) == FIGURE_DPI
    # The figures of docs/path_plotter.md: a 1366 x 768 screen without panels.
    bare = fitted_window_size(2, QRect(0, 0, 1366, 768))
    assert bare == (1350, 720)
    assert round(live_figure_dpi(bare[0] / 2, bare[1] - LIVE_CHROME_PX)) == 84


def test_the_live_window_opens_within_the_screen_it_is_on(qt_app):
    window = LiveWindow(lambda: None, lambda: True, with_error=True)
    available = qt_app.primaryScreen().availableGeometry()
    assert available.contains(window.window.geometry())
    pane_width = window.window.width() / 2
    assert window.plots[0].figure.dpi == pytest.approx(live_figure_dpi(
        pane_width, window.window.height() - LIVE_CHROME_PX))
    window.run()
