// Validates a KTX2 file written by splitsum with an independent parser (ktx-parse).
// usage: node check_ktx2.mjs FILE VKFORMAT WIDTH HEIGHT FACES LEVELS LEVELS_JSON(0|1) [SAME_AS]
// SAME_AS: another KTX2 file whose level data must be byte-identical.
// Exits 1 with one line per problem.
import { readFileSync } from 'node:fs';
import { read } from 'ktx-parse';

const [file, vk, w, h, faces, levels, wantJson, sameAs] = process.argv.slice(2);
const want = { vkFormat: +vk, width: +w, height: +h, faces: +faces, levels: +levels, json: wantJson === '1' };
const problems = [];
const check = (cond, what) => { if (!cond) problems.push(what); };

// Per format: bytes per texel, the DFD samples [bitOffset, bitLength, channelId, qualifiers].
const FLOAT = 0x80, SIGNED = 0x40, EXPONENT = 0x20;
const formats = {
  97: { bpp: 8, samples: [[0, 16, 0, FLOAT | SIGNED], [16, 16, 1, FLOAT | SIGNED], [32, 16, 2, FLOAT | SIGNED], [48, 16, 15, FLOAT | SIGNED]] },
  109: { bpp: 16, samples: [[0, 32, 0, FLOAT | SIGNED], [32, 32, 1, FLOAT | SIGNED], [64, 32, 2, FLOAT | SIGNED], [96, 32, 15, FLOAT | SIGNED]] },
  122: { bpp: 4, samples: [[0, 11, 0, FLOAT], [11, 11, 1, FLOAT], [22, 10, 2, FLOAT]] },
  123: { bpp: 4, samples: [[0, 9, 0, 0], [27, 5, 0, EXPONENT], [9, 9, 1, 0], [27, 5, 1, EXPONENT], [18, 9, 2, 0], [27, 5, 2, EXPONENT]] },
  83: { bpp: 4, samples: [[0, 16, 0, FLOAT | SIGNED], [16, 16, 1, FLOAT | SIGNED]] },
  103: { bpp: 8, samples: [[0, 32, 0, FLOAT | SIGNED], [32, 32, 1, FLOAT | SIGNED]] },
};

const data = readFileSync(file);
const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
let c;
try {
  c = read(bytes);
} catch (e) {
  console.log(`${file}: ktx-parse failed: ${e.message}`);
  process.exit(1);
}
const fmt = formats[want.vkFormat];
check(fmt !== undefined, `unknown expected vkFormat ${want.vkFormat}`);
check(c.vkFormat === want.vkFormat, `vkFormat ${c.vkFormat}, expected ${want.vkFormat}`);
check(c.pixelWidth === want.width && c.pixelHeight === want.height,
  `size ${c.pixelWidth}x${c.pixelHeight}, expected ${want.width}x${want.height}`);
check(c.pixelDepth === 0 && c.layerCount === 0, `pixelDepth ${c.pixelDepth} layerCount ${c.layerCount}`);
check(c.faceCount === want.faces, `faceCount ${c.faceCount}, expected ${want.faces}`);
check(c.levels.length === want.levels, `levelCount ${c.levels.length}, expected ${want.levels}`);
check(c.supercompressionScheme === 0, `supercompressionScheme ${c.supercompressionScheme}`);
check(c.typeSize === (want.vkFormat === 97 || want.vkFormat === 83 ? 2 : 4), `typeSize ${c.typeSize}`);

// Levels: exact byte lengths, stored smallest first, aligned to lcm(texel size, 4), inside the file.
if (fmt) {
  const align = fmt.bpp % 4 === 0 ? fmt.bpp : fmt.bpp * 4;
  let prevOffset = Infinity;
  c.levels.forEach((lvl, k) => {
    const lw = Math.max(1, want.width >> k), lh = Math.max(1, want.height >> k);
    const expect = lw * lh * want.faces * fmt.bpp;
    const off = lvl.levelData.byteOffset - bytes.byteOffset;
    check(lvl.levelData.byteLength === expect, `level ${k}: byteLength ${lvl.levelData.byteLength}, expected ${expect}`);
    check(lvl.uncompressedByteLength === expect, `level ${k}: uncompressedByteLength ${lvl.uncompressedByteLength}`);
    check(off % align === 0, `level ${k}: offset ${off} not aligned to ${align}`);
    check(off + expect <= bytes.byteLength, `level ${k}: runs past the end of the file`);
    check(off < prevOffset, `level ${k}: stored after level ${k - 1} (levels must be smallest first)`);
    prevOffset = off;
  });
  if (c.levels.length > 0) {
    const last = c.levels[0].levelData;
    check(last.byteOffset - bytes.byteOffset + last.byteLength === bytes.byteLength, 'level 0 does not end the file');
  }
}

