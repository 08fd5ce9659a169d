#!/usr/bin/env node
// An independent Sparkplug B decoder and encoder for the C++ tests, built on the npm package
// sparkplug-payload (the Eclipse Tahu JavaScript codec, its own protobufjs schema). Arrays
// (Sparkplug 3.0) are not handled by that package's high-level functions, so they are
// packed and unpacked here from the specification's rules ("Array Types": little-endian
// packed elements; BooleanArray a 4-byte count then bits, most significant first; StringArray
// NUL-terminated), on its protobuf classes.
//
//   node spb.js decode IN.bin OUT.json   the payload as JSON (longs as decimal strings)
//   node spb.js encode IN.json OUT.bin   a payload from a JSON description (below)
//   node spb.js print < LINES             "topic hexpayload" lines (mosquitto_sub -F '%t %x')
//                                        printed for a person, names resolved from births
//   node spb.js decode-many IN.json OUT.json   IN a JSON array of payloads in hex: OUT the
//                                        array of their decodings (one node start for many)
//
// Encode input: {"timestamp": ms, "seq": n, "metrics": [{"name", "alias", "timestamp",
// "type": "Double" | "DoubleArray" | ..., "value", "isHistorical", "properties":
// {"key": {"type": "Double", "value": 0.002}}}]}. Exit status 0, or 1 with a message.
'use strict';

const fs = require('fs');
const sparkplug = require('sparkplug-payload').get('spBv1.0');
const proto = require('sparkplug-payload/lib/sparkplugPayloadProto').org.eclipse.tahu.protobuf;

const ARRAYS = {
  Int8Array: [22, 1, 'Int8'], Int16Array: [23, 2, 'Int16'], Int32Array: [24, 4, 'Int32'],
  Int64Array: [25, 8, 'BigInt64'], UInt8Array: [26, 1, 'Uint8'], UInt16Array: [27, 2, 'Uint16'],
  UInt32Array: [28, 4, 'Uint32'], UInt64Array: [29, 8, 'BigUint64'], FloatArray: [30, 4, 'Float32'],
  DoubleArray: [31, 8, 'Float64'], BooleanArray: [32, 0, null], StringArray: [33, 0, null],
  DateTimeArray: [34, 8, 'BigUint64'],
};
const ARRAY_BY_CODE = Object.fromEntries(Object.entries(ARRAYS).map(([k, v]) => [v[0], [k, ...v.slice(1)]]));

function pack(type, values) {
  const [, size, view] = ARRAYS[type];
  if (type === 'BooleanArray') {
    const out = Buffer.alloc(4 + Math.ceil(values.length / 8));
    out.writeUInt32LE(values.length, 0);
    values.forEach((v, i) => { if (v) out[4 + (i >> 3)] |= 0x80 >> (i & 7); });
    return out;
  }
  if (type === 'StringArray') return Buffer.concat(values.map((s) => Buffer.from(s + '\0', 'utf8')));
  const buf = new ArrayBuffer(values.length * size);
  const dv = new DataView(buf);
  values.forEach((v, i) => {
    const setter = 'set' + view;
    if (view.startsWith('Big')) dv[setter](i * size, BigInt(v), true);
    else if (size === 1) dv[setter](i, v);
    else dv[setter](i * size, v, true);
  });
  return Buffer.from(buf);
}

function unpack(code, bytes) {
  const [type, size, view] = ARRAY_BY_CODE[code];
  const b = Buffer.from(bytes);
  if (type === 'BooleanArray') {
    const n = b.readUInt32LE(0);
    return Array.from({ length: n }, (_, i) => (b[4 + (i >> 3)] & (0x80 >> (i & 7))) !== 0);
  }
  if (type === 'StringArray') return b.toString('utf8').split('\0').slice(0, -1);
  if (b.length % size !== 0) throw new Error(`${type} of ${b.length} bytes`);
  const dv = new DataView(b.buffer, b.byteOffset, b.length);
  const out = [];
  for (let i = 0; i < b.length / size; ++i) {
    const v = size === 1 ? dv['get' + view](i) : dv['get' + view](i * size, true);
    out.push(typeof v === 'bigint' ? v.toString() : v);
  }
  return out;
}

// JSON-safe: Long and BigInt as decimal strings, bytes as hex.
function plain(v) {
  if (v === null || v === undefined) return v === undefined ? null : v;
  if (typeof v === 'bigint') return v.toString();
  if (typeof v === 'object' && typeof v.toNumber === 'function' && 'low' in v) return v.toString();
  if (v instanceof Uint8Array) return Buffer.from(v).toString('hex');
  if (Array.isArray(v)) return v.map(plain);
  if (typeof v === 'object') return Object.fromEntries(Object.entries(v).map(([k, x]) => [k, plain(x)]));
  return v;
}

const WIRE_FIELDS = ['intValue', 'longValue', 'floatValue', 'doubleValue', 'booleanValue',
                     'stringValue', 'bytesValue'];

