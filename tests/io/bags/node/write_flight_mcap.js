// A simulated flight as ROS 2 messages in MCAP files written by @mcap/core, for
// tests/io/recordings/ros2_flight_test.cpp: `node write_flight_mcap.js OUT_DIR`. The CDR bytes
// are encoded here, from the CDR rules, independently of evalt's decoders: a 4-byte
// encapsulation header (00 01 00 00, little-endian), then each primitive aligned to its size
// counted from the byte after that header; a string is a uint32 length that counts its NUL, a
// sequence a uint32 count. The flight is the formula of tests/io/bags/write_db3_flight.py:
// keep the two in step. Beside each MCAP file, what a reader must read from it:
// NAME.events.csv (t,x,y,p), NAME.imu.csv (t,gx,gy,gz,ax,ay,az), NAME.poses.csv
// (t,px,py,pz,qx,qy,qz,qw); times in microseconds, nanoseconds floored.
"use strict";
const fs = require("fs");
const path = require("path");
const { McapWriter, McapStreamReader, TempBuffer } = require("@mcap/core");
const lz4 = require("lz4js");
const zstd = require("@foxglove/wasm-zstd");

// ---- CDR ----
class Cdr {
  constructor() {
    this.bytes = [0x00, 0x01, 0x00, 0x00];
  }
  align(n) {
    while ((this.bytes.length - 4) % n !== 0) this.bytes.push(0);
  }
  raw(n, write) {
    this.align(n);
    const b = new DataView(new ArrayBuffer(n));
    write(b);
    for (let i = 0; i < n; i++) this.bytes.push(b.getUint8(i));
    return this;
  }
  u8(v) { return this.raw(1, (b) => b.setUint8(0, v)); }
  u16(v) { return this.raw(2, (b) => b.setUint16(0, v, true)); }
  u32(v) { return this.raw(4, (b) => b.setUint32(0, v, true)); }
  i32(v) { return this.raw(4, (b) => b.setInt32(0, v, true)); }
  f64(v) { return this.raw(8, (b) => b.setFloat64(0, v, true)); }
  string(s) {
    const text = new TextEncoder().encode(s);
    this.u32(text.length + 1);
    for (const c of text) this.bytes.push(c);
    this.bytes.push(0);
    return this;
  }
  time(ns) { return this.i32(Number(ns / 1000000000n)).u32(Number(ns % 1000000000n)); }
  header(ns, frame) { return this.time(ns).string(frame); }
  data() { return new Uint8Array(this.bytes); }
}

// ---- the flight (the same formula in write_db3_flight.py) ----
const BASE = 1700000000123456789n;
const EVENT_MESSAGES = 24, IMU_SAMPLES = 60, POSES = 30, WIDTH = 240, HEIGHT = 180;
const QUADS = [[0, 0, 0, 5], [1, 2, 2, 4], [2, 1, 4, 2], [4, 2, 1, 2]];

function flight() {
  const messages = [];  // { topic, logTime, data }
  const events = [], imu = [], poses = [];
  for (let m = 0; m < EVENT_MESSAGES; m++) {
    const stamp = BASE + BigInt(m) * 10000000n + 333n;
    const n = (m * 7) % 23;
    const w = new Cdr().header(stamp, "cam" + "_".repeat(m % 4)).u32(HEIGHT).u32(WIDTH).u32(n);
    for (let k = 0; k < n; k++) {
      const t = stamp + BigInt(k * 37003 + ((k * k * 13) % 999));
      const x = (m * 31 + k * 17) % WIDTH, y = (m * 11 + k * 5) % HEIGHT, p = (m + k) % 2;
      w.u16(x).u16(y).time(t).u8(p);
      events.push([t / 1000n, x, y, p]);
    }
    messages.push({ topic: 0, logTime: stamp + 2000000n + BigInt(m), data: w.data() });
  }
  for (let i = 0; i < IMU_SAMPLES; i++) {
    const stamp = BASE + BigInt(i) * 4000123n;
    const logTime = stamp + 150000n + BigInt(i);
    const g = [0.01 * i - 0.3, -0.002 * i, 0.5 - 0.0125 * i];
    const a = [0.05 * i, -9.81 + 0.001 * i, 0.3 - 0.02 * i];
    // Sample 7 leaves its stamp zero: it takes the log time.
    const w = new Cdr().header(i === 7 ? 0n : stamp, "imu_link");
    w.f64(0).f64(0).f64(0).f64(1);
    for (let j = 0; j < 9; j++) w.f64(i + j);
    g.forEach((v) => w.f64(v));
    for (let j = 0; j < 9; j++) w.f64(-j);
    a.forEach((v) => w.f64(v));
    for (let j = 0; j < 9; j++) w.f64(j * 0.5);
    imu.push([(i === 7 ? logTime : stamp) / 1000n, ...g, ...a]);
    messages.push({ topic: 1, logTime, data: w.data() });
  }
  for (let i = 0; i < POSES; i++) {
    const stamp = BASE + BigInt(i) * 8000017n + 5000000n;
    const pos = [0.1 * i, -0.05 * i, 12.5 + 0.25 * i];
    const q = QUADS[i % 4].map((v) => v / 5);
    const w = new Cdr().header(stamp, "world");
    pos.forEach((v) => w.f64(v));
    q.forEach((v) => w.f64(v));
    poses.push([stamp / 1000n, ...pos, ...q]);
    messages.push({ topic: 2, logTime: stamp + 1000n, data: w.data() });
  }
  messages.sort((a, b) => (a.logTime < b.logTime ? -1 : a.logTime > b.logTime ? 1 : 0));
  return { messages, events, imu, poses };
}

