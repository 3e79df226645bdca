#!/usr/bin/env node
// @brief Self-test of check.mjs: writes an MCAP with @mcap/core's McapWriter (chunked; zstd and
// uncompressed chunks alternate), schemas = the evfuse IDL texts as the recorder embeds them
// (idl/*.idl with `#include "Header.idl"` replaced by Header.idl's text, as idl/embed_idl.cmake
// does), messages serialized by @foxglove/omgidl-serialization's MessageWriter (CDR_LE, XCDR1).
// Then: check.mjs must pass it with an expect file, must flag a wrong expectation (exit 1), and
// must reject corrupted and truncated copies. Also decodes a golden ServiceHealth payload that the
// project's fastddsgen types + Fast CDR 1.0.26 (DDS_CDR) produced, to pin XCDR1 alignment.
//
//   node tests/mcap_check/selftest.mjs [--keep]     (exit 0 only when every case passes)
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { createRequire } from "node:module";
import { spawnSync } from "node:child_process";
import { fileURLToPath } from "node:url";
import { McapWriter, TempBuffer } from "@mcap/core";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader, MessageWriter } from "@foxglove/omgidl-serialization";

const here = path.dirname(fileURLToPath(import.meta.url));
const idlDir = path.resolve(here, "../../idl");
const checkScript = path.join(here, "check.mjs");
const keep = process.argv.includes("--keep");

let passed = 0;
let failed = 0;
function ok(cond, name, detail) {
  if (cond) {
    passed++;
    console.log(`PASS ${name}`);
  } else {
    failed++;
    console.log(`FAIL ${name}${detail !== undefined ? `: ${typeof detail === "string" ? detail : JSON.stringify(detail).slice(0, 2000)}` : ""}`);
  }
}

// ---- schemas: exactly the text the C++ recorder embeds ------------------------------------
const headerIdl = fs.readFileSync(path.join(idlDir, "Header.idl"), "utf8");
function schemaText(name) {
  const text = fs.readFileSync(path.join(idlDir, `${name}.idl`), "utf8");
  const inlined = text.replace('#include "Header.idl"\n', headerIdl);
  if (inlined === text) throw new Error(`${name}.idl has no '#include "Header.idl"' line`);
  return inlined;
}
const ALL = {
  Image: "Image",
  EventPacket: "EventPacket",
  Triggers: "TriggerPacket",
  Detections: "DetectionList",
  FusedObjects: "FusedObjectList",
  Extrinsic: "ExtrinsicCalibration",
  Health: "ServiceHealth",
};
for (const [file, root] of Object.entries(ALL)) {
  let defs;
  try {
    defs = parseIDL(schemaText(file));
  } catch (e) {
    ok(false, `parseIDL accepts inlined ${file}.idl`, e.message);
    continue;
  }
  ok(defs.some((d) => d.name === `evfuse::msg::${root}` && d.aggregatedKind === "struct"), `parseIDL accepts inlined ${file}.idl (root evfuse::msg::${root})`);
}

// ---- golden Fast CDR payload (XCDR1: 8-byte members aligned to 8 from after the header) -----
{
  const hex =
    "0001000015cd853dfe9c9717290000000000000007000000000000000e0000007267625f636170747572655f30" +
    "0000000900000064656772616465640000000000000000000000000000f03f00000000008039400000000000000a40" +
    "0000000000802340cb04fb711f01000003000000000000000000000000000000ffffffffffffffff08000000" +
    "6b3d7620783d3100";
  const bytes = Uint8Array.from(Buffer.from(hex, "hex"));
  const defs = parseIDL(schemaText("Health"));
  const m = new MessageReader("evfuse::msg::ServiceHealth", defs).readMessage(bytes);
  const want = {
    "header.stamp_ns": 1700000000123456789n, "header.seq": 41n, "header.sensor_id": 7, "header.reserved": 0,
    service: "rgb_capture_0", state: "degraded", period_s: 1.0, rate_hz: 25.5, latency_p50_ms: 3.25,
    latency_p99_ms: 9.75, processed: 1234567890123n, drops: 3n, errors: 0n, overwritten: 18446744073709551615n,
    detail: "k=v x=1",
  };
  const bad = Object.entries(want).filter(([k, v]) => k.split(".").reduce((o, p) => o[p], m) !== v);
  ok(bad.length === 0, "MessageReader decodes a Fast CDR 1.0.26 (DDS_CDR) ServiceHealth payload", bad.map(([k]) => k));
  const re = new MessageWriter("evfuse::msg::ServiceHealth", defs).writeMessage(m);
  ok(Buffer.compare(Buffer.from(re), Buffer.from(bytes)) === 0, "MessageWriter re-encodes it byte-identically to Fast CDR");
}

