"""Read DEM binary dump files (``dem`` run output) into numpy arrays.

The format is documented in ``docs/dump-format.md``; this module follows it and checks
a file exactly as the C++ reader (``dem::dump::Reader``) does: file header magic,
endianness tag and version; for each frame the frame magic, that the frame fits in the
file, the end magic, the CRC-32 of the payload and that the counts match its length.

Usage::

    import demdump
    for frame in demdump.open_dump("run/dump.bin"):
        print(frame.step, frame.time, frame.x.mean())

    frames = demdump.read_all("run/dump.bin")

Every frame carries the arrays of the C++ ``dem::dump::Frame`` under the same names
(``id``, ``x``, ..., ``c_id1``, ..., ``wall_name``, ...), listed in ``FIELDS``. A file
that ends inside a frame (what a crash while writing leaves) raises
``TornFrameError`` after the whole frames before it; any other damage raises
``DumpError``. Both carry the path and the frame in their message.

Only numpy and the standard library are needed.
"""

import os
import stat
import struct
import zlib

import numpy as np

__all__ = [
    "FIELDS",
    "FORMAT_VERSION",
    "DumpError",
    "TornFrameError",
    "Frame",
    "DumpReader",
    "open_dump",
    "read_all",
]

FORMAT_VERSION = 1

# The payload arrays in file order: (name, count, type). The count is the number of
# particles, contacts or walls of the frame. Types: u64/u32/i32/f64 little-endian,
# str = u32 length + that many bytes (UTF-8). This must match dem::dump::for_each_array
# (dumpfile/include/dem/dump.hpp); tests/python/test_demdump.py checks it against
# `dump_fixture --layout`, which prints that list.
FIELDS = (
    [("id", "particles", "u64"), ("material", "particles", "u32")]
    + [(n, "particles", "f64") for n in
       ("x", "y", "z", "radius", "vx", "vy", "vz", "wx", "wy", "wz", "rotx", "roty", "rotz")]
    + [("c_id1", "contacts", "u64"), ("c_id2", "contacts", "u64"),
       ("c_image", "contacts", "i32")]
    + [(n, "contacts", "f64") for n in
       ("c_overlap", "c_fnx", "c_fny", "c_fnz", "c_ftx", "c_fty", "c_ftz",
        "c_bx", "c_by", "c_bz", "c_px", "c_py", "c_pz")]
    + [("wall_name", "walls", "str")]
    + [(n, "walls", "f64") for n in
       ("wall_px", "wall_py", "wall_pz", "wall_nx", "wall_ny", "wall_nz",
        "wall_fx", "wall_fy", "wall_fz", "wall_tx", "wall_ty", "wall_tz")]
)

_DTYPES = {"u64": np.dtype("<u8"), "u32": np.dtype("<u4"), "i32": np.dtype("<i4"),
           "f64": np.dtype("<f8")}
_MIN_SIZE = {"u64": 8, "u32": 4, "i32": 4, "f64": 8, "str": 4}

_FILE_MAGIC = b"DEMDUMP\0"
_FRAME_MAGIC = b"FRAM"
_END_MAGIC = b"EMAR"
_ENDIAN_TAG = 0x01020304
_HEADER_KNOWN = 20  # magic, version, endianness tag, header size
_HEADER_MAX = 1 << 20
_FRAME_HEAD = 12  # "FRAM", u64 payload length
_FRAME_TAIL = 8  # u32 CRC-32, "EMAR"
_PAYLOAD_FIXED = 48  # step, time, wedge_angle, three counts


class DumpError(ValueError):
    """A dump file that is not one, is of another version, or is corrupt."""


class TornFrameError(DumpError):
    """The file ends inside a frame: the frames before it are whole.

    This is what a crash of the writer leaves behind (or a run still writing).
    ``frames_read`` is the number of whole frames before the torn one and ``offset``
    the byte offset where the torn frame starts.
    """

    def __init__(self, message, frames_read, offset):
        super().__init__(message)
        self.frames_read = frames_read
        self.offset = offset


