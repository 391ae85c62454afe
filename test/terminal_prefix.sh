#!/bin/sh
# A launch prefix for the tests: run the command on the launch's own terminal (a tmux pane),
# as the default prefix 'xterm -e' runs it on a terminal of its own. launch gives the
# processes it starts no stdin, so teleop_keyboard would find no terminal otherwise.
exec "$@" </dev/tty >/dev/tty
