"""
The live window of path_plotter: the run's trajectory and error figures, redrawn as it goes.

A Qt (PyQt5) window with the two figures of ``p3dx_kinematics.plots`` side by side, a
toolbar each and a status line; it fits the screen it opens on. No rclpy here: path_plotter
hands it a snapshot function and a quit predicate.
"""

import math
import time

from p3dx_kinematics.plots.error_figure import ErrorPlot
from p3dx_kinematics.plots.figure_style import FIGURE_DPI, FIGURE_SIZE_IN, RENDER_LOCK
from p3dx_kinematics.plots.trajectory_figure import TrajectoryPlot


LIVE_PANE_SIZE_PX = (900, 760)
"""Size a live pane asks for (width, height); the window shrinks it to fit the screen."""
WINDOW_DECORATION_PX = (16, 48)
"""Room left on the screen for a window manager's frame and title bar (width, height)."""
LIVE_CHROME_PX = 70
"""Height [px] of a live window's toolbar and status line, beside the figures."""


def fitted_window_size(panes, available):
    """
    Return the (width, height) [px] of a live window of ``panes`` panes on the screen.

    ``available`` is the screen's free area (a QRect: without panels and docks) or None.
    The window asks for ``LIVE_PANE_SIZE_PX`` per pane, and takes less where the screen is
    smaller, decorations included: two panes on a 1366 x 768 laptop fit.
    """
    width, height = LIVE_PANE_SIZE_PX[0] * panes, LIVE_PANE_SIZE_PX[1]
    if available is None:
        return width, height
    return (min(width, available.width() - WINDOW_DECORATION_PX[0]),
            min(height, available.height() - WINDOW_DECORATION_PX[1]))


def live_figure_dpi(pane_width_px, pane_height_px):
    """
    Return the dpi at which a figure fills a live pane as the report-sized figure its page.

    The canvas keeps the figure's dpi and gives it the pane's pixels, so at a fixed dpi a
    smaller pane would cut the titles and crowd the labels: at this dpi the pane holds the
    8 x 6 in figure whole, with its text in proportion (60 dpi at the least).
    """
    return max(60.0, min(FIGURE_DPI, pane_width_px / FIGURE_SIZE_IN[0],
                         pane_height_px / FIGURE_SIZE_IN[1]))


