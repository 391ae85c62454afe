#!/usr/bin/env bash
# Run a command in a network namespace of its own, with only a loopback interface, when
# this user can make one (root, util-linux unshare, iproute2): no other ROS process on the
# machine, in any domain, can see the tests or be seen by them. Elsewhere it runs the
# command as it is, with the private ROS_DOMAIN_ID that the Makefile and conftest set.
if [ "$(id -u)" = 0 ] && command -v ip >/dev/null && unshare -n true 2>/dev/null; then
  exec unshare -n bash -c 'ip link set lo up && exec "$@"' bash "$@"
fi
echo "isolated.sh: no network namespace of its own here; sharing the machine's network" >&2
exec "$@"
