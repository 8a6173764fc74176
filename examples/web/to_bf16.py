#!/usr/bin/env python3
"""Rewrites a safetensors file's F32 tensors as BF16 (round to nearest, ties to even).

    to_bf16.py IN.safetensors OUT.safetensors

How the page's Catch network was made small: `std-host train` writes F32, the core reads
F32, F16 and BF16 alike. Standard library only.
"""

import array
import json
import struct
import sys


def main():
    src = open(sys.argv[1], "rb").read()
    (n,) = struct.unpack_from("<Q", src, 0)
    header = json.loads(src[8:8 + n])
    data = src[8 + n:]
    out_header, chunks, offset = {}, [], 0
    names = sorted((k for k in header if k != "__metadata__"), key=lambda k: header[k]["data_offsets"][0])
    for name in names:
        t = header[name]
        b, e = t["data_offsets"]
        raw = data[b:e]
        if t["dtype"] == "F32":
            words = array.array("I", raw)
            if sys.byteorder != "little":
                words.byteswap()
            halves = array.array("H", (((w + 0x7FFF + ((w >> 16) & 1)) >> 16) & 0xFFFF for w in words))
            if sys.byteorder != "little":
                halves.byteswap()
            raw, dtype = halves.tobytes(), "BF16"
        else:
            dtype = t["dtype"]
        out_header[name] = {"dtype": dtype, "shape": t["shape"], "data_offsets": [offset, offset + len(raw)]}
        chunks.append(raw)
        offset += len(raw)
    if "__metadata__" in header:
        out_header["__metadata__"] = header["__metadata__"]
    text = json.dumps(out_header, separators=(",", ":")).encode()
    text += b" " * (-len(text) % 8)
    with open(sys.argv[2], "wb") as f:
        f.write(struct.pack("<Q", len(text)) + text + b"".join(chunks))


if __name__ == "__main__":
    main()
