#!/usr/bin/python3
"""A Foxglove WebSocket client that subscribes to every channel and then never reads a byte.

   bench/live/stalled_client.py PORT SECONDS

Connects to datethin-bridge on 127.0.0.1:PORT (retrying until it listens), upgrades to
foxglove.websocket.v1, waits 5 s (the camera's channel is advertised with its first frame),
subscribes to channel ids 1..64 (ids the bridge does not have are answered with an error status,
into the same unread queue) and holds the connection, unread, for SECONDS; then closes it. The
receive buffer is as small as the kernel allows, so the bridge's send queue fills at once.
"""
import os
import socket
import sys
import time


def frame(text: bytes) -> bytes:
    mask = os.urandom(4)
    n = len(text)
    head = bytes([0x81])
    head += bytes([0x80 | n]) if n < 126 else bytes([0x80 | 126]) + n.to_bytes(2, "big")
    return head + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(text))


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    port, seconds = int(sys.argv[1]), float(sys.argv[2])
    deadline = time.monotonic() + seconds
    while True:
        s = socket.socket()
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        try:
            s.connect(("127.0.0.1", port))
            break
        except OSError:
            s.close()
            if time.monotonic() > deadline:
                print("stalled_client: the bridge never listened", file=sys.stderr)
                return 1
            time.sleep(0.2)
    s.sendall(b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
              b"Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
              b"Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n")
    head = b""
    while b"\r\n\r\n" not in head:
        c = s.recv(1)
        if not c:
            print("stalled_client: closed during the handshake", file=sys.stderr)
            return 1
        head += c
    if not head.startswith(b"HTTP/1.1 101"):
        print(f"stalled_client: no upgrade: {head[:80]!r}", file=sys.stderr)
        return 1
    time.sleep(5)
    for channel in range(1, 65):
        s.sendall(frame(b'{"op":"subscribe","subscriptions":[{"id":%d,"channelId":%d}]}' % (channel, channel)))
    print(f"stalled_client: subscribed to channels 1..64 on port {port}; not reading", file=sys.stderr)
    time.sleep(max(0.0, deadline - time.monotonic()))
    s.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
