#!/usr/bin/python3
"""A TCP port that nothing holds now, for a ROS master of one's own (roslaunch -p).

    free_port.py          prints one
    free_port.py PORT     prints nothing; exit status 0 when PORT is free

Drawn below the kernel's ephemeral range (net.ipv4.ip_local_port_range), where no outgoing
connection is ever given a port: a ROS graph makes many short XML-RPC connections, and the TIME_WAIT
each leaves on its ephemeral port refuses a master's bind there for a minute, even with
SO_REUSEADDR. src/common/free_port.h draws the same way for the C++ tests and benchmarks.
"""
import random
import socket
import sys


def is_free(port):
    """Whether a socket without SO_REUSEADDR binds PORT on every interface."""
    s = socket.socket()
    try:
        s.bind(("", port))
        return True
    except OSError:
        return False
    finally:
        s.close()


def free_port():
    try:
        with open("/proc/sys/net/ipv4/ip_local_port_range") as f:
            ephemeral_low = int(f.read().split()[0])
    except (OSError, ValueError, IndexError):
        ephemeral_low = 32768  # Linux's default
    low = 20000 if ephemeral_low > 24000 else 1024
    for _ in range(200 if ephemeral_low - low >= 1000 else 0):
        port = random.randrange(low, ephemeral_low)
        if port != 11311 and is_free(port):
            return port
    # An ephemeral range that starts low: a port the kernel gives, free now.
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


if __name__ == "__main__":
    if len(sys.argv) > 1:
        sys.exit(0 if is_free(int(sys.argv[1])) else 1)
    print(free_port())
