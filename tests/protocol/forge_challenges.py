#!/usr/bin/python3
"""A node without the robot key on the robot bus: it answers every challenge query (command_begin
with command 1, ids 0x480-0x48F) at once with a forged command_challenge (ids 0x4C8-0x4CD: a
48-bit challenge of its own and the robot id given) for each addressed board, ahead of the boards
themselves (they answer in their next 10 ms cycle). The layout is the message table's
(docs/protocol.md); Python's own SocketCAN support, no library.

    forge_challenges.py IFACE ROBOT_ID
"""
import os
import socket
import struct
import sys

FRAME = "=IB3x8s"  # struct can_frame: id, dlc, pad, data
COMMAND_BEGIN, COMMAND_CHALLENGE = 0x480, 0x4C8
QUERY_CHALLENGE = 1


def main() -> None:
    iface, robot_id = sys.argv[1], int(sys.argv[2], 0)
    s = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
    s.setsockopt(socket.SOL_CAN_RAW, socket.CAN_RAW_FILTER,
                 struct.pack("=II", COMMAND_BEGIN, 0x7F0))
    s.bind((iface,))
    print("listening", flush=True)
    answered = 0
    while True:
        _can_id, _dlc, data = struct.unpack(FRAME, s.recv(16))
        if data[0] != QUERY_CHALLENGE:
            continue
        targets = data[1] & 0x3F
        for strut in range(6):
            if targets & (1 << strut):
                payload = os.urandom(6) + struct.pack("<H", robot_id)
                s.send(struct.pack(FRAME, COMMAND_CHALLENGE + strut, 8, payload))
        answered += 1
        print(f"forged answers to query {answered}", flush=True)


if __name__ == "__main__":
    main()
