// An independent reader of `trackgrasp sim --record FILE` (docs/interop.md): Foxglove's own MCAP
// library (@mcap/core, from the npm registry) and a pure-JS zstd (fzstd), installed by
// scripts/setup.sh into tests/interop/node/. It reads the file twice — indexed (summary, chunk and
// message indexes) and streaming (every record in file order, CRCs validated) — and checks:
//   every channel's topic, schema name, schema and message encoding; the message count on each
//   topic against the run's vision cycles (--cycles N), the image rate (--images-every K) and the
//   schema's transitions (--transitions T); that log times never decrease in the file; that the
//   summary's statistics, the indexed read and the streaming read agree; the Data End CRC (over
//   every byte before it); and that every message's JSON parses and has the schema's fields.
// With --png OUT [--at SECONDS], writes both cameras' images nearest that time side by side,
// with their annotations drawn in colour (RGB PNG: Node's zlib, no other package).
// Exit 0 with a last line "read_mcap: ok ..." on success; 1 with "read_mcap: FAIL ..." lines.
//
//   node tests/interop/read_mcap.mjs run.mcap --cycles 121 --images-every 6 --transitions 2
//   node tests/interop/read_mcap.mjs run.mcap --png docs/img/mcap_frame.png --at 9
import { readFileSync, writeFileSync, openSync, readSync, fstatSync } from "node:fs";
import { deflateSync } from "node:zlib";
import { createRequire } from "node:module";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

const here = dirname(fileURLToPath(import.meta.url));
const require = createRequire(join(here, "node", "package.json"));
let mcap, fzstd, crc;
try {
  mcap = await import(require.resolve("@mcap/core"));
  fzstd = await import(require.resolve("fzstd"));
  crc = await import(require.resolve("@foxglove/crc"));
} catch (e) {
  console.log(`read_mcap: SKIP: tests/interop/node/node_modules is missing (scripts/setup.sh runs npm ci): ${e.message}`);
  process.exit(77);
}

const args = process.argv.slice(2);
const file = args[0];
const opt = (name, dflt) => {
  const i = args.indexOf(name);
  return i < 0 ? dflt : args[i + 1];
};
let failures = 0;
const fail = (msg) => {
  console.log(`read_mcap: FAIL ${msg}`);
  ++failures;
};
const check = (ok, msg) => ok || fail(msg);

const decompressHandlers = {
  zstd: (buffer, size) => fzstd.decompress(buffer, new Uint8Array(Number(size))),
};

// The channels the recording must have: topic → [schema name, per-cycle count rule].
const cycles = Number(opt("--cycles", NaN));
const every = Number(opt("--images-every", 6));
const transitions = Number(opt("--transitions", NaN));
const images = Math.ceil(cycles / every);
const kFrames = 14; // world→base_link, 6 links, flange, tool, 2 fingers, train, 2 cameras
const expected = {
  "/camera_0/image": ["foxglove.RawImage", images],
  "/camera_1/image": ["foxglove.RawImage", images],
  "/camera_0/annotations": ["foxglove.ImageAnnotations", images],
  "/camera_1/annotations": ["foxglove.ImageAnnotations", images],
  "/camera_0/calibration": ["foxglove.CameraCalibration", images],
  "/camera_1/calibration": ["foxglove.CameraCalibration", images],
  "/tf": ["foxglove.FrameTransform", kFrames * cycles],
  "/scene": ["foxglove.SceneUpdate", cycles],
  "/schema/state": ["trackgrasp.SchemaState", cycles],
  "/schema/transitions": ["trackgrasp.SchemaTransition", transitions],
  "/series": ["trackgrasp.Series", cycles],
};
// Fields every message of a schema has (Foxglove's names).
const fields = {
  "foxglove.RawImage": ["timestamp", "frame_id", "width", "height", "encoding", "step", "data"],
  "foxglove.ImageAnnotations": ["circles", "points", "texts"],
  "foxglove.CameraCalibration": ["timestamp", "frame_id", "width", "height", "distortion_model", "D", "K", "R", "P"],
  "foxglove.FrameTransform": ["timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"],
  "foxglove.SceneUpdate": ["deletions", "entities"],
  "trackgrasp.SchemaState": ["timestamp", "state"],
  "trackgrasp.SchemaTransition": ["timestamp", "from", "to", "reason"],
  "trackgrasp.Series": ["timestamp", "t_s", "cross_mm", "host_prediction_error_mm", "jaw_opening_m"],
};

