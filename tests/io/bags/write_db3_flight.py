#!/usr/bin/env python3
"""A simulated flight as ROS 2 messages in rosbag2 SQLite bags, written with Python's own sqlite3
and an encoder of CDR written here from its rules (independent of evalt's decoders), for
tests/io/recordings/ros2_flight_test.cpp: `write_db3_flight.py OUT_DIR`. The flight is the formula
of tests/io/bags/node/write_flight_mcap.js: keep the two in step. Writes OUT_DIR/flight_bag (a
folder: metadata.yaml and two .db3 files), OUT_DIR/flight.db3 (the whole flight in one file), and
what a reader must read from either: flight_db3.events.csv (t,x,y,p), flight_db3.imu.csv
(t,gx,gy,gz,ax,ay,az), flight_db3.poses.csv (t,px,py,pz,qx,qy,qz,qw); times in microseconds,
nanoseconds floored."""
import os
import sqlite3
import struct
import sys


class Cdr:
    """CDR, little-endian: the encapsulation header 00 01 00 00, then each primitive aligned to
    its size from the byte after the header; strings a uint32 length counting the NUL."""

    def __init__(self):
        self.b = bytearray(b"\x00\x01\x00\x00")

    def put(self, fmt, v):
        n = struct.calcsize(fmt)
        while (len(self.b) - 4) % n:
            self.b.append(0)
        self.b += struct.pack("<" + fmt, v)
        return self

    def string(self, s):
        text = s.encode()
        self.put("I", len(text) + 1)
        self.b += text + b"\0"
        return self

    def time(self, ns):
        return self.put("i", ns // 1_000_000_000).put("I", ns % 1_000_000_000)

    def header(self, ns, frame):
        return self.time(ns).string(frame)


BASE = 1_700_000_000_123_456_789
EVENT_MESSAGES, IMU_SAMPLES, POSES, WIDTH, HEIGHT = 24, 60, 30, 240, 180
QUADS = [[0, 0, 0, 5], [1, 2, 2, 4], [2, 1, 4, 2], [4, 2, 1, 2]]
TOPICS = [("/dvs/events", "dvs_msgs/msg/EventArray"), ("/dvs/imu", "sensor_msgs/msg/Imu"),
          ("/mocap/pose", "geometry_msgs/msg/PoseStamped")]


def flight():
    messages, events, imu, poses = [], [], [], []  # messages: (log time, topic, data)
    for m in range(EVENT_MESSAGES):
        stamp = BASE + m * 10_000_000 + 333
        n = (m * 7) % 23
        w = Cdr().header(stamp, "cam" + "_" * (m % 4)).put("I", HEIGHT).put("I", WIDTH).put("I", n)
        for k in range(n):
            t = stamp + k * 37003 + (k * k * 13) % 999
            x, y, p = (m * 31 + k * 17) % WIDTH, (m * 11 + k * 5) % HEIGHT, (m + k) % 2
            w.put("H", x).put("H", y).time(t).put("B", p)
            events.append([t // 1000, x, y, p])
        messages.append((stamp + 2_000_000 + m, 0, bytes(w.b)))
    for i in range(IMU_SAMPLES):
        stamp = BASE + i * 4_000_123
        log_time = stamp + 150_000 + i
        g = [0.01 * i - 0.3, -0.002 * i, 0.5 - 0.0125 * i]
        a = [0.05 * i, -9.81 + 0.001 * i, 0.3 - 0.02 * i]
        w = Cdr().header(0 if i == 7 else stamp, "imu_link")  # sample 7: the log time
        for v in [0, 0, 0, 1] + [float(i + j) for j in range(9)] + g + [float(-j) for j in range(9)] + a + \
                [j * 0.5 for j in range(9)]:
            w.put("d", v)
        imu.append([(log_time if i == 7 else stamp) // 1000] + g + a)
        messages.append((log_time, 1, bytes(w.b)))
    for i in range(POSES):
        stamp = BASE + i * 8_000_017 + 5_000_000
        pos = [0.1 * i, -0.05 * i, 12.5 + 0.25 * i]
        q = [v / 5 for v in QUADS[i % 4]]
        w = Cdr().header(stamp, "world")
        for v in pos + q:
            w.put("d", v)
        poses.append([stamp // 1000] + pos + q)
        messages.append((stamp + 1000, 2, bytes(w.b)))
    messages.sort(key=lambda m: m[0])
    return messages, events, imu, poses


def create(path, topic_ids):
    if os.path.exists(path):
        os.remove(path)
    db = sqlite3.connect(path)
    db.execute("CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
               "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL)")
    db.execute("CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, "
               "timestamp INTEGER NOT NULL, data BLOB NOT NULL)")
    db.execute("CREATE INDEX timestamp_idx ON messages (timestamp ASC)")
    for t, (name, type_) in enumerate(TOPICS):
        db.execute("INSERT INTO topics VALUES (?, ?, ?, 'cdr', '')", (topic_ids[t], name, type_))
    return db


def fill(db, messages, topic_ids):
    for log_time, topic, data in messages:
        db.execute("INSERT INTO messages(topic_id, timestamp, data) VALUES (?, ?, ?)",
                   (topic_ids[topic], log_time, data))
    db.commit()
    db.close()


def csv(path, header, rows):
    with open(path, "w") as f:
        f.write(header + "\n" + "".join(",".join(repr(v) for v in r) + "\n" for r in rows))


def main():
    out = sys.argv[1]
    messages, events, imu, poses = flight()
    bag = os.path.join(out, "flight_bag")
    os.makedirs(bag, exist_ok=True)
    half = len(messages) // 2
    ids = [[1, 2, 3], [3, 1, 2]]  # the second file numbers its topics otherwise
    fill(create(os.path.join(bag, "flight_bag_0.db3"), ids[0]), messages[:half], ids[0])
    fill(create(os.path.join(bag, "flight_bag_1.db3"), ids[1]), messages[half:], ids[1])
    with open(os.path.join(bag, "metadata.yaml"), "w") as f:
        f.write("rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n")
        f.write(f"  message_count: {len(messages)}\n  topics_with_message_count:\n")
        for t, (name, type_) in enumerate(TOPICS):
            count = sum(1 for m in messages if m[1] == t)
            f.write(f"    - topic_metadata:\n        name: {name}\n        type: {type_}\n"
                    f"        serialization_format: cdr\n        offered_qos_profiles: \"\"\n"
                    f"      message_count: {count}\n")
        f.write("  compression_format: \"\"\n  compression_mode: \"\"\n")
        f.write("  relative_file_paths:\n    - flight_bag_0.db3\n    - flight_bag_1.db3\n")
    fill(create(os.path.join(out, "flight.db3"), [1, 2, 3]), messages, [1, 2, 3])
    csv(os.path.join(out, "flight_db3.events.csv"), "t,x,y,p", events)
    csv(os.path.join(out, "flight_db3.imu.csv"), "t,gx,gy,gz,ax,ay,az", imu)
    csv(os.path.join(out, "flight_db3.poses.csv"), "t,px,py,pz,qx,qy,qz,qw", poses)


if __name__ == "__main__":
    main()
