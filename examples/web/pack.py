#!/usr/bin/env python3
"""Drops the runs of zero bytes from a wasm module's data segments.

    pack.py IN.wasm OUT.wasm

A module's own memory starts zeroed, so zeros in an active data segment are only
download size. rustc puts a static in a data segment when any byte of its initial value
is non-zero: `Params::zeroed()` is 2.7 MB of zeros and one action count, and so is
written out whole. This splits each segment around runs of 64 or more zeros (what
binaryen's memory packing does) and updates the DataCount section.
"""

import sys

MIN_RUN = 64


def leb(b, i):
    r = s = 0
    while True:
        x = b[i]
        i += 1
        r |= (x & 0x7F) << s
        s += 7
        if x < 0x80:
            return r, i


def uleb(n):
    out = bytearray()
    while True:
        x = n & 0x7F
        n >>= 7
        out.append(x | (0x80 if n else 0))
        if not n:
            return bytes(out)


def sleb(n):
    out = bytearray()
    while True:
        x = n & 0x7F
        n >>= 7
        done = (n == 0 and not x & 0x40) or (n == -1 and x & 0x40)
        out.append(x | (0 if done else 0x80))
        if done:
            return bytes(out)


def split(data):
    """(start, bytes) runs of `data` without zero runs of MIN_RUN or more."""
    pieces, start, i = [], None, 0
    n = len(data)
    while i < n:
        if data[i] == 0:
            j = i
            while j < n and data[j] == 0:
                j += 1
            if j - i >= MIN_RUN:
                if start is not None:
                    pieces.append((start, data[start:i]))
                    start = None
                i = j
                continue
            i = j
        else:
            if start is None:
                start = i
            i += 1
    if start is not None:
        pieces.append((start, data[start:n]))
    return pieces


def pack_data(body):
    count, i = leb(body, 0)
    segments = []
    for _ in range(count):
        flag, i = leb(body, i)
        if flag != 0 or body[i] != 0x41:
            raise SystemExit("only active segments with an i32.const offset are handled")
        offset, i = leb(body, i + 1)  # small positive offsets: unsigned and signed agree
        if body[i] != 0x0B:
            raise SystemExit("unexpected offset expression")
        size, i = leb(body, i + 1)
        data = body[i:i + size]
        i += size
        for start, piece in split(data):
            segments.append((offset + start, piece))
    out = bytearray(uleb(len(segments)))
    for offset, piece in segments:
        out += b"\x00\x41" + sleb(offset) + b"\x0b" + uleb(len(piece)) + piece
    return bytes(out), len(segments)


def main():
    src = open(sys.argv[1], "rb").read()
    assert src[:4] == b"\0asm", "not a wasm module"
    sections, i = [], 8
    while i < len(src):
        sid = src[i]
        size, j = leb(src, i + 1)
        sections.append([sid, src[j:j + size]])
        i = j + size
    n_segments = None
    for s in sections:
        if s[0] == 11:
            s[1], n_segments = pack_data(s[1])
    for s in sections:
        if s[0] == 12 and n_segments is not None:
            s[1] = uleb(n_segments)
    out = bytearray(src[:8])
    for sid, body in sections:
        out += bytes([sid]) + uleb(len(body)) + body
    open(sys.argv[2], "wb").write(out)
    print(f"{sys.argv[2]}: {len(src):,} -> {len(out):,} bytes")


if __name__ == "__main__":
    main()