const bytes = new Uint8Array(readFileSync(file));
const fd = openSync(file, "r");
const size = BigInt(fstatSync(fd).size);
const readable = {
  size: async () => size,
  read: async (offset, length) => {
    const out = new Uint8Array(Number(length));
    readSync(fd, out, 0, out.length, Number(offset));
    return out;
  },
};

// ---- indexed ----
const reader = await mcap.McapIndexedReader.Initialize({ readable, decompressHandlers });
check(reader.header.library.startsWith("trackgrasp "), `header library ${reader.header.library}`);
const byTopic = new Map();
for (const ch of reader.channelsById.values()) {
  const schema = reader.schemasById.get(ch.schemaId);
  byTopic.set(ch.topic, ch);
  const want = expected[ch.topic];
  if (!want) {
    fail(`unexpected channel ${ch.topic}`);
    continue;
  }
  check(schema && schema.name === want[0], `${ch.topic}: schema ${schema && schema.name}, expected ${want[0]}`);
  check(schema && schema.encoding === "jsonschema", `${ch.topic}: schema encoding ${schema && schema.encoding}`);
  check(ch.messageEncoding === "json", `${ch.topic}: message encoding ${ch.messageEncoding}`);
  try {
    JSON.parse(new TextDecoder().decode(schema.data));
  } catch (e) {
    fail(`${ch.topic}: schema text is not JSON: ${e.message}`);
  }
}
for (const topic of Object.keys(expected)) check(byTopic.has(topic), `missing channel ${topic}`);
check(reader.chunkIndexes.length > 0, "no chunk index");
check(reader.chunkIndexes.every((c) => c.compression === "zstd"), "a chunk not zstd");

const indexedCount = new Map();
const topicOf = new Map([...reader.channelsById.values()].map((c) => [c.id, c.topic]));
let indexedTotal = 0n;
let lastIndexed = -1n;
const framesAt = new Map(); // log time → { topic: parsed message } for the cameras
const at = opt("--at", null);
const atNs = at === null ? null : BigInt(Math.round(Number(at) * 1e9));
for await (const m of reader.readMessages({ validateCrcs: true })) {
  const topic = topicOf.get(m.channelId);
  indexedCount.set(topic, (indexedCount.get(topic) ?? 0) + 1);
  ++indexedTotal;
  check(m.logTime >= lastIndexed, `indexed read out of time order at ${m.logTime}`);
  lastIndexed = m.logTime;
  check(m.publishTime === m.logTime, `${topic}: publish time ${m.publishTime} ≠ log time ${m.logTime}`);
  const schema = reader.schemasById.get(reader.channelsById.get(m.channelId).schemaId).name;
  let msg;
  try {
    msg = JSON.parse(new TextDecoder().decode(m.data));
  } catch (e) {
    fail(`${topic} at ${m.logTime}: not JSON: ${e.message}`);
    continue;
  }
  for (const f of fields[schema] ?? []) check(f in msg, `${topic} at ${m.logTime}: no field ${f}`);
  if (msg.timestamp) {
    const ns = BigInt(msg.timestamp.sec) * 1000000000n + BigInt(msg.timestamp.nsec);
    check(ns === m.logTime, `${topic}: timestamp ${ns} ≠ log time ${m.logTime}`);
  }
  if (topic.startsWith("/camera_") && !topic.endsWith("/calibration")) {
    if (!framesAt.has(m.logTime)) framesAt.set(m.logTime, {});
    framesAt.get(m.logTime)[topic] = msg;
  }
}

