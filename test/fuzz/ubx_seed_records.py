#!/usr/bin/env python3
"""ubx_seed_records.py DATA_DIR OUT_DIR FILE...

Record-mode seeds for ubx_decoder_fuzz: the decoded UBX messages of the real
captures, 40 per seed, as 'R' + [selector][length lo][length hi][payload]...
(the selector order is that of kKeys in ubx_decoder_fuzz.cpp). Missing files
are skipped."""
import os
import sys

KEYS = {(0x02, 0x15): 0, (0x02, 0x10): 1, (0x02, 0x13): 2, (0x02, 0x11): 3, (0x01, 0x07): 4,
        (0x0D, 0x01): 5}


def records(data):
    out, i = [], 0
    while i + 8 <= len(data):
        if data[i] == 0xB5 and data[i + 1] == 0x62:
            length = data[i + 4] | (data[i + 5] << 8)
            key = (data[i + 2], data[i + 3])
            if i + 8 + length <= len(data):
                if key in KEYS:
                    out.append(bytes([KEYS[key], length & 0xFF, length >> 8]) +
                               data[i + 6:i + 6 + length])
                i += 8 + length
                continue
        i += 1
    return out


def main():
    data_dir, out_dir = sys.argv[1], sys.argv[2]
    os.makedirs(out_dir, exist_ok=True)
    for name in sys.argv[3:]:
        path = os.path.join(data_dir, name)
        if not os.path.isfile(path):
            print(f"seed file not found, skipped: {path}")
            continue
        with open(path, "rb") as f:
            recs = records(f.read())
        base = os.path.basename(name)
        for n in range(0, len(recs), 40):
            with open(os.path.join(out_dir, f"{base}.records{n // 40:03d}"), "wb") as f:
                f.write(b"R" + b"".join(recs[n:n + 40]))


if __name__ == "__main__":
    main()
