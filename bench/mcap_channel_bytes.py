#!/usr/bin/env python3
"""What each channel of a run.mcap costs after compression (docs/performance.md, "Recording").

Reads the file's chunks (MCAP spec: Chunk records at the top level; zstd chunks decompressed
with the `zstd` command, not with Sextant's reader), and for every channel reports its
uncompressed message bytes and its marginal compressed bytes: the chunks compressed again
(with `zstd -LEVEL ZSTD_ARGS` over each chunk's records; by default the writer's level and
parameters, McapWriterOptions) with and without that channel's Message records. The sum of the
marginal bytes is not the file: what channels share (a pose in /agents and /formation) is
counted in neither. The zstd command does not compress exactly as the library does: compare
"recompressed" with the file's chunks ("file_bytes" includes the indexes and the summary).

usage: mcap_channel_bytes.py FILE [--level 1] [--zstd-args "--zstd=wlog=22,hlog=15"]
"""
import argparse
import json
import struct
import subprocess
import sys

MAGIC = b"\x89MCAP0\r\n"


def records(buffer, start=0, end=None):
    """(opcode, content) of every record in buffer[start:end]."""
    at, end = start, len(buffer) if end is None else end
    while at + 9 <= end:
        opcode = buffer[at]
        (length,) = struct.unpack_from("<Q", buffer, at + 1)
        yield opcode, buffer[at + 9:at + 9 + length]
        at += 9 + length


def chunks(buffer):
    """The uncompressed records of every chunk of the file."""
    for opcode, content in records(buffer, len(MAGIC)):
        if opcode == 0x0F:  # footer
            break
        if opcode != 0x06:  # chunk
            continue
        _start, _end, size, _crc = struct.unpack_from("<QQQI", content, 0)
        at = 28
        (n,) = struct.unpack_from("<I", content, at)
        compression = content[at + 4:at + 4 + n].decode()
        at += 4 + n
        (length,) = struct.unpack_from("<Q", content, at)
        data = content[at + 8:at + 8 + length]
        if compression == "zstd":
            data = subprocess.run(["zstd", "-dc"], input=data, stdout=subprocess.PIPE,
                                  check=True).stdout
        elif compression:
            sys.exit(f"compression {compression} not handled")
        assert len(data) == size
        yield data


def compressed(data, args):
    return len(subprocess.run(["zstd", "-c", *args], input=data, stdout=subprocess.PIPE,
                              check=True).stdout)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("file")
    parser.add_argument("--level", type=int, default=1)
    parser.add_argument("--zstd-args", default="--zstd=wlog=22,hlog=15",
                        help="more zstd arguments (default: the writer's window and hash logs)")
    args = parser.parse_args()
    with open(args.file, "rb") as f:
        buffer = f.read()
    assert buffer.startswith(MAGIC), "not an MCAP file"
    topics = {}
    for opcode, content in records(buffer, len(MAGIC)):
        if opcode == 0x04:  # channel
            (channel,) = struct.unpack_from("<H", content, 0)
            (n,) = struct.unpack_from("<I", content, 4)
            topics[channel] = content[8:8 + n].decode()
        elif opcode in (0x06, 0x0F):
            break
    zargs = [f"-{args.level}", *args.zstd_args.split()]
    total = {"file_bytes": len(buffer), "chunks": 0, "chunk_records": 0, "recompressed": 0}
    per = {t: {"messages": 0, "uncompressed": 0, "marginal_compressed": 0} for t in topics.values()}
    for data in chunks(buffer):
        total["chunks"] += 1
        total["chunk_records"] += len(data)
        whole = compressed(data, zargs)
        total["recompressed"] += whole
        by_channel = {}
        for opcode, content in records(data):
            if opcode != 0x05:
                continue
            (channel,) = struct.unpack_from("<H", content, 0)
            by_channel.setdefault(channel, []).append(content)
        for channel, messages in by_channel.items():
            t = per[topics[channel]]
            t["messages"] += len(messages)
            t["uncompressed"] += sum(len(m) - 22 for m in messages)
            without = bytearray()
            for opcode, content in records(data):
                if opcode == 0x05 and struct.unpack_from("<H", content, 0)[0] == channel:
                    continue
                without += bytes([opcode]) + struct.pack("<Q", len(content)) + content
            t["marginal_compressed"] += whole - compressed(bytes(without), zargs)
    print(json.dumps({"total": total, "channels": per}, indent=2))


if __name__ == "__main__":
    main()
