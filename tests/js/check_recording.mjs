// An independent reader of our recordings: the MCAP project's TypeScript reader opens the file
// and Foxglove's OMG IDL decoder decodes every message against the `omgidl` schema in the file,
// as Foxglove itself does. The decoded values are compared with what the C++ side wrote.
//
//   node check_recording.mjs FILE.mcap EXPECTED.json
//
// EXPECTED.json: {profile, library, compression, topics: {TOPIC: {schema, messages: [{sequence,
// log_time, publish_time, value}]}}}. In `value`, numbers are exact (a float32 as the double it
// widens to), 64-bit integers are decimal strings, enums their numeric value.
//
// Prints "TOPIC: N messages decoded, M equal" per topic and "N chunks"; exits 0 when everything
// matches, 1 on a mismatch (naming the first differing field), 2 when the file cannot be read.
import { open, readFile } from "node:fs/promises";

import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";

// A file handle as the random-access IReadable McapIndexedReader wants.
class FileReadable {
  constructor(handle) {
    this.handle = handle;
  }
  async size() {
    return BigInt((await this.handle.stat()).size);
  }
  async read(offset, size) {
    const out = new Uint8Array(Number(size));
    let done = 0;
    while (done < out.length) {
      const { bytesRead } = await this.handle.read(out, done, out.length - done, Number(offset) + done);
      if (bytesRead === 0) throw new Error(`short read at ${offset + BigInt(done)}`);
      done += bytesRead;
    }
    return out;
  }
}

// The oracle must be the pinned one: a stale node_modules would test something else.
async function checkPinnedVersions() {
  const pkg = JSON.parse(await readFile(new URL("./package.json", import.meta.url), "utf8"));
  for (const [name, pinned] of Object.entries(pkg.dependencies)) {
    const url = new URL(`./node_modules/${name}/package.json`, import.meta.url);
    const installed = JSON.parse(await readFile(url, "utf8")).version;
    if (installed !== pinned) {
      throw new Error(`${name} ${installed} is installed but ${pinned} is pinned: run npm ci in tests/js`);
    }
  }
}

function describe(v) {
  if (typeof v === "bigint") return `${v}n`;
  if (ArrayBuffer.isView(v)) return `${v.constructor.name}(${v.length})`;
  if (Array.isArray(v)) return `array(${v.length})`;
  if (typeof v === "object" && v !== null) return "a struct";
  return JSON.stringify(v) ?? String(v);
}

function join(path, key) {
  return path === "" ? key : `${path}.${key}`;
}

// The first place where `actual` (decoded) differs from `expected`, or null when equal.
function difference(expected, actual, path) {
  if (Array.isArray(expected)) {
    if (!Array.isArray(actual) && !ArrayBuffer.isView(actual)) {
      return `${path}: expected a list, decoded ${describe(actual)}`;
    }
    if (actual.length !== expected.length) {
      return `${path}: expected ${expected.length} elements, decoded ${actual.length}`;
    }
    for (let i = 0; i < expected.length; i++) {
      const d = difference(expected[i], actual[i], `${path}[${i}]`);
      if (d !== null) return d;
    }
    return null;
  }
  if (typeof expected === "object" && expected !== null) {
    if (typeof actual !== "object" || actual === null || Array.isArray(actual) || ArrayBuffer.isView(actual)) {
      return `${path}: expected a struct, decoded ${describe(actual)}`;
    }
    for (const key of Object.keys(actual)) {
      if (!(key in expected)) return `${join(path, key)}: decoded, but the C++ type has no such field`;
    }
    for (const key of Object.keys(expected)) {
      if (!(key in actual)) return `${join(path, key)}: missing from the decoded message`;
      const d = difference(expected[key], actual[key], join(path, key));
      if (d !== null) return d;
    }
    return null;
  }
  let equal;
  if (typeof actual === "bigint") {
    equal = typeof expected === "string" && /^-?\d+$/.test(expected) && BigInt(expected) === actual;
  } else if (typeof expected === "number") {
    equal = typeof actual === "number" && Object.is(actual, expected);
  } else {
    equal = actual === expected;
  }
  return equal ? null : `${path}: expected ${describe(expected)}, decoded ${describe(actual)}`;
}

// Every message record in file order, by a plain front-to-back pass that ignores the index.
function streamMessages(bytes, decompressHandlers) {
  const reader = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  reader.append(bytes);
  const topics = new Map();
  const messages = [];
  for (let record; (record = reader.nextRecord()) !== undefined; ) {
    if (record.type === "Channel") topics.set(record.id, record.topic);
    if (record.type === "Message") messages.push({ topic: topics.get(record.channelId), ...record });
  }
  if (!reader.done()) throw new Error("the stream reader stopped before the end of the file");
  return messages;
}

