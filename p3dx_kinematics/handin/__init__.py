"""
Hand-in artefacts made from saved run folders: video, report, comparison.

Everything here reads run folders only (the trajectory CSV and the metrics JSON that
path_plotter writes) and writes MP4, PDF, Markdown and PNG files. No rclpy: it runs on any
saved run, on any machine.
"""
