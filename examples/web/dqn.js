// The hand-written loader of the dqn-core modules (src/lib.rs): numbers, pointers and
// lengths cross the boundary; files go in through the module's upload buffer.

const modules = new Map();

/** The compiled module at `url` (compiled once, instantiated per game or run). */
export async function compile(url) {
  if (!modules.has(url)) modules.set(url, WebAssembly.compileStreaming(fetch(url)));
  return modules.get(url);
}

/** A fresh instance of `module` with helpers around its exports. */
export function instantiate(module) {
  const x = new WebAssembly.Instance(module, {}).exports;
  const bytes = (ptr, len) => new Uint8Array(x.memory.buffer, ptr, len);
  const api = {
    x,
    bytes,
    floats: (ptr, len) => new Float32Array(x.memory.buffer, ptr, len),
    doubles: (ptr, len) => new Float64Array(x.memory.buffer, ptr, len),
    /** The last error's text. */
    error: () => new TextDecoder().decode(bytes(x.error_ptr(), x.error_len())),
    /** `ret`, or throws the module's error when it is negative. */
    check(ret) {
      if (ret < 0) throw new Error(api.error());
      return ret;
    },
    /** Copies `data` (a Uint8Array) into the upload buffer; its length. */
    upload(data) {
      if (data.length > x.upload_capacity()) throw new Error(`${data.length} bytes is too large for this page`);
      bytes(x.upload_ptr(), data.length).set(data);
      return data.length;
    },
    /** Writes a file's stem (the name ALE identifies a ROM by); its length in bytes. */
    setName(name) {
      const stem = new TextEncoder().encode(name.replace(/\.[^.]*$/, "")).slice(0, 64);
      bytes(x.name_ptr(), stem.length).set(stem);
      return stem.length;
    },
  };
  return api;
}

/** FNV-1a 64 of `data` as 16 hex digits (the digest of fixtures/ale/README.md). */
export function fnv1a64(data) {
  let h = 0xcbf29ce484222325n;
  const prime = 0x100000001b3n;
  const mask = 0xffffffffffffffffn;
  for (const b of data) h = ((h ^ BigInt(b)) * prime) & mask;
  return h.toString(16).padStart(16, "0");
}
