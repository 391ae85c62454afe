"""
Save the README's pictures of the hand-in artefacts: ``grab_handin_pictures.py RESULTS DOCS``.

Run by ``make docs`` after ``make report REPORT_RESULTS=RESULTS``: a frame of the go_to_pose
video (ffmpeg from the imageio-ffmpeg wheel, 30 s into the run) and the report's page with
point 4's equations (``pdftoppm`` from poppler-utils; without it that picture is left as it
is, and the script says so).
"""

from pathlib import Path
import shutil
import subprocess
import sys

import imageio_ffmpeg
import pypdf

FRAME_TIME_S = 30.0
PAGE_TEXT = 'The control law, with this run'
PAGE_RESOLUTION_DPI = 80


def main(argv):
    """Write both pictures into ``argv[2]``; return the exit code."""
    if len(argv) != 3:
        print('usage: grab_handin_pictures.py RESULTS DOCS', file=sys.stderr)
        return 2
    results, docs = Path(argv[1]), Path(argv[2])
    subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), '-loglevel', 'error', '-y',
                    '-ss', str(FRAME_TIME_S), '-i', str(results / 'go_to_pose/latest/run.mp4'),
                    '-frames:v', '1', str(docs / 'replay_go_to_pose_frame.png')], check=True)
    report = results / 'report' / 'report.pdf'
    pages = pypdf.PdfReader(report).pages
    number = next(index + 1 for index, page in enumerate(pages)
                  if PAGE_TEXT in page.extract_text())
    if shutil.which('pdftoppm') is None:
        print('grab_handin_pictures.py: no pdftoppm (apt install poppler-utils): '
              'docs/report_page.png left as it is', file=sys.stderr)
        return 0
    subprocess.run(['pdftoppm', '-png', '-singlefile', '-r', str(PAGE_RESOLUTION_DPI),
                    '-f', str(number), '-l', str(number), str(report),
                    str(docs / 'report_page')], check=True)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
