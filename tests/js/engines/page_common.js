// Helpers every engine page shares.

// The reference PNG's bytes, undecorated (no colour management, no premultiplication).
window.readPng = async function (url) {
  const blob = await (await fetch(url)).blob();
  const bmp = await createImageBitmap(blob, {colorSpaceConversion: 'none', premultiplyAlpha: 'none'});
  const c = new OffscreenCanvas(bmp.width, bmp.height);
  const g = c.getContext('2d');
  g.drawImage(bmp, 0, 0);
  return {width: bmp.width, height: bmp.height, data: Array.from(g.getImageData(0, 0, bmp.width, bmp.height).data)};
};

// RGBA8 pixels (rows top to bottom) as a PNG data URL, for the comparison figures.
window.pngOf = async function (pixels, width, height) {
  const c = new OffscreenCanvas(width, height);
  c.getContext('2d').putImageData(new ImageData(new Uint8ClampedArray(pixels), width, height), 0, 0);
  const blob = await c.convertToBlob({type: 'image/png'});
  const buf = new Uint8Array(await blob.arrayBuffer());
  let s = '';
  for (let i = 0; i < buf.length; i++) s += String.fromCharCode(buf[i]);
  return btoa(s);
};
