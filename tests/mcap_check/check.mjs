#!/usr/bin/env node
// @brief Independent checker of evfuse MCAP recordings, built only on third-party readers
// (@mcap/core, @mcap/support, @foxglove/omgidl-parser, @foxglove/omgidl-serialization).
//
//   node tests/mcap_check/check.mjs FILE.mcap [--expect EXPECT.json]
//
// Prints one JSON object on stdout. Exit 0: every check passed; 1: the file was read but a check
// (or an expectation) failed; 2: the file could not be read as MCAP (I/O error, bad magic, CRC
// mismatch, a reader threw). See README.md for the checks and the expect-file format.
import fs from "node:fs";
import zlib from "node:zlib";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader, MessageWriter } from "@foxglove/omgidl-serialization";

const READ_BLOCK = 16 * 1024 * 1024;
const TYPED_HEAD = 8;
const STRUCT_HEAD = 2;

const errors = [];
const warnings = [];
let unreadable = false;
const err = (msg, extra = {}) => errors.push({ error: msg, ...extra });
const fatal = (msg, extra = {}) => {
  unreadable = true;
  err(msg, extra);
};

function usage() {
  process.stderr.write("usage: node check.mjs FILE.mcap [--expect EXPECT.json]\n");
  process.exit(2);
}

function parseArgs(argv) {
  const args = { file: undefined, expect: undefined };
  for (let i = 0; i < argv.length; i++) {
    if (argv[i] === "--expect") {
      if (i + 1 >= argv.length) usage();
      args.expect = argv[++i];
    } else if (argv[i].startsWith("--")) {
      usage();
    } else if (args.file === undefined) {
      args.file = argv[i];
    } else {
      usage();
    }
  }
  if (args.file === undefined) usage();
  return args;
}

// ---------------------------------------------------------------------------------------------
// Decoded-message summaries
// ---------------------------------------------------------------------------------------------

const isTypedArray = (v) => ArrayBuffer.isView(v) && !(v instanceof DataView);

function scalar(v) {
  if (typeof v === "bigint") return v.toString();
  if (typeof v === "number" && !Number.isFinite(v)) return String(v);
  return v;
}

function typedSummary(arr) {
  const big = arr instanceof BigInt64Array || arr instanceof BigUint64Array;
  const integer = !(arr instanceof Float32Array || arr instanceof Float64Array);
  let sum;
  if (big) {
    let s = 0n;
    for (let i = 0; i < arr.length; i++) s += arr[i];
    sum = s.toString();
  } else if (integer) {
    // Exact while below 2^53 (a 6.9 MB octet array sums to at most 1.8e9); BigInt beyond.
    let s = 0;
    let sb = 0n;
    for (let i = 0; i < arr.length; i++) {
      s += arr[i];
      if (s > 2 ** 52 || s < -(2 ** 52)) {
        sb += BigInt(s);
        s = 0;
      }
    }
    sum = (sb + BigInt(s)).toString();
  } else {
    let s = 0;
    for (let i = 0; i < arr.length; i++) s += arr[i];
    sum = String(s);
  }
  return { length: arr.length, sum, head: Array.from(arr.subarray(0, TYPED_HEAD), scalar) };
}

function summarize(v) {
  if (v === null || v === undefined) return v ?? null;
  if (isTypedArray(v)) return typedSummary(v);
  if (Array.isArray(v)) {
    const primitive = v.length > 0 && v.every((x) => x === null || typeof x !== "object");
    return {
      length: v.length,
      head: v.slice(0, primitive ? TYPED_HEAD : STRUCT_HEAD).map(summarize),
    };
  }
  if (typeof v === "object") {
    const out = {};
    for (const [k, x] of Object.entries(v)) out[k] = summarize(x);
    return out;
  }
  return scalar(v);
}