// Data Format Descriptor.
const dfd = c.dataFormatDescriptor[0];
check(dfd.vendorId === 0 && dfd.descriptorType === 0, `DFD vendor ${dfd.vendorId} type ${dfd.descriptorType}`);
check(dfd.versionNumber === 2, `DFD version ${dfd.versionNumber}`);
check(dfd.colorModel === 1, `DFD colorModel ${dfd.colorModel}, expected 1 (RGBSDA)`);
check(dfd.colorPrimaries === 1, `DFD colorPrimaries ${dfd.colorPrimaries}, expected 1 (BT709)`);
check(dfd.transferFunction === 1, `DFD transferFunction ${dfd.transferFunction}, expected 1 (linear)`);
check(dfd.texelBlockDimension.every((d) => d === 0), `DFD texelBlockDimension ${dfd.texelBlockDimension}`);
if (fmt) {
  check(dfd.bytesPlane[0] === fmt.bpp && dfd.bytesPlane.slice(1).every((b) => b === 0), `DFD bytesPlane ${dfd.bytesPlane}`);
  check(dfd.samples.length === fmt.samples.length, `DFD has ${dfd.samples.length} samples, expected ${fmt.samples.length}`);
  fmt.samples.forEach(([off, len, ch, q], i) => {
    const s = dfd.samples[i];
    if (!s) return;
    check(s.bitOffset === off, `sample ${i}: bitOffset ${s.bitOffset}, expected ${off}`);
    check(s.bitLength === len - 1, `sample ${i}: bitLength ${s.bitLength}, expected ${len - 1}`);
    check((s.channelType & 0x0f) === ch, `sample ${i}: channel ${s.channelType & 0x0f}, expected ${ch}`);
    check((s.channelType & 0xf0) === q, `sample ${i}: qualifiers 0x${(s.channelType & 0xf0).toString(16)}, expected 0x${q.toString(16)}`);
    if (q & FLOAT) {
      const f = new Float32Array(new Int32Array([s.sampleLower, s.sampleUpper]).buffer);
      check(f[1] === 1 && f[0] === (q & SIGNED ? -1 : 0), `sample ${i}: float range [${f[0]}, ${f[1]}]`);
    }
  });
}

// Key/value data.
const keys = Object.keys(c.keyValue);
check(c.keyValue.KTXorientation === 'rd', `KTXorientation '${c.keyValue.KTXorientation}'`);
check(typeof c.keyValue.KTXwriter === 'string' && /^splitsum \d+\.\d+\.\d+/.test(c.keyValue.KTXwriter),
  `KTXwriter '${c.keyValue.KTXwriter}'`);
check(keys.every((k, i) => i === 0 || Buffer.compare(Buffer.from(keys[i - 1]), Buffer.from(k)) < 0),
  `keys not sorted: ${keys.join(', ')}`);
const raw = c.keyValue['splitsum.levels'];
if (want.json) {
  if (!(raw instanceof Uint8Array)) {
    problems.push('splitsum.levels missing');
  } else {
    check(raw.length > 0 && raw[raw.length - 1] === 0, 'splitsum.levels value is not NUL-terminated');
    const text = new TextDecoder().decode(raw.subarray(0, raw.length - 1));
    try {
      const j = JSON.parse(text);
      const r = Array.isArray(j) ? j : j.roughness;
      check(Array.isArray(r) && r.length === want.levels, `splitsum.levels has ${r && r.length} roughness values, expected ${want.levels}`);
      check(Array.isArray(r) && r.every((x) => typeof x === 'number' && x >= 0 && x <= 1), 'roughness values outside [0, 1]');
    } catch (e) {
      problems.push(`splitsum.levels is not JSON: ${e.message}: ${text}`);
    }
  }
} else {
  check(raw === undefined, 'unexpected splitsum.levels');
}

if (sameAs) {
  const o = readFileSync(sameAs);
  const other = read(new Uint8Array(o.buffer, o.byteOffset, o.byteLength));
  check(other.levels.length === c.levels.length, `${sameAs} has ${other.levels.length} levels`);
  c.levels.forEach((lvl, k) => {
    const b = other.levels[k] && other.levels[k].levelData;
    check(b && Buffer.compare(Buffer.from(lvl.levelData), Buffer.from(b)) === 0, `level ${k} differs from ${sameAs}`);
  });
}

if (problems.length) {
  for (const p of problems) console.log(`${file}: ${p}`);
  process.exit(1);
}
console.log(`${file}: ok (vkFormat ${c.vkFormat}, ${c.pixelWidth}x${c.pixelHeight}, ${c.faceCount} faces, ${c.levels.length} levels)`);
