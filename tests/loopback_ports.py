"""Free loopback ports for the Python suites that start a real chuted
(tests/python_service, tests/browser): one port, or a port p with p + 1
free too (chuted's commands and stream)."""
import socket


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def free_port_pair():
    """A port p with p and p + 1 free on loopback (commands and stream)."""
    for _ in range(50):
        port = free_port()
        try:
            with socket.socket() as b:
                b.bind(("127.0.0.1", port + 1))
            return port
        except OSError:
            continue
    raise RuntimeError("no free pair of loopback ports")