class Frame:
    """One frame: ``step``, ``time``, ``wedge_angle`` and one numpy array per name in
    ``FIELDS`` (``wall_name`` is a list of str). ``index`` is the frame's number in the
    file (from 0) and ``offset`` its byte offset. Arrays are writable and own no file.
    """

    def __init__(self, index, offset, step, time, wedge_angle):
        self.index = index
        self.offset = offset
        self.step = step
        self.time = time
        self.wedge_angle = wedge_angle

    @property
    def particles(self):
        """Number of particles."""
        return len(self.id)

    @property
    def contacts(self):
        """Number of sphere-sphere contacts."""
        return len(self.c_id1)

    @property
    def walls(self):
        """Number of walls."""
        return len(self.wall_name)

    def __repr__(self):
        return (f"<demdump.Frame {self.index}: step {self.step}, time {self.time:g}, "
                f"{self.particles} particles, {self.contacts} contacts, "
                f"{self.walls} walls>")


class DumpReader:
    """Streams the frames of a dump file, one in memory at a time.

    Iterate over it (or call ``next_frame()``); use it as a context manager or call
    ``close()``. Opening checks the file header and raises ``DumpError`` (or
    ``OSError`` if the file cannot be opened).
    """

    def __init__(self, path):
        self.path = str(path)
        self.frames_read = 0
        self._file = open(self.path, "rb")
        try:
            self.offset = self._read_header()
        except BaseException:
            self._file.close()
            raise

    def _fail(self, what):
        raise DumpError(f"{self.path}: {what}")

    def _read_header(self):
        h = self._file.read(_HEADER_KNOWN)
        if not h:
            self._fail("empty file")
        if h[:len(_FILE_MAGIC)] != _FILE_MAGIC[:len(h)]:
            self._fail("not a dump file (bad magic)")
        if len(h) < _HEADER_KNOWN:
            self._fail(f"truncated file header ({len(h)} of {_HEADER_KNOWN} bytes)")
        version, tag, header_size = struct.unpack_from("<III", h, 8)
        # The tag first: the other fields mean nothing in the wrong byte order.
        if tag == 0x04030201:
            self._fail("dump written in big-endian byte order, this reader reads "
                       "little-endian")
        if tag != _ENDIAN_TAG:
            self._fail(f"bad endianness tag 0x{tag:08x}")
        if version != FORMAT_VERSION:
            self._fail(f"dump format version {version}, this reader reads version "
                       f"{FORMAT_VERSION}")
        if not _HEADER_KNOWN <= header_size <= _HEADER_MAX:
            self._fail(f"bad header size {header_size}")
        # Reserved bytes and fields a later writer appended to the header are skipped.
        rest = header_size - _HEADER_KNOWN
        if len(self._file.read(rest)) != rest:
            self._fail(f"truncated file header (shorter than its declared "
                       f"{header_size} bytes)")
        return header_size

    def close(self):
        """Closes the file."""
        self._file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __iter__(self):
        while True:
            frame = self.next_frame()
            if frame is None:
                return
            yield frame

    def next_frame(self):
        """Returns the next ``Frame``, or None at the clean end of the file.

        Raises ``TornFrameError`` if the file ends inside the frame (the reader then
        stays at the frame's start, so a later call may succeed if a writer is still
        running) and ``DumpError`` for any other damage.
        """
        where = f"{self.path}: frame {self.frames_read} at byte {self.offset}"

        def corrupt(what):
            raise DumpError(f"{where}: {what}")

        def torn(got, of):
            self._file.seek(self.offset)
            raise TornFrameError(f"{where} is torn (file ends {got} bytes into {of})",
                                 self.frames_read, self.offset)

        head = self._file.read(_FRAME_HEAD)
        if not head:
            return None  # the file ends on a frame boundary
        if head[:4] != _FRAME_MAGIC[:len(head)]:
            corrupt("bad frame magic (not a frame boundary: the file is corrupt)")
        if len(head) < _FRAME_HEAD:
            torn(len(head), "the 12-byte frame header")
        (length,) = struct.unpack_from("<Q", head, 4)
        if length < _PAYLOAD_FIXED:
            corrupt(f"bad payload length {length}")
        frame_size = _FRAME_HEAD + length + _FRAME_TAIL
        of = f"a {frame_size}-byte frame"
        # Against the file size first, so that a bad length is not allocated.
        file_size = _file_size(self._file)
        if file_size is not None and file_size < self.offset + frame_size:
            torn(max(file_size - self.offset, 0), of)
        body = bytearray(length + _FRAME_TAIL)  # bytearray: the arrays stay writable
        got = self._file.readinto(body)
        if got < len(body):
            torn(_FRAME_HEAD + got, of)

        # The CRC does not cover the length field; the end magic is what catches a
        # wrong one.
        if body[length + 4:] != _END_MAGIC:
            corrupt(f"bad end magic (wrong payload length {length}?)")
        (stored,) = struct.unpack_from("<I", body, length)
        computed = zlib.crc32(memoryview(body)[:length]) & 0xFFFFFFFF
        if stored != computed:
            corrupt(f"checksum mismatch (stored 0x{stored:08x}, computed 0x{computed:08x})")

        step, time, wedge, np_, nc, nw = struct.unpack_from("<QddQQQ", body, 0)
        counts = {"particles": np_, "contacts": nc, "walls": nw}

        def mismatch(need):
            corrupt(f"counts do not match the payload length ({np_} particles, {nc} "
                    f"contacts, {nw} walls need {need} bytes, the payload has {length})")

        # Every element takes at least 4 bytes, so larger counts cannot fit (and the C++
        # reader's sums below cannot overflow).
        if max(np_, nc, nw) > length // 4:
            mismatch(f"more than {length}")
        need = _PAYLOAD_FIXED + sum(counts[e] * _MIN_SIZE[t] for _, e, t in FIELDS)
        if need > length:
            mismatch(f"at least {need}")
        frame = Frame(self.frames_read, self.offset, step, time, wedge)
        pos = _PAYLOAD_FIXED
        for name, extent, type_ in FIELDS:
            n = counts[extent]
            if type_ == "str":
                names = []
                for _ in range(n):
                    (size,) = struct.unpack_from("<I", body, pos)
                    pos += 4
                    need += size
                    if need > length:
                        mismatch(f"more than {length}")
                    names.append(bytes(body[pos:pos + size]).decode("utf-8", "replace"))
                    pos += size
                setattr(frame, name, names)
            else:
                dtype = _DTYPES[type_]
                setattr(frame, name, np.frombuffer(body, dtype, n, pos))
                pos += n * dtype.itemsize
        if pos != length:
            mismatch(str(pos))

        self.offset += frame_size
        self.frames_read += 1
        return frame


def _file_size(f):
    try:
        st = os.fstat(f.fileno())
        return st.st_size if stat.S_ISREG(st.st_mode) else None
    except (OSError, AttributeError, ValueError):
        return None


def open_dump(path):
    """Opens a dump file and returns a ``DumpReader``: iterate over it for the frames.

    >>> with open_dump("run/dump.bin") as dump:       # doctest: +SKIP
    ...     for frame in dump:
    ...         print(frame.step, frame.particles)
    """
    return DumpReader(path)


def read_all(path, allow_torn_tail=False):
    """Reads every frame of a dump into a list.

    With ``allow_torn_tail`` a torn last frame (a crashed or still running writer) is
    dropped instead of raising ``TornFrameError``; other damage always raises.
    """
    frames = []
    with open_dump(path) as dump:
        try:
            for frame in dump:
                frames.append(frame)
        except TornFrameError:
            if not allow_torn_tail:
                raise
    return frames
