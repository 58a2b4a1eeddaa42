#!/usr/bin/env python3
"""Seeds for bmi088_fifo_fuzz: BMI088 FIFO bursts built from a real IMU log.

usage: bmi088_seeds.py DATA_DIR OUT_DIR IMU_CSV...

Each IMU_CSV (relative to DATA_DIR; gins format: ax,ay,az [g], gx,gy,gz [deg/s], t [ms]) is
read in place; its samples are scaled to BMI088 raw counts (accel +-24 g: 1365.33 LSB/g; gyro
+-2000 deg/s: 16.384 LSB per deg/s) and written as accelerometer FIFO bursts (0x84 frames, with
skip, input-config, drop and sensortime frames and the 0x80 over-read) and gyroscope bursts
(6-byte frames). The first byte of each seed selects the parser (even: accel, odd: gyro).
Missing files are skipped.
"""
import os
import struct
import sys


def clamp16(v):
    return max(-32768, min(32767, int(round(v))))


def samples(path, limit):
    out = []
    with open(path, "r", errors="replace") as f:
        for line in f:
            parts = line.strip().split(",")
            if len(parts) < 7:
                continue
            try:
                vals = [float(p) for p in parts[:6]]
            except ValueError:
                continue
            out.append(vals)
            if len(out) >= limit:
                break
    return out


def accel_burst(rows, extras):
    b = bytearray()
    if extras:
        b += bytes([0x40, 3])  # skip frame: 3 frames lost
    for i, r in enumerate(rows):
        header = 0x84 | (i & 3) if extras else 0x84
        b.append(header)
        b += struct.pack("<hhh", *[clamp16(g * 32768 / 24.0) for g in r[:3]])
        if extras and i == len(rows) // 2:
            b += bytes([0x48, 0x01, 0x50, 0x01])  # config change, drop
    b += bytes([0x44, 0x10, 0x27, 0x00])  # sensortime
    b += bytes([0x80, 0x80])
    return bytes(b)


def gyro_burst(rows):
    b = bytearray()
    for r in rows:
        b += struct.pack("<hhh", *[clamp16(w * 16.384) for w in r[3:6]])
    return bytes(b)


def main():
    data_dir, out_dir = sys.argv[1], sys.argv[2]
    os.makedirs(out_dir, exist_ok=True)
    n = 0
    for rel in sys.argv[3:]:
        path = os.path.join(data_dir, rel)
        if not os.path.isfile(path):
            continue
        rows = samples(path, 4000)
        for start, count, extras in ((0, 8, False), (100, 40, True), (500, 146, False),
                                     (1000, 146, True), (2000, 3, True)):
            chunk = rows[start:start + count]
            if not chunk:
                continue
            name = os.path.basename(rel)
            with open(os.path.join(out_dir, f"{name}.acc{start}"), "wb") as f:
                f.write(b"\x00" + accel_burst(chunk, extras))
            with open(os.path.join(out_dir, f"{name}.gyro{start}"), "wb") as f:
                f.write(b"\x01" + gyro_burst(chunk[:100]))
            n += 2
    print(f"bmi088_seeds: {n} seeds in {out_dir}")


if __name__ == "__main__":
    main()
