// Writes MCAP files with @mcap/core, an implementation independent of evalt's, for
// tests/io/bags/mcap_node_test.cpp: `node write_mcap.js OUT_DIR`. The payloads and times follow
// the formula that the C++ test recomputes (see expected_message there); keep the two in step.
"use strict";
const fs = require("fs");
const path = require("path");
const { McapWriter, TempBuffer } = require("@mcap/core");
const lz4 = require("lz4js");
const zstd = require("@foxglove/wasm-zstd");

const MESSAGES = 120;
const TOPICS = [
  { topic: "/dvs/events", schema: "dvs_msgs/msg/EventArray" },
  { topic: "/dvs/imu", schema: "sensor_msgs/msg/Imu" },
  { topic: "/imu", schema: "sensor_msgs/msg/Imu" },
  { topic: "/range", schema: "sensor_msgs/msg/Range" },
];

function channelOf(i) {
  return (i * 3 + Math.floor(i / 5)) % TOPICS.length;
}

// A CDR payload: the little-endian encapsulation header, then bytes of a known pattern.
function payloadOf(i, c) {
  const length = 4 + ((i * 37) % 300) + 1;
  const data = new Uint8Array(length);
  data.set([0x00, 0x01, 0x00, 0x00]);
  for (let j = 4; j < length; j++) data[j] = (i * 131 + j * 7 + c) & 0xff;
  return data;
}

function logTimeOf(i, c) {
  return 1700000000000000000n + BigInt(i) * 1000000n + BigInt(c);
}

async function write(file, options) {
  const buffer = new TempBuffer();
  const writer = new McapWriter({ writable: buffer, ...options });
  await writer.start({ profile: "ros2", library: "evalt-test" });
  const schemaIds = new Map();
  const channelIds = [];
  for (const t of TOPICS) {
    if (!schemaIds.has(t.schema)) {
      const text = new TextEncoder().encode(`# ${t.schema}\nint32 field\n`);
      schemaIds.set(t.schema, await writer.registerSchema({ name: t.schema, encoding: "ros2msg", data: text }));
    }
    channelIds.push(
      await writer.registerChannel({
        topic: t.topic,
        schemaId: schemaIds.get(t.schema),
        messageEncoding: "cdr",
        metadata: new Map([["offered_qos_profiles", ""]]),
      }),
    );
  }
  for (let i = 0; i < MESSAGES; i++) {
    const c = channelOf(i);
    const logTime = logTimeOf(i, c);
    await writer.addMessage({
      channelId: channelIds[c],
      sequence: i,
      logTime,
      publishTime: logTime + 5n,
      data: payloadOf(i, c),
    });
  }
  await writer.end();
  fs.writeFileSync(file, buffer.get());
}

const withoutSummary = {
  useStatistics: false,
  useSummaryOffsets: false,
  repeatSchemas: false,
  repeatChannels: false,
  useAttachmentIndex: false,
  useMetadataIndex: false,
  useMessageIndex: false,
  useChunkIndex: false,
};

async function main() {
  const out = process.argv[2];
  fs.mkdirSync(out, { recursive: true });
  await zstd.isLoaded;
  const zstdChunk = (data) => ({ compression: "zstd", compressedData: zstd.compress(data, 3) });
  const lz4Chunk = (data) => ({ compression: "lz4", compressedData: lz4.compress(data) });
  await write(path.join(out, "unchunked.mcap"), { useChunks: false });
  await write(path.join(out, "chunked.mcap"), { chunkSize: 2048 });
  await write(path.join(out, "zstd.mcap"), { chunkSize: 4096, compressChunk: zstdChunk });
  await write(path.join(out, "lz4.mcap"), { chunkSize: 4096, compressChunk: lz4Chunk });
  await write(path.join(out, "zstd_no_summary.mcap"), { chunkSize: 4096, compressChunk: zstdChunk, ...withoutSummary });
  await write(path.join(out, "unchunked_no_summary.mcap"), { useChunks: false, ...withoutSummary });
}

main().catch((e) => {
  console.error(e);
  process.exit(1);
});
