// Unit test of the viewer's data decoding, run with node: node viewer_js_test.js path/to/viewer.js
'use strict';
const assert = require('assert');
const viewer = require(process.argv[2]);

let passed = 0;
let failed = 0;
function test(name, body) {
  try {
    body();
    ++passed;
  } catch (error) {
    ++failed;
    console.error(`FAILED ${name}: ${error.message}`);
  }
}

// Keys as viewer.cpp's voxelData writes them: three little-endian uint16 per voxel, base64. The
// expected bytes come from node's own encoder, not from the viewer.
function encode(keys) {
  const bytes = Buffer.alloc(2 * keys.length);
  keys.forEach((k, i) => bytes.writeUInt16LE(k, 2 * i));
  return bytes.toString('base64');
}

test('decodes keys to the uint16 values written', () => {
  const keys = [0, 1, 2, 32767, 32768, 65535, 256, 1, 4096];
  assert.deepStrictEqual(Array.from(viewer.decodeVoxelKeys(encode(keys))), keys);
});

test('decodes an empty map', () => {
  assert.strictEqual(viewer.decodeVoxelKeys('').length, 0);
});

test('decodes every value of a large set', () => {
  const keys = Array.from({ length: 3 * 20000 }, (_, i) => (i * 7919) % 65536);
  const decoded = viewer.decodeVoxelKeys(encode(keys));
  assert.strictEqual(decoded.length, keys.length);
  assert.ok(keys.every((k, i) => decoded[i] === k));
});

test('counts per motion are clamped to the rows, and a map alone shows all', () => {
  const shown = viewer.upTo([10, 25, 40], 99);
  assert.strictEqual(shown(-3), 10);
  assert.strictEqual(shown(1), 25);
  assert.strictEqual(shown(17), 40);
  assert.strictEqual(viewer.upTo([], 99)(5), 99);
  assert.strictEqual(viewer.upTo(undefined, 7)(0), 7);
});

console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
