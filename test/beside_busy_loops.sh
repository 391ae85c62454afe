#!/usr/bin/env bash
# Run a command beside N busy loops (one per core of a 2-core machine: `make test-load`),
# as on a machine that other work keeps busy. The loops end with the command, whichever
# way it ends (its exit, Ctrl-C, a kill of this script); the command's exit code is kept.
#   usage: beside_busy_loops.sh N COMMAND...
set -u
count=${1:?usage: beside_busy_loops.sh N COMMAND...}
shift
loops=()
stop_loops() {
  if [ ${#loops[@]} -gt 0 ]; then
    kill "${loops[@]}" 2>/dev/null
    wait "${loops[@]}" 2>/dev/null  # gone, not only signalled, when this script ends
  fi
  loops=()
}
trap stop_loops EXIT
trap 'stop_loops; exit 130' INT
trap 'stop_loops; exit 143' TERM
trap 'stop_loops; exit 129' HUP
for _ in $(seq "$count"); do
  (exec yes) > /dev/null &
  loops+=($!)
done
echo "beside_busy_loops.sh: $count busy loop(s) running (pids ${loops[*]})" >&2
"$@"
