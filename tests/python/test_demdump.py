"""Tests of tools/python/demdump.py against dumps written by the C++ library.

The dumps come from the test program dump_fixture (tests/dump_fixture.cpp), found at
$DEM_BUILD_DIR/bin/dump_fixture (DEM_BUILD_DIR defaults to /work/main/build); the tests
are skipped if it has not been built. Run with

    /usr/bin/python3 -m unittest discover -s tests/python
"""

import os
import shutil
import struct
import subprocess
import sys
import tempfile
import unittest
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tools", "python"))

import numpy as np  # noqa: E402

import demdump  # noqa: E402

BUILD_DIR = os.environ.get("DEM_BUILD_DIR", "/work/main/build")
FIXTURE = os.path.join(BUILD_DIR, "bin", "dump_fixture")


def expected(name, k, i, j, type_):
    """Element i of array `name` (the j-th of FIELDS) in frame k: the rule of
    dump_fixture.cpp."""
    if type_ == "str":
        return "top" if i == 0 else "bottom"
    if type_ == "f64":
        return 1000.0 * k + j + i / 8
    if type_ == "i32":
        return i % 3 - 1
    return 1000 * k + 10 * j + i


@unittest.skipUnless(os.access(FIXTURE, os.X_OK), f"{FIXTURE} not built")
class DemDumpTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="demdump_test_")
        self.path = os.path.join(self.dir, "fixture.bin")
        subprocess.run([FIXTURE, self.path], check=True)
        with open(self.path, "rb") as f:
            self.bytes = f.read()

    def tearDown(self):
        shutil.rmtree(self.dir)

    def write(self, name, data):
        path = os.path.join(self.dir, name)
        with open(path, "wb") as f:
            f.write(data)
        return path

    def frame_offsets(self):
        with demdump.open_dump(self.path) as dump:
            offsets = [dump.offset]
            for _ in dump:
                offsets.append(dump.offset)
        return offsets

    def test_fields_match_the_cpp_table(self):
        out = subprocess.run([FIXTURE, "--layout"], check=True, capture_output=True,
                             text=True).stdout
        cpp = [tuple(line.split()) for line in out.splitlines()]
        self.assertEqual(cpp, list(demdump.FIELDS))

    def test_known_values(self):
        frames = demdump.read_all(self.path)
        self.assertEqual(len(frames), 2)
        for k, f in enumerate(frames):
            self.assertEqual(f.index, k)
            self.assertEqual(f.step, 1000 * (k + 1))
            self.assertEqual(f.time, 0.125 * (k + 1))
            self.assertEqual(f.wedge_angle, 0.25)
            self.assertEqual((f.particles, f.contacts, f.walls), (3 + k, 2 * k, 2))
            for j, (name, extent, type_) in enumerate(demdump.FIELDS):
                a = getattr(f, name)
                n = {"particles": 3 + k, "contacts": 2 * k, "walls": 2}[extent]
                want = [expected(name, k, i, j, type_) for i in range(n)]
                if type_ == "str":
                    self.assertEqual(a, want, name)
                else:
                    self.assertEqual(a.dtype, np.dtype(demdump._DTYPES[type_]), name)
                    np.testing.assert_array_equal(a, np.array(want, dtype=a.dtype), name)
        # A few by hand, in case the rule above and the fixture agree on a mistake.
        self.assertEqual(frames[1].x[3], 1002.375)
        self.assertEqual(frames[0].id.tolist(), [0, 1, 2])
        self.assertEqual(frames[1].c_image.tolist(), [-1, 0])
        self.assertEqual(frames[1].wall_name, ["top", "bottom"])
        frames[1].x[0] = 5.0  # arrays are writable

    def test_streaming_and_offsets(self):
        with demdump.open_dump(self.path) as dump:
            first = dump.next_frame()
            self.assertEqual(first.offset, 32)
            second = dump.next_frame()
            self.assertIsNone(dump.next_frame())
            self.assertEqual(dump.offset, len(self.bytes))
            self.assertEqual(dump.frames_read, 2)
        self.assertIn("step 2000", repr(second))

    def test_torn_tail_at_every_offset(self):
        offsets = self.frame_offsets()
        start, end = offsets[1], offsets[2]
        for cut in range(start + 1, end):
            path = self.write("torn.bin", self.bytes[:cut])
            with demdump.open_dump(path) as dump:
                self.assertEqual(dump.next_frame().step, 1000)
                with self.assertRaises(demdump.TornFrameError) as e:
                    dump.next_frame()
            msg = str(e.exception)
            self.assertTrue(msg.startswith(f"{path}: frame 1 at byte {start} is torn"), msg)
            self.assertIn(f"file ends {cut - start} bytes into", msg)
            self.assertEqual((e.exception.frames_read, e.exception.offset), (1, start))
            self.assertEqual(len(demdump.read_all(path, allow_torn_tail=True)), 1)
            with self.assertRaises(demdump.TornFrameError):
                demdump.read_all(path)

    def test_torn_frame_is_read_once_finished(self):
        offsets = self.frame_offsets()
        path = self.write("growing.bin", self.bytes[:offsets[1] + 40])
        with demdump.open_dump(path) as dump:
            dump.next_frame()
            with self.assertRaises(demdump.TornFrameError):
                dump.next_frame()
            with open(path, "ab") as f:
                f.write(self.bytes[offsets[1] + 40:])
            self.assertEqual(dump.next_frame().step, 2000)

    def test_header_errors(self):
        cases = [
            (b"", "empty file"),
            (b"#!/bin/sh\necho not a dump\n", "not a dump file (bad magic)"),
            (self.bytes[:8] + struct.pack("<I", 7) + self.bytes[12:],
             "dump format version 7, this reader reads version 1"),
            (self.bytes[:12] + struct.pack("<I", 0x04030201) + self.bytes[16:], "big-endian"),
            (self.bytes[:10], "truncated file header (10 of 20 bytes)"),
        ]
        for data, what in cases:
            path = self.write("bad.bin", data)
            with self.assertRaises(demdump.DumpError) as e:
                demdump.read_all(path)
            self.assertNotIsInstance(e.exception, demdump.TornFrameError)
            self.assertTrue(str(e.exception).startswith(path + ": "), str(e.exception))
            self.assertIn(what, str(e.exception))

    def test_checksum_mismatch(self):
        offsets = self.frame_offsets()
        data = bytearray(self.bytes)
        data[offsets[1] + 12 + 100] ^= 0x01
        path = self.write("flipped.bin", bytes(data))
        with demdump.open_dump(path) as dump:
            dump.next_frame()
            with self.assertRaises(demdump.DumpError) as e:
                dump.next_frame()
        self.assertIn(f"{path}: frame 1 at byte {offsets[1]}: checksum mismatch",
                      str(e.exception))

    def test_counts_mismatch_with_valid_checksum(self):
        start = self.frame_offsets()[0]
        (length,) = struct.unpack_from("<Q", self.bytes, start + 4)
        for field, value in ((24, 4), (24, 2), (32, 1), (40, 1 << 62)):
            data = bytearray(self.bytes)
            payload = start + 12
            struct.pack_into("<Q", data, payload + field, value)
            crc = zlib.crc32(bytes(data[payload:payload + length]))
            struct.pack_into("<I", data, payload + length, crc)
            path = self.write("counts.bin", bytes(data))
            with self.assertRaises(demdump.DumpError) as e:
                demdump.read_all(path)
            self.assertIn(f"{path}: frame 0 at byte 32: counts do not match",
                          str(e.exception))

    def test_missing_file(self):
        with self.assertRaises(OSError):
            demdump.open_dump(os.path.join(self.dir, "nope.bin"))


if __name__ == "__main__":
    unittest.main()
