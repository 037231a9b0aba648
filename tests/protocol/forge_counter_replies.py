#!/usr/bin/python3
"""A node without the robot key on the robot bus: it answers every counter query (command_begin
with command 1, ids 0x480-0x48F) at once with a forged command_reply (result 2, counter) for each
addressed board, ahead of the boards themselves (they answer in their next 10 ms cycle). The
layout is the message table's (docs/protocol.md); Python's own SocketCAN support, no library.

    forge_counter_replies.py IFACE COUNTER
"""
import socket
import struct
import sys

FRAME = "=IB3x8s"  # struct can_frame: id, dlc, pad, data
COMMAND_BEGIN, COMMAND_REPLY = 0x480, 0x4C0
QUERY_COUNTER, RESULT_COUNTER = 1, 2


def main() -> None:
    iface, counter = sys.argv[1], int(sys.argv[2], 0)
    s = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
    s.setsockopt(socket.SOL_CAN_RAW, socket.CAN_RAW_FILTER,
                 struct.pack("=II", COMMAND_BEGIN, 0x7F0))
    s.bind((iface,))
    print("listening", flush=True)
    answered = 0
    while True:
        can_id, _dlc, data = struct.unpack(FRAME, s.recv(16))
        if data[0] != QUERY_COUNTER:
            continue
        session, targets = can_id - COMMAND_BEGIN, data[1] & 0x3F
        for strut in range(6):
            if targets & (1 << strut):
                payload = bytes([session, QUERY_COUNTER, RESULT_COUNTER, 0]) + struct.pack(
                    "<I", counter)
                s.send(struct.pack(FRAME, COMMAND_REPLY + strut, 8, payload))
        answered += 1
        print(f"forged answers to query {answered}", flush=True)


if __name__ == "__main__":
    main()
