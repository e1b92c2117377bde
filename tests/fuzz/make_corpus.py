#!/usr/bin/env python3
"""Writes the seed corpora of the fuzz targets from tests/vectors/protocol_v1.txt.

fuzz_datagram: each golden frame as is. fuzz_stream: chunk-size byte, then golden frames with
garbage between them. fuzz_semantic: direction/type byte, then each golden frame's payload.
Run from anywhere; rewrites tests/fuzz/corpus/.
"""
import os

here = os.path.dirname(os.path.abspath(__file__))
vectors = os.path.join(here, "..", "vectors", "protocol_v1.txt")
types = [0x01, 0x02, 0x03, 0x10, 0x11, 0x12, 0x13, 0x20, 0x21, 0x7E]
frames = []
for line in open(vectors):
    if line.startswith("#") or not line.strip():
        continue
    name, direction, _t, hexs = line.split()
    frames.append((name, direction, bytes.fromhex(hexs)))


def write(target, name, data):
    d = os.path.join(here, "corpus", target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


for name, direction, b in frames:
    write("fuzz_datagram", name, b)
    if b[2] == 1 and b[3] in types:
        sel = types.index(b[3]) | (0x80 if direction == "c2h" else 0)
        write("fuzz_semantic", name, bytes([sel]) + b[14:-16])
stream = bytearray([7])
for i, (_n, _d, b) in enumerate(frames):
    stream += bytes([0x53, i & 0xFF, 0x00]) + b
write("fuzz_stream", "conversation", bytes(stream))
write("fuzz_stream", "back_to_back", bytes([64]) + b"".join(b for _n, _d, b in frames[:6]))
