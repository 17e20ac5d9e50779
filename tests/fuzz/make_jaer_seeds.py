#!/usr/bin/env python3
"""Writes the jaer_aedat fuzz target's seeds (corpus/jaer_aedat/) and its hand-made hostile
inputs (regressions/jaer_aedat/), built from the AEDAT 2.0 and 3.1 descriptions.
Usage: make_jaer_seeds.py   (run from anywhere; rewrites the files it names)"""
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def write(kind, name, content):
    d = os.path.join(HERE, kind, "jaer_aedat")
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(content)


def v2_header(chip):
    h = b"#!AER-DAT2.0\r\n# Timestamps tick is 1 us\r\n"
    return h + (b"# AEChip: " + chip.encode() + b"\r\n" if chip else b"")


def rec(address, t):  # big-endian int32 address, int32 timestamp
    return struct.pack(">II", address & 0xFFFFFFFF, t & 0xFFFFFFFF)


def dvs(rx, ry, on):
    return (ry << 22) | (rx << 12) | (on << 11)


def imu_run(t, counts):  # bit 31, bits 11-10 set, type in 28-30, count in 12-27
    return b"".join(rec(0x80000C00 | (k << 28) | ((c & 0xFFFF) << 12), t) for k, c in enumerate(counts))


def v31_header(device):
    return (b"#!AER-DAT3.1\r\n#Format: RAW\r\n#Source 1: " + device.encode() +
            b"\r\n#Start-Time: 2017-03-01 12:00:00 (TZ+0100)\r\n#!END-HEADER\r\n")


def packet(kind, size, overflow, capacity, number, valid, body, source=1):
    return struct.pack("<hhiiiiii", kind, source, size, 4, overflow, capacity, number, valid) + body


def pol(x, y, on, t, valid=1):
    return struct.pack("<Ii", (x << 17) | (y << 2) | (on << 1) | valid, t)


def imu6(t, values):
    return struct.pack("<Ii7f", 1, t, *values)


events = b"".join(rec(dvs(i * 7 % 240, i * 3 % 180, i & 1), 100 + i * 10) for i in range(40))
v2 = (events + rec(0x81406600, 600) + rec(0x400, 610) + imu_run(620, [4096, -4096, 2048, 340, 328, -328, 0]) +
      rec(dvs(239, 179, 1), 630))
write("corpus", "v2_davis240.aedat", v2_header("eu.seebetter.ini.chips.davis.DAVIS240C") + v2)
wrap = b"".join(rec(dvs(i % 346, i % 260, 1), 0x7FFFFFF0 + i * 8) for i in range(8))
write("corpus", "v2_davis346_wrap.aedat", v2_header("eu.seebetter.ini.chips.davis.Davis346B") + wrap)
write("corpus", "v2_dvs128_unknown_chip.aedat", v2_header("ch.unizh.ini.jaer.chip.retina.DVS128") + events[:80])
write("corpus", "v2_no_chip.aedat", v2_header("") + events[:80])
write("corpus", "v2_cut_record.aedat", v2_header("eu.seebetter.ini.chips.davis.DAVIS240C") + v2[:85])
write("corpus", "v2_step_back.aedat",
      v2_header("eu.seebetter.ini.chips.davis.DAVIS240C") + rec(dvs(1, 1, 1), 5000) + rec(dvs(1, 1, 1), 10))

p31 = (packet(1, 8, 0, 3, 3, 2, pol(10, 20, 1, 1000) + pol(1, 1, 0, 1001, 0) + pol(345, 259, 0, 1002)) +
       packet(3, 36, 0, 1, 1, 1, imu6(1500, [0, 0.5, 1, 90, -45, 0, 30])) +
       packet(2, 40, 0, 1, 1, 1, bytes(40)) +
       packet(1, 8, 0, 1, 1, 1, pol(1, 1, 1, 1600), source=2) +
       packet(0, 8, 0, 1, 1, 1, struct.pack("<Ii", 3, 2000)) +
       packet(1, 8, 1, 2, 1, 1, pol(1, 2, 0, 6) + bytes(8)))
write("corpus", "v31_davis346.aedat", v31_header("DAVIS346B") + p31)
write("corpus", "v31_davis240.aedat", v31_header("DAVIS240C") + packet(1, 8, 0, 2, 2, 2, pol(0, 0, 1, 5) + pol(239, 179, 0, 9)))
write("corpus", "v31_cut_packet.aedat", v31_header("DAVIS346B") + p31[:50])
write("corpus", "v31_number_over_capacity.aedat", v31_header("DAVIS346B") + packet(1, 8, 0, 1, 2, 1, bytes(16)))
write("corpus", "v31_unknown_source.aedat", v31_header("FOO") + packet(1, 8, 0, 1, 1, 1, pol(300, 100, 1, 1)))

# Hostile: the largest overflow and repeated timestamp resets (sums near 2^62 must not overflow).
resets = packet(0, 8, 0x7FFFFFFF, 2, 2, 2, struct.pack("<IiIi", 3, 0x7FFFFFFF, 3, 0x7FFFFFFF))
big = packet(1, 8, 0x7FFFFFFF, 1, 1, 1, pol(0, 0, 1, 0x7FFFFFFF))
write("regressions", "v31_overflow_and_resets.aedat", v31_header("DAVIS346B") + big + resets + big + resets + big)
# Hostile: APS samples whose clock steps by +-2^31 around the events, stitched or not.
swing = b"".join(rec(0x80000000, i * 0x7FFFFFFF if i < 40 else (i % 2) * 0x7FFFFFFF) for i in range(64)) + rec(dvs(1, 1, 1), 0)
write("regressions", "v2_clock_swings.aedat", v2_header("eu.seebetter.ini.chips.davis.DAVIS240C") + swing)
