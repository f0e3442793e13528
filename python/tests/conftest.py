"""Shared helpers for the Python package's tests: the command-line binary
(to compare with), a CSV reader that keeps every f64 exact, and a small PNG
decoder (so that the tests need nothing beyond NumPy)."""

import csv
import os
import pathlib
import struct
import subprocess
import zlib

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def binary() -> pathlib.Path:
    """The quadframe binary: $QUADFRAME_BIN, else target/release/quadframe."""
    path = pathlib.Path(os.environ.get("QUADFRAME_BIN", ROOT / "target/release/quadframe"))
    if not path.is_file():
        pytest.fail(f"no quadframe binary at {path}: run `cargo build --release` or set QUADFRAME_BIN")
    return path


def cli(*args, cwd=None, check=True):
    """Run the binary quietly; its CompletedProcess (text)."""
    done = subprocess.run(
        [str(binary()), "-q", *args], cwd=cwd, capture_output=True, text=True, timeout=600
    )
    if check and done.returncode != 0:
        raise AssertionError(f"quadframe {' '.join(args)} failed ({done.returncode}): {done.stderr}")
    return done


def cli_error(*args, cwd=None):
    """The message the binary prints for a refused run (after `error: `), and its exit code."""
    done = cli(*args, cwd=cwd, check=False)
    assert done.returncode != 0, "the command line accepted it"
    lines = [line for line in done.stderr.splitlines() if line.startswith("error: ")]
    assert lines, done.stderr
    return lines[-1][len("error: "):], done.returncode


def read_csv(path):
    """A CSV as its header and its rows of strings."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def column(header, rows, name):
    """One column as float64 (Python's float() reads Rust's shortest form exactly)."""
    k = header.index(name)
    return np.array([float(r[k]) for r in rows], dtype=np.float64)


def assert_bits_equal(actual, expected):
    """Equal bit for bit (so -0.0 differs from 0.0 and NaNs compare)."""
    actual = np.ascontiguousarray(actual, dtype=np.float64)
    expected = np.ascontiguousarray(expected, dtype=np.float64)
    assert actual.shape == expected.shape
    differ = actual.view(np.uint64) != expected.view(np.uint64)
    assert not differ.any(), f"{differ.sum()} values differ, first at {np.argwhere(differ)[0]}"


def read_png(path):
    """An 8-bit RGBA, non-interlaced PNG as an (h, w, 4) uint8 array."""
    data = pathlib.Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, width, height = 8, b"", 0, 0
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        kind = data[pos + 4 : pos + 8]
        body = data[pos + 8 : pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert (depth, colour, interlace) == (8, 6, 0), "not 8-bit RGBA"
        elif kind == b"IDAT":
            idat += body
    raw = zlib.decompress(idat)
    stride = width * 4
    out = np.zeros((height, stride), dtype=np.uint8)
    prev = np.zeros(stride, dtype=np.int32)
    for y in range(height):
        line = raw[y * (stride + 1) : (y + 1) * (stride + 1)]
        kind, row = line[0], np.frombuffer(line[1:], dtype=np.uint8).astype(np.int32)
        if kind == 0:
            cur = row
        elif kind == 2:
            cur = (row + prev) & 0xFF
        else:
            cur = np.zeros(stride, dtype=np.int32)
            for x in range(stride):
                a = cur[x - 4] if x >= 4 else 0
                b = prev[x]
                c = prev[x - 4] if x >= 4 else 0
                if kind == 1:
                    pred = a
                elif kind == 3:
                    pred = (a + b) // 2
                else:
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                cur[x] = (row[x] + pred) & 0xFF
        out[y] = cur
        prev = cur
    return out.reshape(height, width, 4)
