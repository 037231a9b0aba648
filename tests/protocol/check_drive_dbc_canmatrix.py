#!/usr/bin/env python3
"""docs/drive_bus.dbc as canmatrix (Debian's python3-canmatrix) reads it: every frame of the four
drives, and a TPDO1 and an RPDO1 payload decoded to the values the board and the drive put there.
Exit 77 (ctest: skipped) when canmatrix is not installed."""
import sys


def main(path):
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

    # NMT, SYNC, and per drive EMCY, TPDO1, RPDO1, SDO tx, SDO rx, heartbeat.
    check(len(db.frames) == 2 + 4 * 6, f"expected 26 frames, got {len(db.frames)}")
    for node in range(1, 5):
        for base, name in ((0x180, "TPDO1"), (0x200, "RPDO1"), (0x700, "HEARTBEAT")):
            f = db.frame_by_id(canmatrix.ArbitrationId(base + node))
            check(f is not None and f.name == f"{name}_DRIVE{node}", f"0x{base + node:03X}")
    # TPDO1 of node 2: statusword 0x0627, position -5 counts, current -3 per mille.
    tpdo = db.frame_by_id(canmatrix.ArbitrationId(0x182))
    d = tpdo.decode(bytearray([0x27, 0x06, 0xFB, 0xFF, 0xFF, 0xFF, 0xFD, 0xFF]))
    check(int(d["statusword"].raw_value) == 0x0627, "statusword")
    check(int(d["position_actual"].phys_value) == -5, f"position {d['position_actual'].phys_value}")
    check(int(d["current_actual"].phys_value) == -3, f"current {d['current_actual'].phys_value}")
    # RPDO1 of node 4: enable operation, target 2,000,000 counts.
    rpdo = db.frame_by_id(canmatrix.ArbitrationId(0x204))
    r = rpdo.decode(bytearray([0x0F, 0x00]) + (2_000_000).to_bytes(4, "little"))
    check(int(r["controlword"].raw_value) == 0x0F, "controlword")
    check(int(r["target_position"].phys_value) == 2_000_000, "target_position")
    for f in failures:
        print("FAIL:", f)
    print("drive_bus.dbc: %d frames, %d failures" % (len(db.frames), len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