const TOPICS = [
  { topic: "/dvs/events", schema: "dvs_msgs/msg/EventArray" },
  { topic: "/dvs/imu", schema: "sensor_msgs/msg/Imu" },
  { topic: "/mocap/pose", schema: "geometry_msgs/msg/PoseStamped" },
];

function csv(file, header, rows) {
  fs.writeFileSync(file, header + "\n" + rows.map((r) => r.map(String).join(",")).join("\n") + "\n");
}

function writeExpected(base, f, keep) {
  // keep(topic, index within topic): whether that message is in the file.
  const kept = [new Set(), new Set(), new Set()];
  for (const m of f.messages) if (keep(m)) kept[m.topic].add(m);
  let e = [];
  let k = 0;
  for (let m = 0; m < EVENT_MESSAGES; m++) {
    const n = (m * 7) % 23;
    const msg = f.messages.filter((x) => x.topic === 0)[m];
    if (kept[0].has(msg)) e = e.concat(f.events.slice(k, k + n));
    k += n;
  }
  const topicRows = (topic, rows) => f.messages.filter((x) => x.topic === topic).map((x, i) => [x, rows[i]])
    .filter(([x]) => kept[topic].has(x)).map(([, r]) => r);
  csv(base + ".events.csv", "t,x,y,p", e);
  csv(base + ".imu.csv", "t,gx,gy,gz,ax,ay,az", topicRows(1, f.imu));
  csv(base + ".poses.csv", "t,px,py,pz,qx,qy,qz,qw", topicRows(2, f.poses));
}

async function write(f, options) {
  const buffer = new TempBuffer();
  const writer = new McapWriter({ writable: buffer, ...options });
  await writer.start({ profile: "ros2", library: "evalt-test" });
  const channelIds = [];
  for (const t of TOPICS) {
    const text = new TextEncoder().encode(`# ${t.schema}\n`);
    const schemaId = await writer.registerSchema({ name: t.schema, encoding: "ros2msg", data: text });
    channelIds.push(await writer.registerChannel({ topic: t.topic, schemaId, messageEncoding: "cdr", metadata: new Map() }));
  }
  let sequence = 0;
  for (const m of f.messages) {
    await writer.addMessage({ channelId: channelIds[m.topic], sequence: sequence++, logTime: m.logTime,
                              publishTime: m.logTime, data: m.data });
  }
  await writer.end();
  return buffer.get();
}

const withoutSummary = {
  useStatistics: false, useSummaryOffsets: false, repeatSchemas: false, repeatChannels: false,
  useAttachmentIndex: false, useMetadataIndex: false, useMessageIndex: false, useChunkIndex: false,
};

async function main() {
  const out = process.argv[2];
  fs.mkdirSync(out, { recursive: true });
  await zstd.isLoaded;
  const f = flight();
  const zstdChunk = (data) => ({ compression: "zstd", compressedData: zstd.compress(data, 3) });
  const lz4Chunk = (data) => ({ compression: "lz4", compressedData: lz4.compress(data) });
  const files = {
    flight: { chunkSize: 4096 },
    flight_zstd: { chunkSize: 4096, compressChunk: zstdChunk },
    flight_lz4: { chunkSize: 4096, compressChunk: lz4Chunk },
  };
  for (const [name, options] of Object.entries(files)) {
    fs.writeFileSync(path.join(out, name + ".mcap"), await write(f, options));
    writeExpected(path.join(out, name), f, () => true);
  }
  // Cut off: no summary, and the file ends at 60 % of its bytes, inside a chunk. What is whole
  // is what @mcap/core's own stream reader yields from those bytes.
  const full = await write(f, { chunkSize: 4096, compressChunk: zstdChunk, ...withoutSummary });
  const cut = full.slice(0, Math.floor(full.length * 0.6));
  fs.writeFileSync(path.join(out, "flight_cut.mcap"), cut);
  const reader = new McapStreamReader({ decompressHandlers: { zstd: (b, size) => zstd.decompress(b, Number(size)) } });
  reader.append(cut);
  const whole = new Set();
  for (let r; (r = reader.nextRecord());) if (r.type === "Message") whole.add(Number(r.sequence));
  if (whole.size === 0 || whole.size === f.messages.length) throw new Error("the cut keeps " + whole.size);
  const index = new Map(f.messages.map((m, i) => [m, i]));
  writeExpected(path.join(out, "flight_cut"), f, (m) => whole.has(index.get(m)));
}

main().catch((e) => {
  console.error(e);
  process.exit(1);
});