function decode(bytes) {
  const raw = proto.Payload.decode(bytes);
  const high = sparkplug.decodePayload(bytes);  // the package's own reading
  const metrics = raw.metrics.map((m, i) => {
    const out = {
      name: m.hasOwnProperty('name') ? m.name : null,
      alias: m.hasOwnProperty('alias') ? plain(m.alias) : null,
      timestamp: m.hasOwnProperty('timestamp') ? plain(m.timestamp) : null,
      datatype: m.hasOwnProperty('datatype') ? m.datatype : null,
      isHistorical: m.isHistorical === true,
      isNull: m.isNull === true,
      wire: null,
      value: plain(high.metrics[i].value),
      properties: high.metrics[i].properties ? plain(high.metrics[i].properties) : null,
    };
    for (const f of WIRE_FIELDS) {
      if (m.hasOwnProperty(f)) out.wire = { field: f, value: plain(m[f]) };
    }
    if (ARRAY_BY_CODE[m.datatype] && m.hasOwnProperty('bytesValue')) out.value = unpack(m.datatype, m.bytesValue);
    return out;
  });
  return {
    timestamp: raw.hasOwnProperty('timestamp') ? plain(raw.timestamp) : null,
    seq: raw.hasOwnProperty('seq') ? plain(raw.seq) : null,
    metrics,
  };
}

function encode(desc) {
  const scalars = [];
  const arrays = [];
  (desc.metrics || []).forEach((m, i) => (ARRAYS[m.type] ? arrays : scalars).push([i, m]));
  const top = { timestamp: desc.timestamp, metrics: scalars.map(([, m]) => m) };
  if (desc.seq !== undefined) top.seq = desc.seq;
  let bytes = sparkplug.encodePayload(top);
  if (arrays.length === 0) return bytes;
  // Put the array metrics back in their places, built on the package's protobuf classes.
  const raw = proto.Payload.decode(bytes);
  const all = [];
  let s = 0;
  (desc.metrics || []).forEach((m) => {
    if (!ARRAYS[m.type]) return all.push(raw.metrics[s++]);
    const fields = { datatype: ARRAYS[m.type][0], bytesValue: pack(m.type, m.value) };
    if (m.name !== undefined) fields.name = m.name;
    if (m.alias !== undefined) fields.alias = m.alias;
    if (m.timestamp !== undefined) fields.timestamp = m.timestamp;
    if (m.isHistorical) fields.isHistorical = true;
    if (m.properties) {
      fields.properties = proto.Payload.decode(sparkplug.encodePayload({
        metrics: [{ name: 'p', type: 'Boolean', value: true, properties: m.properties }] })).metrics[0].properties;
    }
    all.push(proto.Payload.Metric.create(fields));
  });
  raw.metrics = all;
  return proto.Payload.encode(raw).finish();
}

// One line per message: type, ids, seq, then each metric as name = value (aliases resolved
// from the births seen; historical values marked).
function printer() {
  const names = new Map();  // "group/edge/device" -> alias -> name
  return (line) => {
    const [topic, hex] = line.trim().split(' ');
    if (!topic) return;
    const parts = topic.split('/');
    if (parts[1] === 'STATE') return console.log(`STATE ${parts[2]}: ${Buffer.from(hex || '', 'hex').toString()}`);
    const [, group, type, edge, device] = parts;
    const key = [group, edge, device || ''].join('/');
    let p;
    try { p = decode(Buffer.from(hex || '', 'hex')); } catch (e) { return console.log(`${topic}: undecodable (${e.message})`); }
    if (type.endsWith('BIRTH')) names.set(key, new Map(p.metrics.filter((m) => m.alias !== null).map((m) => [m.alias, m.name])));
    const known = names.get(key) || new Map();
    const shown = p.metrics.map((m) => {
      const name = m.name !== null ? m.name : known.get(m.alias) || `alias ${m.alias}`;
      // DATA carries no datatype: the package then gives no value; the wire field has it.
      const raw = m.value === null && m.wire ? m.wire.value : m.value;
      const value = m.isNull ? 'null' : JSON.stringify(raw);
      return `${name} = ${value}${m.isHistorical ? ' (historical)' : ''}`;
    });
    const head = `${type} ${edge}${device ? '/' + device : ''}${p.seq !== null ? ' seq ' + p.seq : ''}`;
    if (type.endsWith('BIRTH')) console.log(`${head}: ${p.metrics.length} metrics (${shown.slice(0, 4).join(', ')}, ...)`);
    else console.log(`${head}: ${shown.slice(0, 6).join(', ')}${shown.length > 6 ? `, ... (${shown.length} metrics)` : ''}`);
  };
}

function main() {
  const [command, input, output] = process.argv.slice(2);
  if (command === 'print') {
    const show = printer();
    require('readline').createInterface({ input: process.stdin }).on('line', show);
    return;
  }
  if (command === 'decode') {
    fs.writeFileSync(output, JSON.stringify(decode(fs.readFileSync(input))));
  } else if (command === 'decode-many') {
    const all = JSON.parse(fs.readFileSync(input, 'utf8'));
    fs.writeFileSync(output, JSON.stringify(all.map((hex) => decode(Buffer.from(hex, 'hex')))));
  } else if (command === 'encode') {
    fs.writeFileSync(output, encode(JSON.parse(fs.readFileSync(input, 'utf8'))));
  } else {
    throw new Error('usage: spb.js decode IN.bin OUT.json | print | decode-many IN.json OUT.json | encode IN.json OUT.bin');
  }
}

try {
  main();
} catch (e) {
  process.stderr.write(`spb.js: ${e.message}\n`);
  process.exit(1);
}