// Strings longer than their IDL bound (string<N>) are not caught by the reader; check them here.
function checkStringBounds(value, fields, defsByName, path, where) {
  for (const f of fields) {
    if (f.isConstant === true) continue;
    const v = value?.[f.name];
    const p = path ? `${path}.${f.name}` : f.name;
    if (f.isComplex === true) {
      const def = defsByName.get(f.type);
      if (!def || def.aggregatedKind !== "struct") continue;
      if (f.isArray === true) {
        if (Array.isArray(v) && v.length > 0) {
          // Bounds are per type; the first and last elements are enough to catch a systematic fault.
          checkStringBounds(v[0], def.definitions, defsByName, `${p}.0`, where);
          checkStringBounds(v[v.length - 1], def.definitions, defsByName, `${p}.${v.length - 1}`, where);
        }
      } else {
        checkStringBounds(v, def.definitions, defsByName, p, where);
      }
    } else if (f.type === "string" && f.upperBound !== undefined && f.isArray !== true) {
      if (typeof v === "string" && Buffer.byteLength(v, "utf8") > f.upperBound) {
        err("bounded string longer than its bound", {
          ...where,
          path: p,
          bound: f.upperBound,
          length: Buffer.byteLength(v, "utf8"),
        });
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Readers
// ---------------------------------------------------------------------------------------------

function fileReadable(fd, size) {
  return {
    size: async () => BigInt(size),
    read: async (offset, length) => {
      const off = Number(offset);
      const len = Number(length);
      if (off < 0 || len < 0 || off + len > size) {
        throw new Error(`read out of range: offset ${off} length ${len} size ${size}`);
      }
      const buf = Buffer.allocUnsafe(len);
      let done = 0;
      while (done < len) {
        const n = fs.readSync(fd, buf, done, len - done, off + done);
        if (n === 0) throw new Error(`short read at ${off + done}`);
        done += n;
      }
      return new Uint8Array(buf.buffer, buf.byteOffset, buf.byteLength);
    },
  };
}

const copyOf = (u8) => new Uint8Array(u8); // detaches from reader-owned (possibly reused) buffers

function sameBytes(a, b) {
  return a.byteLength === b.byteLength && Buffer.compare(Buffer.from(a.buffer, a.byteOffset, a.byteLength), Buffer.from(b.buffer, b.byteOffset, b.byteLength)) === 0;
}

// (a) The whole file through McapStreamReader (chunk CRCs validated), every record collected.
function streamPass(fd, size, decompressHandlers, dataEndOffset) {
  const reader = new McapStreamReader({ decompressHandlers, validateCrcs: true, includeChunks: true });
  const res = {
    recordCounts: {},
    schemas: new Map(),
    channels: new Map(),
    perChannel: new Map(), // id -> {count, first, last}
    messageIndexEntries: new Map(),
    statistics: undefined,
    dataEnd: undefined,
    footer: undefined,
    minLog: undefined,
    maxLog: undefined,
    dataSectionCrc: undefined,
    chunksWithoutCrc: 0,
  };
  let crc = 0;
  const buf = Buffer.allocUnsafe(READ_BLOCK);
  let pos = 0;
  const handle = (rec) => {
    res.recordCounts[rec.type] = (res.recordCounts[rec.type] ?? 0) + 1;
    switch (rec.type) {
      case "Schema":
        res.schemas.set(rec.id, { ...rec, data: copyOf(rec.data) });
        break;
      case "Channel":
        res.channels.set(rec.id, rec);
        break;
      case "Message": {
        if (!res.channels.has(rec.channelId)) {
          err("stream: message on a channel whose Channel record has not been seen", { channelId: rec.channelId });
        }
        let c = res.perChannel.get(rec.channelId);
        const snap = { logTime: rec.logTime, publishTime: rec.publishTime, sequence: rec.sequence, data: copyOf(rec.data) };
        if (!c) {
          c = { count: 0, first: snap, last: snap, order: "increasing" };
          res.perChannel.set(rec.channelId, c);
        } else if (rec.logTime < c.last.logTime) {
          c.order = "unordered";
        } else if (rec.logTime === c.last.logTime && c.order === "increasing") {
          c.order = "non-decreasing";
        }
        c.count++;
        c.last = snap;
        if (res.minLog === undefined || rec.logTime < res.minLog) res.minLog = rec.logTime;
        if (res.maxLog === undefined || rec.logTime > res.maxLog) res.maxLog = rec.logTime;
        break;
      }
      case "MessageIndex":
        res.messageIndexEntries.set(rec.channelId, (res.messageIndexEntries.get(rec.channelId) ?? 0) + rec.records.length);
        break;
      case "Statistics":
        res.statistics = rec;
        break;
      case "DataEnd":
        res.dataEnd = rec;
        break;
      case "Footer":
        res.footer = rec;
        break;
      case "Chunk":
        if (rec.uncompressedCrc === 0) res.chunksWithoutCrc++;
        break;
      default:
        break;
    }
  };
  while (pos < size) {
    const n = fs.readSync(fd, buf, 0, Math.min(READ_BLOCK, size - pos), pos);
    if (n === 0) throw new Error(`short read at ${pos}`);
    const block = buf.subarray(0, n);
    if (dataEndOffset !== undefined && pos < dataEndOffset) {
      crc = zlib.crc32(block.subarray(0, Math.min(n, dataEndOffset - pos)), crc);
    }
    pos += n;
    reader.append(new Uint8Array(block)); // append copies nothing it must keep: give it its own bytes
    for (let rec; (rec = reader.nextRecord()); ) handle(rec);
  }
  if (!reader.done()) {
    throw new Error(`stream ended without a valid footer and magic (${reader.bytesRemaining()} bytes unparsed)`);
  }
  if (dataEndOffset !== undefined) res.dataSectionCrc = crc >>> 0;
  return res;
}

// (b) McapIndexedReader over the file, readMessages() over all channels (chunk CRCs validated).
async function indexedPass(fd, size, decompressHandlers) {
  const reader = await McapIndexedReader.Initialize({ readable: fileReadable(fd, size), decompressHandlers });
  const perChannel = new Map();
  for await (const rec of reader.readMessages({ validateCrcs: true })) {
    let c = perChannel.get(rec.channelId);
    const snap = { logTime: rec.logTime, data: copyOf(rec.data) };
    if (!c) {
      c = { count: 0, first: snap, last: snap };
      perChannel.set(rec.channelId, c);
    }
    c.count++;
    c.last = snap;
  }
  return { reader, perChannel };
}

// ---------------------------------------------------------------------------------------------
// Expectations
// ---------------------------------------------------------------------------------------------

function lookup(obj, dotted) {
  let cur = obj;
  for (const part of dotted.split(".")) {
    if (cur === null || cur === undefined || typeof cur !== "object") return { found: false };
    if (!Object.prototype.hasOwnProperty.call(cur, part)) return { found: false };
    cur = cur[part];
  }
  return { found: true, value: cur };
}

function valuesEqual(expected, actual) {
  if (String(expected) === String(actual)) return true;
  // A float32 field decodes to fround(x); accept the written literal (e.g. 0.1) for it.
  const e = Number(expected);
  const a = Number(actual);
  if (typeof actual === "number" && Number.isFinite(e) && Number.isFinite(a)) {
    return Math.fround(e) === Math.fround(a) && Math.fround(a) === a;
  }
  return false;
}

function checkExpect(expect, channelsOut) {
  if (!expect || typeof expect !== "object" || typeof expect.channels !== "object") {
    err("expect file has no \"channels\" object");
    return;
  }
  for (const [topic, want] of Object.entries(expect.channels)) {
    const have = channelsOut[topic];
    if (!have) {
      err("expected topic missing", { topic });
      continue;
    }
    for (const [key, value] of Object.entries(want)) {
      if (key === "first" || key === "last") {
        for (const [path, ev] of Object.entries(value)) {
          const r = lookup(have[key], path);
          const actual = r.found ? r.value : undefined;
          if (!r.found || !valuesEqual(ev, actual)) {
            err("expectation mismatch", {
              topic,
              path: `${key}.${path}`,
              expected: ev,
              actual: r.found ? (typeof actual === "object" ? actual : String(actual)) : "(missing)",
            });
          }
        }
      } else {
        const r = lookup(have, key);
        if (!r.found || !valuesEqual(value, r.value)) {
          err("expectation mismatch", {
            topic,
            path: key,
            expected: value,
            actual: r.found ? String(r.value) : "(missing)",
          });
        }
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Main
// ---------------------------------------------------------------------------------------------

async function main() {
  const args = parseArgs(process.argv.slice(2));
  const out = { ok: false, file: args.file, channels: {}, errors, warnings };
  const finish = () => {
    out.ok = errors.length === 0;
    process.stdout.write(`${JSON.stringify(out, null, 2)}\n`);
    process.exitCode = out.ok ? 0 : unreadable ? 2 : 1;
  };

  let expect;
  if (args.expect !== undefined) {
    try {
      expect = JSON.parse(fs.readFileSync(args.expect, "utf8"));
    } catch (e) {
      fatal(`cannot read expect file ${args.expect}: ${e.message}`);
      return finish();
    }
  }

  let fd;
  let size;
  try {
    fd = fs.openSync(args.file, "r");
    size = fs.fstatSync(fd).size;
  } catch (e) {
    fatal(`cannot open file: ${e.message}`);
    return finish();
  }
  out.size_bytes = size;

  const decompressHandlers = await loadDecompressHandlers();

  // (b) first: its footer tells where the data section ends, for the data-section CRC in (a).
  let indexed;
  try {
    indexed = await indexedPass(fd, size, decompressHandlers);
  } catch (e) {
    fatal(`indexed reader failed: ${e.message}`);
  }
  let stream;
  try {
    stream = streamPass(fd, size, decompressHandlers, indexed ? Number(indexed.reader.dataEndOffset) : undefined);
  } catch (e) {
    fatal(`stream reader failed: ${e.message}`);
  }
  fs.closeSync(fd);

  if (stream) {
    out.stream_records = stream.recordCounts;
    if (stream.chunksWithoutCrc > 0) {
      warnings.push(`${stream.chunksWithoutCrc} of ${stream.recordCounts.Chunk} chunks have uncompressed_crc 0 (not validated)`);
    }
    if (!stream.statistics) err("stream: no Statistics record");
    if (!stream.dataEnd) err("stream: no DataEnd record");
    if (indexed && stream.dataEnd && stream.dataEnd.dataSectionCrc !== 0) {
      if (stream.dataEnd.dataSectionCrc !== stream.dataSectionCrc) {
        fatal("data section CRC mismatch", { expected: stream.dataEnd.dataSectionCrc, actual: stream.dataSectionCrc });
      }
      out.data_section_crc = "checked";
    } else {
      out.data_section_crc = stream?.dataEnd?.dataSectionCrc === 0 ? "absent (0)" : "not checked";
      if (stream?.dataEnd?.dataSectionCrc === 0) warnings.push("DataEnd.data_section_crc is 0 (not validated)");
    }
  }

  let stats;
  if (indexed) {
    const r = indexed.reader;
    stats = r.statistics;
    out.summary = {
      profile: r.header.profile,
      library: r.header.library,
      chunk_indexes: r.chunkIndexes.length,
      compression: [...new Set(r.chunkIndexes.map((c) => c.compression || "none"))],
      schemas: r.schemasById.size,
      channels: r.channelsById.size,
      summary_crc: r.footer.summaryCrc === 0 ? "absent (0)" : "checked",
    };
    if (r.footer.summaryCrc === 0) warnings.push("Footer.summary_crc is 0 (not validated)");
    if (r.chunkIndexes.length === 0) err("summary has no chunk indexes");
    if (!stats) {
      err("summary has no Statistics record");
    } else {
      out.statistics = {
        message_count: stats.messageCount.toString(),
        schema_count: stats.schemaCount,
        channel_count: stats.channelCount,
        chunk_count: stats.chunkCount,
        message_start_time_ns: stats.messageStartTime.toString(),
        message_end_time_ns: stats.messageEndTime.toString(),
      };
      if (stats.chunkCount !== r.chunkIndexes.length) {
        err("Statistics.chunkCount differs from the number of chunk indexes", { statistics: stats.chunkCount, chunk_indexes: r.chunkIndexes.length });
      }
      if (stats.channelCount !== r.channelsById.size) {
        err("Statistics.channelCount differs from the summary's channels", { statistics: stats.channelCount, summary: r.channelsById.size });
      }
      if (stats.schemaCount !== r.schemasById.size) {
        err("Statistics.schemaCount differs from the summary's schemas", { statistics: stats.schemaCount, summary: r.schemasById.size });
      }
      const indexedTotal = [...indexed.perChannel.values()].reduce((a, c) => a + c.count, 0);
      if (stats.messageCount !== BigInt(indexedTotal)) {
        err("Statistics.messageCount differs from the messages read", { statistics: stats.messageCount.toString(), read: indexedTotal });
      }
      if (stream && stream.minLog !== undefined) {
        if (stats.messageStartTime !== stream.minLog || stats.messageEndTime !== stream.maxLog) {
          err("Statistics message start/end time differ from the messages' log times", {
            statistics: [stats.messageStartTime.toString(), stats.messageEndTime.toString()],
            messages: [stream.minLog.toString(), stream.maxLog.toString()],
          });
        }
      }
    }
    if (stream) {
      const a = [...stream.channels.keys()].sort((x, y) => x - y).join(",");
      const b = [...r.channelsById.keys()].sort((x, y) => x - y).join(",");
      if (a !== b) err("channel ids in the data section differ from the summary's", { data: a, summary: b });
      for (const [id, ch] of r.channelsById) {
        const sc = stream.channels.get(id);
        if (sc && (sc.topic !== ch.topic || sc.schemaId !== ch.schemaId || sc.messageEncoding !== ch.messageEncoding)) {
          err("channel record in the data section differs from the summary's", { channelId: id });
        }
      }
      for (const [id, sch] of r.schemasById) {
        const ss = stream.schemas.get(id);
        if (!ss) err("summary schema never appears in the data section", { schemaId: id });
        else if (ss.name !== sch.name || ss.encoding !== sch.encoding || !sameBytes(ss.data, sch.data)) {
          err("schema record in the data section differs from the summary's", { schemaId: id });
        }
      }
    }
  }

  // Channels: prefer the summary's records; fall back to the stream's.
  const channels = indexed ? indexed.reader.channelsById : stream ? stream.channels : new Map();
  const schemas = indexed ? indexed.reader.schemasById : stream ? stream.schemas : new Map();
  const readerCache = new Map();
  const topicsSeen = new Map();
  for (const id of [...channels.keys()].sort((x, y) => x - y)) {
    const ch = channels.get(id);
    let key = ch.topic;
    if (topicsSeen.has(key)) key = `${ch.topic}#${id}`;
    topicsSeen.set(key, id);
    const where = { topic: ch.topic, channelId: id };
    const schema = schemas.get(ch.schemaId);
    const c = {
      channel_id: id,
      schema: schema?.name ?? null,
      schema_encoding: schema?.encoding ?? null,
      message_encoding: ch.messageEncoding,
    };
    out.channels[key] = c;
    const sCount = stream?.perChannel.get(id)?.count ?? 0;
    const iCount = indexed?.perChannel.get(id)?.count ?? 0;
    const stCount = stats?.channelMessageCounts.get(id);
    c.messages = stream ? sCount : iCount;
    c.stream_messages = stream ? sCount : null;
    c.indexed_messages = indexed ? iCount : null;
    c.statistics_messages = stCount === undefined ? null : Number(stCount);
    if (stream && indexed && sCount !== iCount) err("stream and indexed message counts differ", { ...where, stream: sCount, indexed: iCount });
    if (stats && stCount === undefined) err("Statistics has no channelMessageCounts entry", where);
    if (stCount !== undefined && stream && BigInt(sCount) !== stCount) {
      err("Statistics channelMessageCounts differs from the messages read", { ...where, statistics: stCount.toString(), read: sCount });
    }
    const mi = stream?.messageIndexEntries.get(id);
    if (stream && (stream.recordCounts.MessageIndex ?? 0) > 0) {
      c.message_index_entries = mi ?? 0;
      if ((mi ?? 0) !== sCount) err("MessageIndex entries differ from the messages read", { ...where, message_index: mi ?? 0, read: sCount });
    }

    if (!schema) {
      err("channel has no schema", where);
      continue;
    }
    if (schema.encoding !== "omgidl") err(`schema encoding is "${schema.encoding}", want "omgidl"`, where);
    if (ch.messageEncoding !== "cdr") err(`message encoding is "${ch.messageEncoding}", want "cdr"`, where);
    if (schema.encoding !== "omgidl" || ch.messageEncoding !== "cdr") continue;

    let rw = readerCache.get(schema.id);
    if (!rw) {
      try {
        const text = new TextDecoder("utf-8", { fatal: true }).decode(schema.data);
        const defs = parseIDL(text);
        rw = {
          defs,
          byName: new Map(defs.map((d) => [d.name ?? "", d])),
          reader: new MessageReader(schema.name, defs),
          writer: new MessageWriter(schema.name, defs, {}),
        };
      } catch (e) {
        rw = { error: e.message };
      }
      readerCache.set(schema.id, rw);
    }
    if (rw.error) {
      err("schema rejected", { ...where, schema: schema.name, reason: rw.error });
      continue;
    }
    c.root_fields = rw.byName.get(schema.name).definitions.filter((f) => f.isConstant !== true).map((f) => f.name);

    const src = stream?.perChannel.get(id) ?? indexed?.perChannel.get(id);
    if (!src) continue;
    if (stream) {
      c.log_time_order = src.order;
      if (src.order === "unordered") warnings.push(`${ch.topic}: log times decrease in file order (readers' first/last not compared)`);
    }
    // The indexed reader yields log-time order, the stream file order: compare where they agree.
    if (stream && indexed && src.order === "increasing") {
      const ic = indexed.perChannel.get(id);
      if (ic && !sameBytes(ic.first.data, src.first.data)) err("first message differs between stream and indexed readers", where);
      if (ic && !sameBytes(ic.last.data, src.last.data)) err("last message differs between stream and indexed readers", where);
    }
    c.first_log_time_ns = src.first.logTime.toString();
    c.first_publish_time_ns = src.first.publishTime !== undefined ? src.first.publishTime.toString() : null;
    c.last_log_time_ns = src.last.logTime.toString();
    for (const which of ["first", "last"]) {
      const data = src[which].data;
      const w = { ...where, message: which };
      c[`${which}_bytes`] = data.byteLength;
      if (data.byteLength < 4) {
        err("message shorter than the 4-byte CDR encapsulation header", w);
        continue;
      }
      const encap = Array.from(data.subarray(0, 4), (b) => b.toString(16).padStart(2, "0")).join(" ");
      c[`${which}_encapsulation`] = encap;
      if (data[0] !== 0x00 || data[1] !== 0x01) err(`encapsulation ${encap}: want CDR_LE (00 01 xx xx, XCDR1 plain little-endian)`, w);
      let msg;
      try {
        msg = rw.reader.readMessage(data);
      } catch (e) {
        err("CDR decode failed", { ...w, reason: e.message });
        continue;
      }
      // The decoded value re-encodes to the same size: no trailing garbage, no misread length.
      // Up to 3 bytes of end padding (a later Fast CDR pads to 4 and says so in options) are allowed.
      try {
        const need = rw.writer.calculateByteSize(msg);
        c[`${which}_cdr_size`] = need;
        const extra = data.byteLength - need;
        if (extra < 0 || extra > 3 || (extra > 0 && data.byteLength % 4 !== 0)) {
          err("message size differs from its decoded CDR size", { ...w, bytes: data.byteLength, cdr_size: need });
        }
      } catch (e) {
        err("cannot size the decoded message", { ...w, reason: e.message });
      }
      checkStringBounds(msg, rw.byName.get(schema.name).definitions, rw.byName, "", w);
      c[which] = summarize(msg);
    }
  }

  if (expect) checkExpect(expect, out.channels);
  return finish();
}

main().catch((e) => {
  errors.push({ error: `internal error: ${e.stack ?? e}` });
  unreadable = true;
  process.stdout.write(`${JSON.stringify({ ok: false, errors }, null, 2)}\n`);
  process.exitCode = 2;
});
