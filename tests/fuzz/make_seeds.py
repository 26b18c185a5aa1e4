#!/usr/bin/env python3
"""Writes the fuzzers' seed corpus (tiny .npy and .npz files) into tests/fuzz/seeds/.

Plain Python (no numpy): the .npy layout is written by hand, as numpy documents it.
"""
import os
import struct
import zipfile

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "seeds")


def npy(descr, shape, payload, fortran=False, major=1):
    shape_text = "(" + ", ".join(str(d) for d in shape) + ("," if len(shape) == 1 else "") + ")"
    header = "{'descr': '%s', 'fortran_order': %s, 'shape': %s, }" % (descr, fortran, shape_text)
    prefix = 10 if major == 1 else 12
    header += " " * ((64 - (prefix + len(header) + 1) % 64) % 64) + "\n"
    size = struct.pack("<H", len(header)) if major == 1 else struct.pack("<I", len(header))
    return b"\x93NUMPY" + bytes([major, 0]) + size + header.encode("latin1") + payload


def main():
    os.makedirs(OUT, exist_ok=True)
    seeds = {
        "f4.npy": npy("<f4", (2, 3), struct.pack("<6f", *range(6))),
        "f8_be.npy": npy(">f8", (3,), struct.pack(">3d", 1.5, -2.0, 3.25)),
        "i8_fortran.npy": npy("<i8", (2, 2), struct.pack("<4q", 1, 3, 2, 4), fortran=True),
        "u1_v2.npy": npy("|u1", (4,), bytes([1, 2, 3, 4]), major=2),
        "unicode.npy": npy("<U3", (2,), "ab\0cde".encode("utf-32-le")),
        "bool.npy": npy("|b1", (2,), bytes([0, 1])),
    }
    for name, data in seeds.items():
        with open(os.path.join(OUT, name), "wb") as f:
            f.write(data)
    with zipfile.ZipFile(os.path.join(OUT, "stats.npz"), "w", zipfile.ZIP_DEFLATED) as z:
        for member in ("body_mean_X", "body_std_X"):
            info = zipfile.ZipInfo(member + ".npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, seeds["f4.npy"])


if __name__ == "__main__":
    main()
