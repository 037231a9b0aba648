#!/usr/bin/env python3
"""A third opinion on docs/superball.dbc (or, with --drive-bus, docs/drive_bus.dbc): load it with
canmatrix (Debian's python3-canmatrix) and decode hand-built payloads. Exit 77 (ctest: skipped)
when canmatrix is not installed."""
import sys


def check_robot_bus(db, check, frame, phys):
    """docs/superball.dbc: the robot bus."""
    # 48 rolling frames, 5 x 16 upload and 4 x 16 command frames of the host sessions,
    # 4 x 6 upload answers, 6 command replies and 6 challenges.
    check(len(db.frames) == 228, f"expected 228 frames, got {len(db.frames)}")
    # Command reply of strut 2: session 10, clear_faults, stale challenge, tag 0x01020304.
    cr = frame(0x4C2).decode(bytearray([10, 5, 4, 0, 4, 3, 2, 1]))
    check(phys(cr, "challenge_tag") == 0x01020304 and phys(cr, "session") == 10, "command_reply")
    # Challenge of strut 5: 0x060504030201, robot 0x0807.
    ch = frame(0x4CD).decode(bytearray([1, 2, 3, 4, 5, 6, 7, 8]))
    check(phys(ch, "challenge") == 0x060504030201 and phys(ch, "robot_id") == 0x0807,
          "command_challenge")
    for r in range(6):
        f = frame(0x080 + r)
        check(f.name == f"STRUT_STATUS_STRUT{r}", f"0x{0x080 + r:03X} is {f.name}")
        check(f.transmitters == [f"strut{r}"], f"{f.name} sent by {f.transmitters}")
        check(f.size == 8, f"{f.name} dlc {f.size}")

    # Goal: dir = (+1, -1, 0) as raw 32767, -32767, 0; sequence 9; valid.
    goal = frame(0x100).decode(bytearray([0xFF, 0x7F, 0x01, 0x80, 0, 0, 9, 1]))
    check(abs(phys(goal, "dir_x") - 1.0) < 1e-9, f"dir_x {phys(goal, 'dir_x')}")
    check(abs(phys(goal, "dir_y") + 1.0) < 1e-9, f"dir_y {phys(goal, 'dir_y')}")
    check(phys(goal, "sequence") == 9 and phys(goal, "valid") == 1, "goal sequence/valid")

    # Setpoint of strut 3: 0.85 m, 0.6 m, 1.1 m, 0.7234 m in 0.1 mm little-endian u16.
    raw = [8500, 6000, 11000, 7234]
    payload = bytearray(b for v in raw for b in (v & 0xFF, v >> 8))
    sp = frame(0x203).decode(payload)
    for k, v in enumerate(raw):
        got = phys(sp, f"rest_length_{k}")
        check(abs(got - v * 1e-4) < 1e-9, f"rest_length_{k} {got}")

    # Status of strut 1: contact_hi, valid, face 255 (unknown), fault word 0x82.
    st = frame(0x081).decode(bytearray([0b110, 5, 255, 40, 0x34, 0x12, 0xAB, 0x82]))
    check(phys(st, "contact_lo") == 0 and phys(st, "contact_hi") == 1, "contact bits")
    check(phys(st, "face") == 255 and phys(st, "pool_version") == 0x1234, "face/pool_version")
    check(phys(st, "fault_word") == 0x82, "fault_word")
    face = frame(0x081).signal_by_name("face")
    check(face.values.get(255) == "unknown", f"face values {face.values}")

    # Upload data of session 10: frame 3, ack request, record bytes 1..7 in payload bytes 1..7.
    data = frame(0x39A).decode(bytearray([0x83, 1, 2, 3, 4, 5, 6, 7]))
    check(phys(data, "sequence") == 3 and phys(data, "ack_request") == 1, "upload_data header")
    check(int(phys(data, "data")) == 0x07060504030201, f"upload_data data {phys(data, 'data')}")
    abort = frame(0x40A).decode(bytearray([10, 1, 11, 0]))
    check(abort["reason"].phys_value == 1 and phys(abort, "detail") == 11, "upload_abort busy")

    hb = db.frame_by_name("HEARTBEAT_NODE8")
    check(hb is not None and hb.transmitters == ["navigator"], "heartbeat of the navigator")
    check(hb.cycle_time == 1000, f"heartbeat cycle time {hb.cycle_time}")
    check(len(frame(0x000).transmitters) == 9, "any node may send an e-stop")


def check_drive_bus(db, check, frame, phys):
    """docs/drive_bus.dbc: a strut's drive bus, four CiA 402 drives as the board maps them."""
    # NMT, SYNC, the board's heartbeat, and per drive EMCY, TPDO1, RPDO1, SDO tx, SDO rx,
    # heartbeat.
    check(len(db.frames) == 3 + 4 * 6, f"expected 27 frames, got {len(db.frames)}")
    board = frame(0x77F)
    check(board is not None and board.name == "HEARTBEAT_BOARD", "0x77F")
    check(board is not None and board.cycle_time == 100, "board heartbeat cycle time")
    for node in range(1, 5):
        for base, name in ((0x180, "TPDO1"), (0x200, "RPDO1"), (0x700, "HEARTBEAT")):
            f = frame(base + node)
            check(f is not None and f.name == f"{name}_DRIVE{node}", f"0x{base + node:03X}")
    # TPDO1 of node 2: statusword 0x0627, position -5 counts, current -3 per mille.
    d = frame(0x182).decode(bytearray([0x27, 0x06, 0xFB, 0xFF, 0xFF, 0xFF, 0xFD, 0xFF]))
    check(phys(d, "statusword") == 0x0627, "statusword")
    check(phys(d, "position_actual") == -5, f"position {phys(d, 'position_actual')}")
    check(phys(d, "current_actual") == -3, f"current {phys(d, 'current_actual')}")
    # RPDO1 of node 4: enable operation, target 2,000,000 counts.
    r = frame(0x204).decode(bytearray([0x0F, 0x00]) + (2_000_000).to_bytes(4, "little"))
    check(phys(r, "controlword") == 0x0F, "controlword")
    check(phys(r, "target_position") == 2_000_000, "target_position")
    check(frame(0x181).cycle_time == 10, f"TPDO1 cycle time {frame(0x181).cycle_time}")


def main(path, drive_bus):
    try:
        import canmatrix
        import canmatrix.formats
    except ImportError as e:
        print(f"SKIP: canmatrix is not installed ({e}); apt-get install python3-canmatrix")
        return 77

    db = canmatrix.formats.loadp_flat(path)
    failures = []

    def check(cond, what):
        if not cond:
            failures.append(what)

    def frame(can_id):
        f = db.frame_by_id(canmatrix.ArbitrationId(can_id))
        check(f is not None, f"no frame 0x{can_id:03X}")
        return f

    def phys(decoded, name):
        return float(decoded[name].phys_value)

    (check_drive_bus if drive_bus else check_robot_bus)(db, check, frame, phys)

    for f in failures:
        print("FAIL:", f)
    if not failures:
        print(f"canmatrix: {len(db.frames)} frames load and decode as the table says")
    return 1 if failures else 0


if __name__ == "__main__":
    args = sys.argv[1:]
    sys.exit(main(args[-1], "--drive-bus" in args[:-1]))