// ---- statistics ----
const st = reader.statistics;
check(st !== undefined, "no statistics record");
if (st) {
  check(st.messageCount === indexedTotal, `statistics: ${st.messageCount} messages, read ${indexedTotal}`);
  check(st.channelCount === reader.channelsById.size, `statistics: ${st.channelCount} channels`);
  check(st.chunkCount === reader.chunkIndexes.length, `statistics: ${st.chunkCount} chunks`);
  for (const [id, n] of st.channelMessageCounts)
    check(Number(n) === (indexedCount.get(topicOf.get(id)) ?? 0), `statistics: ${topicOf.get(id)} ${n}`);
}

// ---- streaming: every record in file order ----
const stream = new mcap.McapStreamReader({ decompressHandlers, validateCrcs: true });
stream.append(bytes);
const streamCount = new Map();
let lastStream = -1n;
let streamTotal = 0n;
let dataEnd;
for (let r; (r = stream.nextRecord()); ) {
  if (r.type === "Message") {
    const topic = topicOf.get(r.channelId);
    streamCount.set(topic, (streamCount.get(topic) ?? 0) + 1);
    ++streamTotal;
    check(r.logTime >= lastStream, `file order: ${topic} at ${r.logTime} after ${lastStream}`);
    lastStream = r.logTime;
  } else if (r.type === "DataEnd") {
    dataEnd = r;
  }
}
check(stream.done(), "the streaming reader did not reach the end magic");
check(streamTotal === indexedTotal, `streaming read ${streamTotal} messages, indexed ${indexedTotal}`);
check(dataEnd !== undefined, "no Data End record");
if (dataEnd) {
  const own = crc.crc32(bytes.subarray(0, Number(reader.dataEndOffset)));
  check(dataEnd.dataSectionCrc === own, `Data End CRC ${dataEnd.dataSectionCrc}, computed ${own}`);
}
if (st) {
  check(st.messageStartTime === 0n, `first message at ${st.messageStartTime} ns, not 0`);
  check(st.messageEndTime === lastStream, `statistics end ${st.messageEndTime} ≠ last ${lastStream}`);
}

// ---- counts per topic against the run ----
for (const [topic, [, n]] of Object.entries(expected)) {
  if (Number.isNaN(n)) continue; // not given
  check((indexedCount.get(topic) ?? 0) === n, `${topic}: ${indexedCount.get(topic) ?? 0} messages, expected ${n}`);
  check((streamCount.get(topic) ?? 0) === n, `${topic}: streamed ${streamCount.get(topic) ?? 0}, expected ${n}`);
}

// ---- a decoded image (and, with --png, both cameras with their annotations) ----
const times = [...framesAt.keys()].filter((t) => framesAt.get(t)["/camera_0/image"]);
check(times.length > 0, "no image");
if (times.length > 0) {
  const t = atNs === null ? times[0] : times.reduce((a, b) => (abs(b - atNs) < abs(a - atNs) ? b : a));
  const set = framesAt.get(t);
  const img = set["/camera_0/image"];
  const px = Buffer.from(img.data, "base64");
  check(img.encoding === "mono8" && px.length === img.step * img.height && img.step === img.width,
        `camera_0 image: ${img.encoding}, ${px.length} bytes for ${img.width}x${img.height} step ${img.step}`);
  let sum = 0;
  for (const v of px) sum += v;
  console.log(`read_mcap: image camera_0 at ${t} ns: ${img.width}x${img.height} mono8, mean ${(sum / px.length).toFixed(3)}`);
  const png = opt("--png", null);
  if (png) {
    writeFileSync(png, encodePng(composite(set)));
    console.log(`read_mcap: wrote ${png} (both cameras at ${Number(t) / 1e9} s, annotations drawn)`);
  }
  const pgm = opt("--pgm", null);
  if (pgm) writeFileSync(pgm, Buffer.concat([Buffer.from(`P5\n${img.width} ${img.height}\n255\n`), px]));
}

