#!/usr/bin/env python3
"""Writes the seed corpora of the prophesee_raw and prophesee_dat fuzz targets: a handful of
small valid files (every word type of EVT 2.0, 2.1 and 3.0; CD records) and a few damaged ones.
Run from the repository root: python3 tests/fuzz/make_prophesee_seeds.py"""
import os
import struct

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")


def raw_header(evt, fmt, w, h, geometry=True, options=""):
    s = "% camera_integrator_name Prophesee\n"
    if evt:
        s += f"% evt {evt}\n"
    if fmt:
        s += f"% format {fmt}{options};height={h};width={w}\n"
    if geometry:
        s += f"% geometry {w}x{h}\n"
    return (s + "% end\n").encode()


def w16(*ws):
    return b"".join(struct.pack("<H", w) for w in ws)


def w32(*ws):
    return b"".join(struct.pack("<I", w) for w in ws)


def w64(*ws, legacy=False):
    if legacy:
        return b"".join(struct.pack("<II", w >> 32, w & 0xFFFFFFFF) for w in ws)
    return b"".join(struct.pack("<Q", w) for w in ws)


EVT3 = w16(0x8123, 0x6456, 0x0064, 0x2832, 0x3100, 0x4805, 0x5081, 0x7003, 0xA101, 0xE001, 0xF0AB,
           0x6457, 0x0865, 0x2000, 0x8FFF, 0x6000, 0x2001, 0x8000, 0x6010, 0x2802)
EVT3_ROWS = b"".join(w16(0x8001, 0x6000 | t, y, 0x3000 | (y % 600), 0x4FFF, 0x50FF, 0x2800 | y)
                     for t, y in zip(range(0, 4000, 97), range(0, 480, 12)))
EVT2 = w32(0x80000001, 0x114A00F0, 0x0FD3F9DF, 0xA0000101, 0xE0000000, 0xF0000000, 0x8FFFFFFF,
           0x10000802, 0x80000000, 0x00C00000)
EVT21_WORDS = [0x8000000200000000, 0x1282000780000001, 0x02D301DFC0000000, 0xA000000100000000,
               0x1000000000000000, 0xE000000000000000]


def dat_header(w, h, what="CD"):
    return (f"% Data file containing {what} events\n% Date 2020-09-14 14:18:29\n% Version 2\n"
            f"% Width {w}\n% Height {h}\n").encode()


def records(*rs):
    return b"".join(struct.pack("<II", t, p) for t, p in rs)


DAT = records((100, 0x1001C005), (200, 0x0077C27F), (0xFFFFFFF0, 0), (0x10, 0x10000001))

SEEDS = {
    "prophesee_raw": {
        "evt3_every_word.raw": raw_header("3.0", "EVT3", 640, 480) + EVT3,
        "evt3_vector_rows.raw": raw_header("", "EVT3", 640, 480, geometry=False) + EVT3_ROWS,
        "evt3_no_end.raw": b"% evt 3.0\n% geometry 640x480\n" + EVT3,
        "evt2_every_word.raw": raw_header("2.0", "", 640, 480) + EVT2,
        "evt21_every_word.raw": raw_header("2.1", "EVT21", 640, 480) + w64(*EVT21_WORDS),
        "evt21_legacy.raw": raw_header("", "EVT21", 640, 480, False, ";endianness=legacy")
        + w64(*EVT21_WORDS, legacy=True),
        "damaged_cut_word.raw": raw_header("3.0", "", 640, 480) + EVT3[:-1],
        "damaged_no_geometry.raw": raw_header("3.0", "", 640, 480, geometry=False) + EVT3,
        "damaged_outside.raw": raw_header("2.0", "", 320, 240) + EVT2,
        "damaged_backwards.raw": raw_header("2.0", "", 640, 480) + w32(0x80000064, 0x10000000, 0x80000050, 0x10000000),
        "damaged_encoding.raw": raw_header("4.0", "", 640, 480) + EVT3,
        "damaged_header_cut.raw": b"% evt 3.0\n% geometry 640x4",
    },
    "prophesee_dat": {
        "cd_wrap.dat": dat_header(640, 480) + b"\x0c\x08" + DAT,
        "event2d.dat": dat_header(640, 480, "Event2D") + b"\x00\x08" + DAT[:16],
        "damaged_cut_record.dat": dat_header(640, 480) + b"\x0c\x08" + DAT[:-3],
        "damaged_trigger_type.dat": dat_header(640, 480) + b"\x0e\x08" + DAT,
        "damaged_no_type.dat": dat_header(640, 480),
        "damaged_outside.dat": dat_header(320, 240) + b"\x0c\x08" + DAT,
        "damaged_version.dat": dat_header(640, 480).replace(b"Version 2", b"Version 1") + b"\x0c\x08" + DAT,
    },
}

for target, files in SEEDS.items():
    os.makedirs(os.path.join(ROOT, target), exist_ok=True)
    for name, data in files.items():
        with open(os.path.join(ROOT, target, name), "wb") as f:
            f.write(data)