// ---- write the test recording ---------------------------------------------------------------
function zstdCompressor() {
  try {
    // The zstd build that @mcap/support decompresses with (its own dependency, pinned by the lock).
    const req = createRequire(createRequire(import.meta.url).resolve("@mcap/support"));
    const zstd = req("@foxglove/wasm-zstd");
    return zstd;
  } catch {
    return undefined;
  }
}

const IMAGE_BYTES = 6912000;
const EVENTS = 65536;
function imageMsg(seq) {
  const width = 640;
  const height = 480;
  const dataSize = width * height * 3;
  const data = new Uint8Array(IMAGE_BYTES);
  for (let i = 0; i < dataSize; i++) data[i] = ((i * 7) ^ (i >> 9) ^ (seq * 31)) & 0xff;
  let sum = 0;
  for (let i = 0; i < dataSize; i++) sum += data[i];
  return {
    msg: {
      header: { stamp_ns: 1700000000000000000n + BigInt(seq) * 40000000n, seq: BigInt(seq), sensor_id: 1, reserved: 0 },
      checksum: 0xfedcba9876543210n + BigInt(seq),
      sensor_t_us: -5n - BigInt(seq),
      width,
      height,
      step: width * 3,
      encoding: 1,
      data_size: dataSize,
      source_frame_id: 1000 + seq,
      data,
    },
    sum,
  };
}
function eventMsg(seq) {
  const count = 1000 + seq;
  const events = new Array(EVENTS);
  for (let i = 0; i < EVENTS; i++) {
    events[i] = i < count
      ? { t_us: 9000000000n + BigInt(i), x: (i * 3) % 1280, y: (i * 5) % 720, polarity: i & 1, reserved: new Uint8Array(3) }
      : { t_us: 0n, x: 0, y: 0, polarity: 0, reserved: new Uint8Array(3) };
  }
  return {
    header: { stamp_ns: 1700000000000000000n + BigInt(seq) * 1000000n, seq: BigInt(seq), sensor_id: 2, reserved: 0 },
    t_begin_us: 9000000000n,
    t_end_us: 9000001000n,
    width: 1280,
    height: 720,
    count,
    dropped: seq,
    events,
  };
}
function healthMsg(seq) {
  return {
    header: { stamp_ns: 1700000000000000000n + BigInt(seq) * 1000000000n, seq: BigInt(seq), sensor_id: 0, reserved: 0 },
    service: `rgb_capture_${seq}`,
    state: seq % 2 === 0 ? "running" : "degraded",
    period_s: 1.0,
    rate_hz: 25.0 + seq,
    latency_p50_ms: 3.5,
    latency_p99_ms: 9.25,
    processed: 100n * BigInt(seq),
    drops: BigInt(seq),
    errors: 0n,
    overwritten: 18446744073709551615n,
    detail: `frames=${seq} key=value`,
  };
}

const tmp = fs.mkdtempSync(path.join(os.tmpdir(), "evfuse-mcap-selftest-"));
const file = path.join(tmp, "test.mcap");
const zstd = zstdCompressor();
if (zstd) await zstd.isLoaded;
let chunkNo = 0;
const compressions = new Set();
const buffer = new TempBuffer();
const writer = new McapWriter({
  writable: buffer,
  useChunks: true,
  useStatistics: true,
  useChunkIndex: true,
  useMessageIndex: true,
  useSummaryOffsets: true,
  chunkSize: 1024 * 1024,
  compressChunk: (chunkData) => {
    // Every third chunk uncompressed, the rest zstd, so both reading paths are exercised.
    if (zstd && chunkNo++ % 3 !== 2) {
      compressions.add("zstd");
      return { compression: "zstd", compressedData: new Uint8Array(zstd.compress(chunkData, 3)) };
    }
    compressions.add("none");
    return { compression: "", compressedData: chunkData };
  },
});
await writer.start({ profile: "", library: "evfuse mcap_check selftest" });

