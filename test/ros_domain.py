"""
The suite's ROS domain: one that no DDS participant on this machine is using.

A DDS participant of domain d binds UDP ports from the RTPS default port mapping (RTPS 2.x,
section 9.6.1.1: port base 7400, domain gain 250): its discovery and data unicast ports
7400 + 250 d + 10 + 2 i and + 11 + 2 i for participant i, the multicast ones at + 0 and
+ 1. Fast DDS and Cyclone DDS both keep that mapping, so a domain whose port block has a
bound socket in this network namespace (``/proc/net/udp``, ``/proc/net/udp6``) is in
use: a simulator left running in the user's terminal, another test run, a robot.
"""

import random

RTPS_PORT_BASE = 7400
RTPS_DOMAIN_GAIN = 250
SUITE_DOMAINS = range(1, 102)
"""The domains the suite picks from: 1-101, never 0 (every unconfigured ROS user's)."""
UDP_TABLES = ('/proc/net/udp', '/proc/net/udp6')


def bound_udp_ports(tables=UDP_TABLES):
    """Return the local UDP ports bound in this network namespace (missing tables: none)."""
    ports = set()
    for table in tables:
        try:
            with open(table) as stream:
                lines = stream.read().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            fields = line.split()
            if len(fields) > 1 and ':' in fields[1]:
                ports.add(int(fields[1].rsplit(':', 1)[1], 16))
    return ports


def domain_of_port(port):
    """Return the ROS domain whose RTPS port block holds ``port``, or None below the base."""
    if port < RTPS_PORT_BASE:
        return None
    return (port - RTPS_PORT_BASE) // RTPS_DOMAIN_GAIN


def busy_domains(ports):
    """Return the domains that some bound port of ``ports`` belongs to."""
    return {domain_of_port(port) for port in ports} - {None}


def choose_domain(ports, avoid=(), rng=None):
    """
    Return a random domain of SUITE_DOMAINS that no port of ``ports`` uses, or None.

    ``avoid`` (e.g. the domain the user's terminals export) is never chosen, even when it is
    free now: a simulator started there during the run would join the tests.
    """
    taken = busy_domains(ports) | set(avoid)
    free = [domain for domain in SUITE_DOMAINS if domain not in taken]
    if not free:
        return None
    return (rng or random.SystemRandom()).choice(free)
