// Reads an MCAP file with the reference TypeScript implementation (@mcap/core, from npm) and
// prints what it found as one JSON object: header, schemas, channels, statistics and, per channel,
// the message count, payload bytes and the sum (mod 2^32) of per-message CRC-32s, once through the
// indexed reader and once through the streaming reader.
// Usage: node bag_mcap_check.mjs NPM_PREFIX FILE
import { createRequire } from "node:module";
import { open, readFile } from "node:fs/promises";
import path from "node:path";

const [prefix, file] = process.argv.slice(2);
const require = createRequire(path.join(prefix, "package.json"));
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");

// Optional: Foxglove's own OMG IDL parser and CDR deserializer, to decode with the schema text.
let omgidl = null;
try {
  const { parseIDL } = require("@foxglove/omgidl-parser");
  const { MessageReader } = require("@foxglove/omgidl-serialization");
  omgidl = { parseIDL, MessageReader };
} catch {
  omgidl = null;
}

let decompressHandlers = {};
let support = "absent";
try {
  const { loadDecompressHandlers } = require("@mcap/support");
  decompressHandlers = await loadDecompressHandlers();
  support = "present";
} catch (e) {
  support = `absent (${e.message.split("\n")[0]})`;
}

const table = new Uint32Array(256);
for (let i = 0; i < 256; i++) {
  let c = i;
  for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
  table[i] = c >>> 0;
}
function crc32(bytes) {
  let c = 0xffffffff;
  for (let i = 0; i < bytes.length; i++) c = table[(c ^ bytes[i]) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}
function account(per, m) {
  const e = (per[m.channelId] ??= { count: 0, bytes: 0, crc_sum: 0 });
  e.count += 1;
  e.bytes += m.data.byteLength;
  e.crc_sum = (e.crc_sum + crc32(m.data)) >>> 0;
}

const out = { support };
try {
  const handle = await open(file, "r");
  const readable = {
    size: async () => BigInt((await handle.stat()).size),
    read: async (offset, size) => {
      const buf = new Uint8Array(Number(size));
      await handle.read(buf, 0, Number(size), Number(offset));
      return buf;
    },
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  out.header = reader.header;
  out.schemas = [...reader.schemasById.values()].map((s) => ({
    id: s.id, name: s.name, encoding: s.encoding, data_length: s.data.byteLength,
    text_start: new TextDecoder().decode(s.data.subarray(0, 40)),
  }));
  out.channels = [...reader.channelsById.values()].map((c) => ({
    id: c.id, topic: c.topic, message_encoding: c.messageEncoding, schema_id: c.schemaId,
    metadata: Object.fromEntries(c.metadata),
  }));
  const st = reader.statistics;
  out.statistics = st && {
    message_count: Number(st.messageCount), chunk_count: st.chunkCount,
    channel_count: st.channelCount, schema_count: st.schemaCount, metadata_count: st.metadataCount,
  };
  out.chunk_indexes = reader.chunkIndexes.length;
  out.metadata = [];
  for await (const m of reader.readMetadata()) out.metadata.push({ name: m.name, keys: m.metadata.size });
  out.indexed = {};
  const decoders = new Map();
  if (omgidl) {
    out.foxglove_decode = {};
    for (const c of reader.channelsById.values()) {
      const s = reader.schemasById.get(c.schemaId);
      if (!s || s.encoding !== "omgidl") continue;
      const defs = omgidl.parseIDL(new TextDecoder().decode(s.data));
      decoders.set(c.id, new omgidl.MessageReader(s.name, defs));
      out.foxglove_decode[c.id] = { decoded: 0, first_tick: -1, last_tick: -1 };
    }
  }
  for await (const m of reader.readMessages()) {
    account(out.indexed, m);
    const d = decoders.get(m.channelId);
    if (d) {
      const msg = d.readMessage(m.data);
      const e = out.foxglove_decode[m.channelId];
      if (e.decoded === 0) e.first_tick = Number(msg.header.tick);
      e.last_tick = Number(msg.header.tick);
      e.decoded += 1;
    }
  }
  await handle.close();

  const stream = new McapStreamReader({ decompressHandlers });
  stream.append(await readFile(file));
  out.streamed = {};
  let rec;
  let dataEnd = false;
  while ((rec = stream.nextRecord())) {
    if (rec.type === "Message") account(out.streamed, rec);
    if (rec.type === "DataEnd") dataEnd = true;
  }
  out.stream_done = stream.done();
  out.data_end = dataEnd;
  out.ok = true;
} catch (e) {
  out.ok = false;
  out.error = String(e && e.message ? e.message : e);
}
process.stdout.write(JSON.stringify(out) + "\n");