const topics = {
  "evfuse/rgb/image": { file: "Image", root: "evfuse::msg::Image" },
  "evfuse/events/packets": { file: "EventPacket", root: "evfuse::msg::EventPacket" },
  "evfuse/health": { file: "Health", root: "evfuse::msg::ServiceHealth" },
};
for (const t of Object.values(topics)) {
  const text = schemaText(t.file);
  t.writer = new MessageWriter(t.root, parseIDL(text)); // default: CDR_LE, header 00 01 00 00
  const schemaId = await writer.registerSchema({ name: t.root, encoding: "omgidl", data: new TextEncoder().encode(text) });
  t.channelId = -1;
  t.schemaId = schemaId;
}
for (const [topic, t] of Object.entries(topics)) {
  t.channelId = await writer.registerChannel({ topic, schemaId: t.schemaId, messageEncoding: "cdr", metadata: new Map() });
}
const N_IMAGE = 3;
const N_EVENTS = 4;
const N_HEALTH = 5;
const imageSums = [];
let firstEncap;
let t0 = 1700000000000000000n;
const add = async (t, seq, msg, logTime) => {
  const data = t.writer.writeMessage(msg);
  firstEncap ??= Buffer.from(data.subarray(0, 4)).toString("hex");
  await writer.addMessage({ channelId: t.channelId, sequence: seq, logTime, publishTime: logTime - 7n, data });
};
for (let i = 0; i < Math.max(N_IMAGE, N_EVENTS, N_HEALTH); i++) {
  const ts = t0 + BigInt(i) * 40000000n;
  if (i < N_IMAGE) {
    const { msg, sum } = imageMsg(i);
    imageSums.push(sum);
    await add(topics["evfuse/rgb/image"], i, msg, ts);
  }
  if (i < N_EVENTS) await add(topics["evfuse/events/packets"], i, eventMsg(i), ts + 1000n);
  if (i < N_HEALTH) await add(topics["evfuse/health"], i, healthMsg(i), ts + 2000n);
}
await writer.end();
fs.writeFileSync(file, buffer.get());
ok(firstEncap === "00010000", "MessageWriter emits the CDR_LE encapsulation header 00 01 00 00", firstEncap);
console.log(`# wrote ${file}: ${buffer.get().byteLength} bytes, chunk compression ${[...compressions].join("+")}`);

// ---- run check.mjs ------------------------------------------------------------------------
function runCheck(mcap, expectObj) {
  const args = [checkScript, mcap];
  if (expectObj) {
    const ef = path.join(tmp, `expect-${Math.random().toString(36).slice(2)}.json`);
    fs.writeFileSync(ef, JSON.stringify(expectObj, null, 2));
    args.push("--expect", ef);
  }
  const t = Date.now();
  const r = spawnSync(process.execPath, args, { encoding: "utf8", maxBuffer: 64 * 1024 * 1024 });
  let json;
  try {
    json = JSON.parse(r.stdout);
  } catch {
    json = undefined;
  }
  return { code: r.status, json, stdout: r.stdout, stderr: r.stderr, ms: Date.now() - t };
}

