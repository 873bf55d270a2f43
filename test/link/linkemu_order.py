#!/usr/bin/python3
"""dbhg_linkemu keeps the order of datagrams sent further apart than its jitter, also when it
could not run for a while (issue 15, line 1; docs/LINKS.md, "The stamps that went back").

Run inside tools/twohost-run (which names the hosts and the emulator's pid):
    tools/twohost-run --delay-ms 20 --jitter-ms 5 -- test/link/linkemu_order.py

Host B sends 60 numbered datagrams to LCM's group 20 ms apart while the emulator is stopped
(SIGSTOP, standing in for a machine too loaded to schedule it), then the emulator goes on. Host
A must receive all 60 in order: with 20 ms between sends and 5 ms of jitter no two may swap. An
emulator that dates a datagram from when it read it, not from when the kernel received it,
reads the backlog in one burst and its jitter shuffles it.
"""
import os
import signal
import subprocess
import sys
import time

GROUP, PORT, COUNT, GAP_S = "239.255.76.67", 7667, 60, 0.020

RECEIVER = r"""
import socket, struct, sys, time
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
s.bind(("", %d))
s.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP,
             struct.pack("4s4s", socket.inet_aton("%s"), socket.inet_aton("0.0.0.0")))
s.settimeout(0.2)
print("ready", flush=True)
end = time.time() + float(sys.argv[1])
while time.time() < end:
    try:
        data = s.recv(2048)
    except socket.timeout:
        continue
    if data.startswith(b"order-test "):
        print(int(data.split()[1]), flush=True)
""" % (PORT, GROUP)

SENDER = r"""
import socket, time
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 1)
for i in range(%d):
    s.sendto(b"order-test %%d" %% i, ("%s", %d))
    time.sleep(%f)
""" % (COUNT, GROUP, PORT, GAP_S)


def main():
    host_a, host_b = os.environ.get("DBHG_HOST_A"), os.environ.get("DBHG_HOST_B")
    emu = os.environ.get("DBHG_LINKEMU_PID")
    if not (host_a and host_b and emu):
        sys.stderr.write("linkemu_order.py: run me inside tools/twohost-run\n")
        return 2
    receiver = subprocess.Popen(["ip", "netns", "exec", host_a, sys.executable, "-c", RECEIVER,
                                 "6"], stdout=subprocess.PIPE, text=True)
    if receiver.stdout.readline().strip() != "ready":
        sys.stderr.write("linkemu_order.py: the receiver did not start\n")
        return 1
    os.kill(int(emu), signal.SIGSTOP)
    try:
        subprocess.run(["ip", "netns", "exec", host_b, sys.executable, "-c", SENDER], check=True)
        time.sleep(0.5)
    finally:
        os.kill(int(emu), signal.SIGCONT)
    got = [int(line) for line in receiver.stdout]
    receiver.wait()
    print("received %d of %d: %s" % (len(got), COUNT, got))
    if got != list(range(COUNT)):
        print("FAIL: the link lost or reordered datagrams sent %d ms apart" % (GAP_S * 1000))
        return 1
    print("ok: all %d in order" % COUNT)
    return 0


if __name__ == "__main__":
    sys.exit(main())