class LiveWindow:
    """
    One Qt window of the run: trajectory and errors side by side, and a status line.

    The error pane is left out for teleop; the status line gives sim time, v and omega. The
    panes are redrawn by a timer from a snapshot.

    ``get_snapshot()`` returns the current RunRecording copy, or None when nothing changed;
    it is called in the Qt thread about ``redraw_rate_hz`` times a second. ``should_quit()``
    is polled at the same rate and closes the window when true (a signal, the end of the
    node). ``run_over()``, if given, says the run has ended: with ``hold`` the window then
    stays open (the status line says so) until the user closes it, else it closes. Build and
    run it in the main thread.

    Keeping it smooth with tens of thousands of points, without starving the ROS thread
    (both share the GIL): the artists are updated with ``set_data`` and blitted over a saved
    background, so ticks, labels and legend are drawn again only when the view has to grow
    (it grows with ``HEADROOM`` to spare), the title or legend changes, or every
    ``LAYOUT_PERIOD_S`` (when the constrained layout is recomputed too); and the next redraw
    waits at least as long as the last one took, so drawing takes at most about half of the
    time.
    """

    LAYOUT_PERIOD_S = 2.0
    HEADROOM = 0.3

    def __init__(self, get_snapshot, should_quit, with_error=True, with_goal=False,
                 redraw_rate_hz=10.0, title='path_plotter', run_over=None, hold=False,
                 on_hold=None):
        """
        Create the Qt application, the window, its canvases and the timer (not shown).

        ``on_hold()`` (optional) is called once when a finished run's window starts to hold,
        so that the terminal can say so too.
        """
        from matplotlib.backends.backend_qtagg import FigureCanvasQTAgg
        from PyQt5 import QtCore, QtWidgets

        self._app = QtWidgets.QApplication.instance() or QtWidgets.QApplication([title])
        self._get_snapshot = get_snapshot
        self._should_quit = should_quit
        self._run_over = run_over or (lambda: False)
        self.hold = bool(hold)
        self.holding = False
        self._on_hold = on_hold or (lambda: None)
        self._period_ms = max(1, int(round(1000.0 / redraw_rate_hz)))
        self.plots = [TrajectoryPlot()]
        if with_error:
            self.plots.append(ErrorPlot(with_goal=with_goal))
        self.window = QtWidgets.QMainWindow()
        self.window.setWindowTitle(title)
        panes = QtWidgets.QSplitter(QtCore.Qt.Horizontal)
        self.canvases = []
        self.toolbars = []
        for index, plot in enumerate(self.plots):
            canvas = FigureCanvasQTAgg(plot.figure)
            pane = QtWidgets.QWidget()
            column = QtWidgets.QVBoxLayout(pane)
            column.setContentsMargins(0, 0, 0, 0)
            toolbar = _following_toolbar(canvas, pane, self, index)
            column.addWidget(toolbar)
            column.addWidget(canvas)
            panes.addWidget(pane)
            self.toolbars.append(toolbar)
            self.canvases.append(canvas)
        self.window.setCentralWidget(panes)
        self.status = QtWidgets.QLabel('waiting for the first odom sample')
        self.window.statusBar().addWidget(self.status)
        screen = self._app.primaryScreen()
        available = screen.availableGeometry() if screen is not None else None
        width, height = fitted_window_size(len(self.plots), available)
        self.window.resize(width, height)
        if available is not None:
            self.window.move(available.topLeft())
        # The toolbar and the status line take about LIVE_CHROME_PX of the height.
        dpi = live_figure_dpi(width / len(self.plots), height - LIVE_CHROME_PX)
        for plot in self.plots:
            plot.figure.set_dpi(dpi)
        # Blitting: a full draw (ticks, labels, legend) only when the layout or the view
        # limits change; otherwise the saved background plus the dynamic artists.
        self._backgrounds = [None] * len(self.plots)
        for index, (plot, canvas) in enumerate(zip(self.plots, self.canvases)):
            for artist in plot.dynamic_artists:
                artist.set_animated(True)
            canvas.mpl_connect('draw_event', lambda _event, i=index: self._on_draw(i))
        self.redraw_count = 0
        self.full_redraw_count = 0
        self._last_layout = -math.inf
        self._layout_keys = None
        # After a zoom or pan with the toolbar the view stays where the user put it;
        # the toolbar's Home button makes it follow the data again.
        self.following = [True] * len(self.plots)
        self._timer = QtCore.QTimer()
        self._timer.setSingleShot(True)
        self._timer.timeout.connect(self._tick)

    def _tick(self):
        if self._should_quit() or (not self.hold and self._run_over()):
            self.window.close()
            self._app.quit()
            return
        if not self.holding and self._run_over():
            self.holding = True
            self.status.setText(self.status.text() + '   |   run over, results saved: '
                                'close this window to go on')
            self._on_hold()
        start = time.monotonic()
        snapshot = self._get_snapshot()
        if snapshot is not None:
            self._redraw(snapshot, start)
            if not self.holding:
                self.status.setText(status_line(snapshot))
        elapsed_ms = 1000.0 * (time.monotonic() - start)
        # Drawing holds the GIL: leave the ROS thread at least as much time as it took.
        self._timer.start(int(max(self._period_ms - elapsed_ms, elapsed_ms)))

    def _redraw(self, snapshot, start):
        with RENDER_LOCK:
            for plot in self.plots:
                plot.update(snapshot, rescale=False)
            layout_keys = tuple(plot.layout_key for plot in self.plots)
            relayout = (layout_keys != self._layout_keys
                        or start - self._last_layout > self.LAYOUT_PERIOD_S)
            full = (relayout or any(background is None for background in self._backgrounds)
                    or any(follow and plot.data_outside_view()
                           for plot, follow in zip(self.plots, self.following)))
            if full:
                for plot, canvas, follow in zip(self.plots, self.canvases, self.following):
                    if follow:
                        plot.rescale(headroom=self.HEADROOM)
                    plot.figure.set_layout_engine('constrained' if relayout else 'none')
                    canvas.draw()  # the draw_event handler keeps the new background
                self.full_redraw_count += 1
            else:
                for index, (plot, canvas) in enumerate(zip(self.plots, self.canvases)):
                    canvas.restore_region(self._backgrounds[index])
                    self._draw_dynamic(plot)
                    canvas.blit(plot.figure.bbox)
        if relayout:
            self._layout_keys = layout_keys
            self._last_layout = start
        self.redraw_count += 1

    def set_following(self, index, follow):
        """Let window ``index`` follow the data (True) or keep the user's view (False)."""
        self.following[index] = bool(follow)
        if follow:
            self._backgrounds[index] = None  # a full redraw, rescaled, on the next tick

    def _on_draw(self, index):
        """Keep the background of a full draw (any cause: ours, resize, toolbar zoom)."""
        plot, canvas = self.plots[index], self.canvases[index]
        self._backgrounds[index] = canvas.copy_from_bbox(plot.figure.bbox)
        self._draw_dynamic(plot)

    @staticmethod
    def _draw_dynamic(plot):
        for artist in plot.dynamic_artists:
            if artist.get_visible():
                plot.figure.draw_artist(artist)

    def run(self):
        """Show the window and run the Qt event loop until it closes or quit is asked."""
        self.window.show()
        self._timer.start(0)
        self._app.exec_()
        self._timer.stop()


def status_line(recording):
    """Return the live window's status text: sim time, v and omega of the last sample."""
    times = recording.sim.times_s
    if not len(times):
        return 'waiting for the first odom sample'
    v, omega = recording.sim_twists.at(times[-1:])[0]
    text = f'sim time {times[-1]:8.2f} s'
    if math.isfinite(v):
        text += f'    v {v:+.3f} m/s    omega {omega:+.3f} rad/s'
    return text


def _following_toolbar(canvas, window, live_window, index):
    """Return a matplotlib Qt toolbar whose zoom/pan freeze the view and Home follows again."""
    from matplotlib.backends.backend_qtagg import NavigationToolbar2QT

    class FollowingToolbar(NavigationToolbar2QT):
        def home(self, *args):
            live_window.set_following(index, True)

        def release_zoom(self, event):
            super().release_zoom(event)
            live_window.set_following(index, False)

        def release_pan(self, event):
            super().release_pan(event)
            live_window.set_following(index, False)

        def back(self, *args):
            super().back(*args)
            live_window.set_following(index, False)

        def forward(self, *args):
            super().forward(*args)
            live_window.set_following(index, False)

    return FollowingToolbar(canvas, window)