const expect = {
  channels: {
    "evfuse/rgb/image": {
      messages: N_IMAGE,
      schema: "evfuse::msg::Image",
      first_log_time_ns: t0.toString(),
      first_publish_time_ns: (t0 - 7n).toString(),
      first: {
        "header.seq": "0",
        "header.stamp_ns": "1700000000000000000",
        "header.sensor_id": 1,
        checksum: (0xfedcba9876543210n).toString(),
        sensor_t_us: "-5",
        width: 640,
        height: 480,
        step: 1920,
        data_size: 921600,
        source_frame_id: 1000,
        "data.length": IMAGE_BYTES,
        "data.sum": String(imageSums[0]),
        "data.head.1": 7,
        "data.head.7": 49,
      },
      last: { "header.seq": String(N_IMAGE - 1), "data.sum": String(imageSums[N_IMAGE - 1]), "data.head.0": ((N_IMAGE - 1) * 31) & 0xff },
    },
    "evfuse/events/packets": {
      messages: N_EVENTS,
      first: {
        "header.seq": "0",
        count: 1000,
        t_end_us: "9000001000",
        "events.length": EVENTS,
        "events.head.1.x": 3,
        "events.head.1.y": 5,
        "events.head.1.t_us": "9000000001",
        "events.head.1.polarity": 1,
        "events.head.1.reserved.length": 3,
      },
      last: { count: 1000 + N_EVENTS - 1, dropped: N_EVENTS - 1 },
    },
    "evfuse/health": {
      messages: N_HEALTH,
      first: { service: "rgb_capture_0", state: "running", rate_hz: 25, overwritten: "18446744073709551615", detail: "frames=0 key=value" },
      last: { service: `rgb_capture_${N_HEALTH - 1}`, state: "running", "header.seq": String(N_HEALTH - 1), processed: String(100 * (N_HEALTH - 1)) },
    },
  },
};

{
  const r = runCheck(file, expect);
  ok(r.code === 0 && r.json?.ok === true, `check.mjs passes the recording with the expect file (${r.ms} ms)`, r.json?.errors ?? r.stderr);
  const ch = r.json?.channels ?? {};
  ok(
    Object.keys(topics).every((tp) => ch[tp] && ch[tp].stream_messages === ch[tp].indexed_messages && ch[tp].indexed_messages === ch[tp].statistics_messages),
    "stream, indexed and Statistics counts agree per channel",
  );
  ok(r.json?.summary?.chunk_indexes > 0, "summary has chunk indexes", r.json?.summary);
  ok(r.json?.data_section_crc === "checked", "data section CRC checked", r.json?.data_section_crc);
  if (keep) fs.writeFileSync(path.join(tmp, "check-output.json"), r.stdout);
}
{
  const wrong = structuredClone(expect);
  wrong.channels["evfuse/rgb/image"].first["data.sum"] = "1";
  wrong.channels["evfuse/health"].messages = 99;
  wrong.channels["evfuse/none"] = { messages: 1 };
  const r = runCheck(file, wrong);
  const paths = (r.json?.errors ?? []).map((e) => e.path ?? e.error);
  ok(
    r.code === 1 && r.json?.ok === false && paths.includes("first.data.sum") && paths.includes("messages") && paths.includes("expected topic missing"),
    "check.mjs reports wrong expectations with their paths (exit 1)",
    { code: r.code, errors: r.json?.errors },
  );
}

// ---- corrupted and truncated copies --------------------------------------------------------
const good = fs.readFileSync(file);
const flip = (name, offset) => {
  const bad = Buffer.from(good);
  bad[offset] ^= 0x5a;
  const f = path.join(tmp, `${name}.mcap`);
  fs.writeFileSync(f, bad);
  const r = runCheck(f, expect);
  ok(r.code !== 0 && r.json?.ok === false && (r.json?.errors?.length ?? 0) > 0, `check.mjs rejects a copy with one corrupted byte (${name}, offset ${offset}, exit ${r.code})`, r.json?.errors?.[0] ?? r.stderr);
};
flip("corrupt-middle", Math.floor(good.length / 2));
flip("corrupt-first-chunk", 200);
flip("corrupt-summary", good.length - 200);
{
  const f = path.join(tmp, "truncated.mcap");
  fs.writeFileSync(f, good.subarray(0, good.length - 1000));
  const r = runCheck(f);
  ok(r.code === 2 && r.json?.ok === false, `check.mjs exits 2 on a truncated copy (exit ${r.code})`, r.json?.errors);
}
{
  const r = runCheck(path.join(tmp, "does-not-exist.mcap"));
  ok(r.code === 2 && r.json?.ok === false, "check.mjs exits 2 on a missing file", r.json?.errors);
}

if (keep) console.log(`# kept ${tmp}`);
else fs.rmSync(tmp, { recursive: true, force: true });
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
