#!/usr/bin/env python3
"""Seeds for nav_export_fuzz: navigation records and CAN frames built from a real solution file.

usage: nav_export_seeds.py DATA_DIR OUT_DIR POS_FILE...

Each POS_FILE (relative to DATA_DIR; RTKLIB .pos with latitude/longitude/height, the standard
deviations and the velocities vn, ve, vu) is read in place; every 200th epoch becomes one
binary record (docs/formats.md, "IMU-rate export": 124 bytes, sync 0xAA 0x4E, OEM4 CRC-32)
and one group of the six CAN frames (docs/gici_nav.dbc), written with the layout alone (an
implementation independent of the C++ encoder). The first byte of each seed selects the
decoder (even: record, odd: CAN). Missing files are skipped.
"""
import calendar
import math
import os
import struct
import sys


def crc32_oem4(data):
    crc = 0
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = (crc >> 1) ^ 0xEDB88320 if crc & 1 else crc >> 1
    return crc


def epochs(path, every):
    out = []
    with open(path, "r", errors="replace") as f:
        n = 0
        for line in f:
            if line.startswith("%") or not line.strip():
                continue
            p = line.split()
            if len(p) < 18:
                continue
            n += 1
            if n % every != 1:
                continue
            t = calendar.timegm(
                (int(p[0][0:4]), int(p[0][5:7]), int(p[0][8:10]), int(p[1][0:2]),
                 int(p[1][3:5]), 0)) + float(p[1][6:])
            gps = t - 315964800  # the stamps are GPST: seconds since 1980-01-06
            week = int(gps // 604800)
            tow = gps - week * 604800
            vals = [float(x) for x in p[2:18]]
            out.append((week, tow, vals))
    return out


def record(seq, week, tow, v):
    lat, lon, h, q = v[0], v[1], v[2], v[3]
    sdn, sde, sdu = v[5], v[6], v[7]
    vn, ve, vu = v[13], v[14], v[15]
    yaw = math.degrees(math.atan2(ve, vn)) % 360.0
    status = 3 if q == 1.0 else 2
    body = struct.pack("<BBBBIqHHdB3xddd", 0xAA, 0x4E, 1, 124, seq, int(tow * 1e9) + 1000,
                       week, 0x3, tow, status, lat, lon, h)
    body += struct.pack("<3f3f3f3f3ff", vn, ve, -vu, 0.5, -1.0, yaw, sdn, sde, sdu,
                        0.02, 0.02, 0.03, 0.1, 0.1, 0.5, 0.25)
    assert len(body) == 120
    return body + struct.pack("<I", crc32_oem4(body))


def can_frames(seq, week, tow, v):
    lat, lon, h = v[0], v[1], v[2]
    vn, ve, vu = v[13], v[14], v[15]
    yaw = math.degrees(math.atan2(ve, vn)) % 360.0
    frames = [
        (0x300, 8, struct.pack("<HIH", week, int(tow * 1000), seq & 0xFFFF)),
        (0x301, 8, struct.pack("<ii", round(lat * 1e7), round(lon * 1e7))),
        (0x302, 8, struct.pack("<iBBH", round(h * 1000), 3, 0x3, 25)),
        (0x303, 6, struct.pack("<hhh", round(vn * 100), round(ve * 100), round(-vu * 100))),
        (0x304, 6, struct.pack("<hhH", 50, -100, round(yaw * 100) % 36000)),
        (0x305, 8, struct.pack("<HHHH", round(v[5] * 1000), round(v[6] * 1000),
                               round(v[7] * 1000), 50)),
    ]
    out = b""
    for fid, dlc, data in frames:
        out += struct.pack("<HB", fid, dlc << 4) + data.ljust(8, b"\0")
    return out


def main():
    data_dir, out_dir = sys.argv[1], sys.argv[2]
    os.makedirs(out_dir, exist_ok=True)
    count = 0
    for rel in sys.argv[3:]:
        path = os.path.join(data_dir, rel)
        if not os.path.exists(path):
            continue
        for i, (week, tow, v) in enumerate(epochs(path, 200)):
            with open(os.path.join(out_dir, "record_%04d" % count), "wb") as f:
                f.write(b"\x00" + record(i, week, tow, v))
            with open(os.path.join(out_dir, "can_%04d" % count), "wb") as f:
                f.write(b"\x01" + can_frames(i, week, tow, v))
            count += 1
            if count >= 40:
                return


if __name__ == "__main__":
    main()
