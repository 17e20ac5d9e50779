#!/usr/bin/env python3
"""Writes rosbag2 SQLite bags with Python's own sqlite3, for tests/io/bags/ros2_sqlite_test.cpp:
`write_db3_bag.py OUT_DIR`. The tables are rosbag2's; the payloads and times follow the formula
that the C++ test recomputes (expected_payload there): keep the two in step."""
import os
import sqlite3
import sys

TOPICS = [("/dvs/events", "dvs_msgs/msg/EventArray"), ("/dvs/imu", "sensor_msgs/msg/Imu"),
          ("/range", "sensor_msgs/msg/Range")]
MESSAGES = 60


def payload(i, t):
    return bytes([0, 1, 0, 0]) + bytes((i * 29 + j * 3 + t) & 0xFF for j in range((i * 17) % 90 + 1))


def timestamp(i):
    # Written out of time order by pairs, so that reading by timestamp differs from by id.
    return 1_700_000_000_000_000_000 + (i ^ 1) * 1_000_000


def create(path, topic_ids, serialization="cdr", with_index=True):
    if os.path.exists(path):
        os.remove(path)
    db = sqlite3.connect(path)
    db.execute("CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
               "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL)")
    db.execute("CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, "
               "timestamp INTEGER NOT NULL, data BLOB NOT NULL)")
    if with_index:
        db.execute("CREATE INDEX timestamp_idx ON messages (timestamp ASC)")
    for t, (name, type_) in enumerate(TOPICS):
        db.execute("INSERT INTO topics VALUES (?, ?, ?, ?, '')", (topic_ids[t], name, type_, serialization))
    return db


def main():
    out = sys.argv[1]
    bag = os.path.join(out, "bag")
    os.makedirs(bag, exist_ok=True)
    # Split in two files, whose topic ids differ, as a recorder that split its bag might.
    ids = [[1, 2, 3], [7, 5, 6]]
    counts = [0] * len(TOPICS)
    for part in range(2):
        db = create(os.path.join(bag, f"bag_{part}.db3"), ids[part])
        for i in range(part * MESSAGES // 2, (part + 1) * MESSAGES // 2):
            t = i % 3
            counts[t] += 1
            db.execute("INSERT INTO messages(topic_id, timestamp, data) VALUES (?, ?, ?)",
                       (ids[part][t], timestamp(i), payload(i, t)))
        db.commit()
        db.close()
    with open(os.path.join(bag, "metadata.yaml"), "w") as f:
        f.write("rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n")
        f.write("  duration:\n    nanoseconds: 59000000\n")
        f.write("  starting_time:\n    nanoseconds_since_epoch: 1700000000000000000\n")
        f.write(f"  message_count: {MESSAGES}\n  topics_with_message_count:\n")
        for t, (name, type_) in enumerate(TOPICS):
            f.write(f"    - topic_metadata:\n        name: {name}\n        type: {type_}\n"
                    f"        serialization_format: cdr\n        offered_qos_profiles: \"\"\n"
                    f"      message_count: {counts[t]}\n")
        f.write("  compression_format: \"\"\n  compression_mode: \"\"\n")
        f.write("  relative_file_paths:\n    - bag_0.db3\n    - bag_1.db3\n")
    # One file on its own, without the timestamp index.
    db = create(os.path.join(out, "single.db3"), [1, 2, 3], with_index=False)
    for i in range(MESSAGES):
        db.execute("INSERT INTO messages(topic_id, timestamp, data) VALUES (?, ?, ?)",
                   (1 + i % 3, timestamp(i), payload(i, i % 3)))
    db.commit()
    db.close()
    # Damaged: another serialization; a message (row id 3) on a topic the table lacks.
    create(os.path.join(out, "json.db3"), [1, 2, 3], serialization="json").commit()
    db = create(os.path.join(out, "bad_topic.db3"), [1, 2, 3])
    for i, topic in enumerate([1, 2, 99]):
        db.execute("INSERT INTO messages(topic_id, timestamp, data) VALUES (?, ?, ?)", (topic, i, b"\0\1\0\0"))
    db.commit()
    db.close()
    with open(os.path.join(out, "not_sqlite.db3"), "wb") as f:
        f.write(b"this is not a database, only text of some length " * 40)
    mcap_bag = os.path.join(out, "mcap_bag")
    os.makedirs(mcap_bag, exist_ok=True)
    with open(os.path.join(mcap_bag, "metadata.yaml"), "w") as f:
        f.write("rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: mcap\n"
                "  relative_file_paths:\n    - mcap_bag_0.mcap\n")


if __name__ == "__main__":
    main()