async function check(file, expected) {
  const problems = [];
  const problem = (text) => {
    problems.push(text);
  };
  const decompressHandlers = await loadDecompressHandlers();
  const handle = await open(file, "r");
  try {
    const reader = await McapIndexedReader.Initialize({ readable: new FileReadable(handle), decompressHandlers });
    if (reader.header.profile !== expected.profile) problem(`profile ${describe(reader.header.profile)}`);
    if (reader.header.library !== expected.library) problem(`library ${describe(reader.header.library)}`);
    for (const ci of reader.chunkIndexes) {
      if (ci.compression !== expected.compression) {
        problem(`chunk at ${ci.chunkStartOffset}: compression ${describe(ci.compression)}`);
      }
    }
    console.log(`${reader.chunkIndexes.length} chunks, compression "${expected.compression}"`);

    // Channels: one per expected topic, each with its omgidl schema and cdr messages.
    const readers = new Map();  // channel id -> {topic, messageReader}
    for (const channel of reader.channelsById.values()) {
      const want = expected.topics[channel.topic];
      if (want === undefined) {
        problem(`unexpected channel ${channel.topic}`);
        continue;
      }
      const schema = reader.schemasById.get(channel.schemaId);
      if (schema === undefined) {
        problem(`${channel.topic}: no schema (id ${channel.schemaId})`);
        continue;
      }
      if (channel.messageEncoding !== "cdr") problem(`${channel.topic}: message encoding ${channel.messageEncoding}`);
      if (schema.encoding !== "omgidl") problem(`${channel.topic}: schema encoding ${schema.encoding}`);
      if (schema.name !== want.schema) problem(`${channel.topic}: schema name ${schema.name}`);
      const definitions = parseIDL(new TextDecoder().decode(schema.data));
      readers.set(channel.id, { topic: channel.topic, messageReader: new MessageReader(schema.name, definitions) });
    }
    for (const topic of Object.keys(expected.topics)) {
      if (![...readers.values()].some((r) => r.topic === topic)) problem(`${topic}: no channel`);
    }

    const stats = reader.statistics;
    const total = Object.values(expected.topics).reduce((n, t) => n + t.messages.length, 0);
    if (stats === undefined) problem("no Statistics record");
    else {
      if (stats.messageCount !== BigInt(total)) {
        problem(`Statistics: ${stats.messageCount} messages, expected ${total}`);
      }
      for (const [id, r] of readers) {
        const n = stats.channelMessageCounts.get(id);
        const want = BigInt(expected.topics[r.topic].messages.length);
        if (n !== want) problem(`Statistics: ${r.topic} has ${n} messages, expected ${want}`);
      }
    }

    // The index's messages must be the data section's messages, byte for byte.
    const streamed = new Map();
    for (const m of streamMessages(await readFile(file), decompressHandlers)) {
      streamed.set(`${m.topic}#${m.sequence}`, m.data);
    }

    const counts = new Map();
    for (const topic of Object.keys(expected.topics)) counts.set(topic, { decoded: 0, equal: 0, seen: new Set() });
    let indexed = 0;
    for await (const message of reader.readMessages({ validateCrcs: true })) {
      ++indexed;
      const r = readers.get(message.channelId);
      if (r === undefined) continue;
      const count = counts.get(r.topic);
      const where = `${r.topic} sequence ${message.sequence}`;
      const want = expected.topics[r.topic].messages.find((e) => e.sequence === message.sequence);
      if (want === undefined || count.seen.has(message.sequence)) {
        problem(`${where}: not expected (or twice)`);
        continue;
      }
      count.seen.add(message.sequence);
      const fromStream = streamed.get(`${r.topic}#${message.sequence}`);
      if (fromStream === undefined || Buffer.compare(Buffer.from(fromStream), Buffer.from(message.data)) !== 0) {
        problem(`${where}: the indexed read differs from the data section`);
      }
      let value;
      try {
        value = r.messageReader.readMessage(message.data);
      } catch (e) {
        problem(`${where}: decode failed: ${e.message}`);
        continue;
      }
      ++count.decoded;
      const d =
        difference(want.log_time, message.logTime, "log_time") ??
        difference(want.publish_time, message.publishTime, "publish_time") ??
        difference(want.value, value, "");
      if (d === null) ++count.equal;
      else problem(`${where}: ${d}`);
    }
    if (streamed.size !== indexed) problem(`data section has ${streamed.size} messages, the index ${indexed}`);

    for (const [topic, c] of counts) {
      console.log(`${topic}: ${c.decoded} messages decoded, ${c.equal} equal`);
      const missing = expected.topics[topic].messages.length - c.seen.size;
      if (missing !== 0) problem(`${topic}: ${missing} expected messages not in the file`);
    }
  } finally {
    await handle.close();
  }
  return problems;
}

async function main() {
  const [file, expectedFile] = process.argv.slice(2);
  if (file === undefined || expectedFile === undefined) {
    console.error("usage: node check_recording.mjs FILE.mcap EXPECTED.json");
    return 2;
  }
  let problems;
  try {
    await checkPinnedVersions();
    problems = await check(file, JSON.parse(await readFile(expectedFile, "utf8")));
  } catch (e) {
    console.error(`error: ${e.stack ?? e}`);
    return 2;
  }
  if (problems.length === 0) return 0;
  console.log(`MISMATCH ${problems[0]}`);
  if (problems.length > 1) console.log(`(${problems.length - 1} more problems)`);
  return 1;
}

process.exitCode = await main();
