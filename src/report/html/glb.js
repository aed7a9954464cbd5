// cutsim's viewer, part 2 of 4: reading the GLB files cutsim writes (a JSON chunk, then one binary
// chunk of float positions and u32 indices), and the base64 the page embeds them as.

  function parseGlb(bytes) {
    const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    if (dv.getUint32(0, true) !== 0x46546c67) throw new Error("not a GLB file");
    const jsonLength = dv.getUint32(12, true);
    const json = JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + jsonLength)));
    const binStart = 20 + jsonLength;
    const binLength = dv.getUint32(binStart, true);
    // A copy, so typed arrays over it start 4-byte aligned.
    const bin = bytes.slice(binStart + 8, binStart + 8 + binLength).buffer;
    return { json, bin };
  }

  const COMPONENTS = { SCALAR: 1, VEC3: 3, VEC4: 4 };
  function accessor(doc, index) {
    const a = doc.json.accessors[index], view = doc.json.bufferViews[a.bufferView];
    const offset = (view.byteOffset || 0) + (a.byteOffset || 0), n = a.count * COMPONENTS[a.type];
    return a.componentType === 5125 ? new Uint32Array(doc.bin, offset, n) : new Float32Array(doc.bin, offset, n);
  }

  function decode(base64) {
    const text = atob(base64), bytes = new Uint8Array(text.length);
    for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
    return bytes;
  }