const counts = Object.fromEntries([...indexedCount.entries()].sort());
console.log(`read_mcap: counts ${JSON.stringify(counts)}`);
if (failures > 0) {
  console.log(`read_mcap: FAIL ${failures} check(s) failed`);
  process.exit(1);
}
console.log(`read_mcap: ok ${indexedTotal} messages on ${reader.channelsById.size} channels in ${reader.chunkIndexes.length} chunks, ${size} bytes`);

function abs(x) {
  return x < 0n ? -x : x;
}

// Both cameras side by side as RGB, with each one's annotations drawn (circles as rings or
// discs, points as line lists); Foxglove's coordinates: (0, 0) the top-left pixel's corner.
function composite(set) {
  const cams = [0, 1].map((i) => set[`/camera_${i}/image`]);
  const w = cams[0].width + cams[1].width;
  const h = Math.max(cams[0].height, cams[1].height);
  const rgb = new Uint8Array(w * h * 3);
  let x0 = 0;
  for (let i = 0; i < 2; ++i) {
    const img = cams[i];
    const px = Buffer.from(img.data, "base64");
    for (let y = 0; y < img.height; ++y)
      for (let x = 0; x < img.width; ++x) rgb.fill(px[y * img.step + x], 3 * (y * w + x0 + x), 3 * (y * w + x0 + x) + 3);
    const put = (x, y, c) => {
      const xi = Math.floor(x), yi = Math.floor(y);
      if (xi < 0 || yi < 0 || xi >= img.width || yi >= img.height || c.a === 0) return;
      const k = 3 * (yi * w + x0 + xi);
      rgb[k] = 255 * c.r;
      rgb[k + 1] = 255 * c.g;
      rgb[k + 2] = 255 * c.b;
    };
    const ann = set[`/camera_${i}/annotations`] ?? { circles: [], points: [] };
    for (const c of ann.circles) {
      const r = c.diameter / 2;
      for (let dy = -r - 1; dy <= r + 1; dy += 0.25)
        for (let dx = -r - 1; dx <= r + 1; dx += 0.25) {
          const d = Math.hypot(dx, dy);
          if (d <= r - c.thickness / 2) put(c.position.x + dx, c.position.y + dy, c.fill_color);
          else if (Math.abs(d - r) <= c.thickness / 2) put(c.position.x + dx, c.position.y + dy, c.outline_color);
        }
    }
    for (const p of ann.points)
      for (let k = 0; k + 1 < p.points.length; k += 2) {
        const a = p.points[k], b = p.points[k + 1];
        const n = Math.ceil(4 * Math.hypot(b.x - a.x, b.y - a.y)) + 1;
        for (let s = 0; s <= n; ++s) put(a.x + ((b.x - a.x) * s) / n, a.y + ((b.y - a.y) * s) / n, p.outline_color);
      }
    x0 += img.width;
  }
  return { w, h, rgb };
}

// A minimal PNG (RGB, 8 bits, no interlace): signature, IHDR, one IDAT (filter 0 rows), IEND.
function encodePng({ w, h, rgb }) {
  const chunk = (type, data) => {
    const body = Buffer.concat([Buffer.from(type, "ascii"), data]);
    const len = Buffer.alloc(4);
    len.writeUInt32BE(data.length);
    const c = Buffer.alloc(4);
    c.writeUInt32BE(crc.crc32(body) >>> 0);
    return Buffer.concat([len, body, c]);
  };
  const ihdr = Buffer.alloc(13);
  ihdr.writeUInt32BE(w, 0);
  ihdr.writeUInt32BE(h, 4);
  ihdr.set([8, 2, 0, 0, 0], 8);
  const raw = Buffer.alloc(h * (1 + 3 * w));
  for (let y = 0; y < h; ++y) raw.set(rgb.subarray(3 * w * y, 3 * w * (y + 1)), y * (1 + 3 * w) + 1);
  return Buffer.concat([
    Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]),
    chunk("IHDR", ihdr),
    chunk("IDAT", deflateSync(raw, { level: 9 })),
    chunk("IEND", Buffer.alloc(0)),
  ]);
}
