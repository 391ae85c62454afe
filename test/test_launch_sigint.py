"""
ros/launch_sigint: SIGINT raises no KeyboardInterrupt while an event loop runs, and does outside.

Each case runs in a Python process of its own (a real SIGINT to that process, its own
handlers); the loop side checks what launch relies on: the signal still reaches the wakeup
file descriptor that launch's event loop reads.
"""

import os
import subprocess
import sys
import textwrap

PROGRAM = textwrap.dedent("""
    import asyncio, os, signal, socket, threading
    from p3dx_kinematics.ros.launch_sigint import guard_sigint_in_event_loop

    def in_a_thread():
        result = []
        thread = threading.Thread(target=lambda: result.append(guard_sigint_in_event_loop()))
        thread.start()
        thread.join()
        return result[0]

    print('thread', in_a_thread())
    # What Python has in a terminal's process; one started in the background inherits SIG_IGN.
    signal.signal(signal.SIGINT, signal.SIG_IGN if os.environ.get('IGNORED')
                  else signal.default_int_handler)
    print('installed', guard_sigint_in_event_loop(), guard_sigint_in_event_loop())
    print('ignored', signal.getsignal(signal.SIGINT) is signal.SIG_IGN)

    async def main():
        reader, writer = socket.socketpair()
        reader.setblocking(False)
        writer.setblocking(False)
        previous = signal.set_wakeup_fd(writer.fileno())
        for _ in range(20):  # a signal handled in Python code of the loop's task, each time
            os.kill(os.getpid(), signal.SIGINT)
            sum(range(10000))
            await asyncio.sleep(0)
        signal.set_wakeup_fd(previous)
        return reader.recv(64)

    if not os.environ.get('IGNORED'):
        print('woken', list(asyncio.run(main())).count(signal.SIGINT))
        try:
            os.kill(os.getpid(), signal.SIGINT)
            sum(range(10000))
        except KeyboardInterrupt:
            print('outside the loop: KeyboardInterrupt')
""")


def run(**environment):
    done = subprocess.run([sys.executable, '-c', PROGRAM], capture_output=True, text=True,
                          env=dict(os.environ, **environment), timeout=60)
    assert done.returncode == 0, done.stderr
    return done.stdout.splitlines()


def test_sigint_inside_the_loop_only_wakes_it_and_outside_raises_keyboard_interrupt():
    assert run() == ['thread False', 'installed True True', 'ignored False', 'woken 20',
                     'outside the loop: KeyboardInterrupt']


def test_an_ignored_sigint_stays_ignored():
    assert run(IGNORED='1') == ['thread False', 'installed False False', 'ignored True']
