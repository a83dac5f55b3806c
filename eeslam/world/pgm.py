"""Netpbm greyscale images (PGM): binary ``P5`` and ASCII ``P2``, 8- or 16-bit.

Images are returned as on disk: row 0 is the *top* row (flip with
:func:`eeslam.geometry.grid_to_ros_image_rows` for the grid convention).
Reference: the Netpbm PGM specification (maxval 1..65535; 16-bit samples are big-endian;
``#`` comments in the header run to the end of the line).

OpenCV (``cv2.imdecode(..., cv2.IMREAD_UNCHANGED)``) decodes the samples. The header and the
size of the body are checked here first, so that every bad file gets the project's message
naming the file and the field (OpenCV only logs "can't read data"), and OpenCV is handed the
header with maxval 255 (8-bit) or 65535 (16-bit): it would otherwise rescale ASCII samples of
a smaller maxval to 0..255 and clip samples above maxval, where this reader returns the
samples as stored and refuses those above maxval. Writing (:func:`encode_pgm`) stays here:
OpenCV writes no maxval other than 255 / 65535.
"""

from __future__ import annotations

import re
from pathlib import Path

import cv2
import numpy as np

from eeslam.errors import EeslamInputError
from eeslam.world.fields import MAX_CELLS_PER_SIDE, check_grid_size

_WS = b" \t\n\r\v\f"
_TOKEN = re.compile(rb"\S+")


def _header_tokens(data: bytes, path: Path, count: int) -> tuple[list[bytes], int]:
    """The first ``count`` whitespace-separated header tokens (comments skipped) and the offset
    just after the last one."""
    tokens: list[bytes] = []
    pos = 0
    n = len(data)
    while len(tokens) < count:
        while pos < n and data[pos] in _WS:
            pos += 1
        if pos >= n:
            raise EeslamInputError(path, "header", f"ends after {len(tokens)} of {count} fields")
        if data[pos] == ord("#"):
            end = data.find(b"\n", pos)
            pos = n if end < 0 else end + 1
            continue
        match = _TOKEN.match(data, pos)
        assert match is not None
        token = match.group(0)
        hash_at = token.find(b"#")
        if hash_at > 0:
            token = token[:hash_at]
        tokens.append(token)
        pos += len(token)
    return tokens, pos


def _header_int(token: bytes, path: Path, field: str, lo: int, hi: int) -> int:
    if not token.isdigit():
        raise EeslamInputError(path, field, f"expected a decimal integer, got {token[:20]!r}")
    value = int(token)
    if not lo <= value <= hi:
        raise EeslamInputError(path, field, f"must lie in [{lo}, {hi}], got {value}")
    return value


def _checked_body(data: bytes, pos: int, magic: bytes, width: int, height: int, maxval: int,
                  path: Path) -> bytes:
    """The pixel bytes after the header (``pos``), checked to hold ``width * height`` samples
    that OpenCV decodes without clipping."""
    count = width * height
    if magic == b"P5":
        if pos >= len(data) or data[pos] not in _WS:
            raise EeslamInputError(path, "header", "no whitespace after maxval")
        need = count * (2 if maxval > 255 else 1)
        if len(data) - pos - 1 < need:
            raise EeslamInputError(
                path, "pixels", f"truncated: {len(data) - pos - 1} bytes for {width}x{height} "
                f"pixels ({need} bytes needed)",
            )
        return data[pos + 1:pos + 1 + need]
    samples = data[pos:].split()[:count]
    if len(samples) < count:
        raise EeslamInputError(path, "pixels",
                               f"truncated: {len(samples)} of {count} ASCII samples")
    digits = len(str(maxval))
    for sample in samples:
        if not sample.isdigit():
            what = "negative" if sample[:1] == b"-" and sample[1:].isdigit() else "non-integer"
            raise EeslamInputError(path, "pixels", f"{what} ASCII sample")
        if len(sample) >= digits and int(sample) > maxval:  # OpenCV would clip it
            raise EeslamInputError(path, "pixels", f"sample {int(sample)} > maxval {maxval}")
    return b" ".join(samples) + b"\n"


def parse_pgm(data: bytes, path: str | Path = "<bytes>") -> tuple[np.ndarray, int]:
    """Decode PGM bytes.

    Returns
    -------
    image, maxval
        ``uint16`` array ``(height, width)`` (row 0 = top) and the header's maxval.

    Raises
    ------
    EeslamInputError
        On a bad magic number or header field, absurd dimensions, truncated or out-of-range pixels.
    """
    path = Path(path)
    magic = data[:2]
    if magic not in (b"P5", b"P2"):
        raise EeslamInputError(path, "magic", f"not a P5/P2 PGM (starts with {data[:2]!r})")
    tokens, pos = _header_tokens(data, path, 4)
    if tokens[0] != magic:
        raise EeslamInputError(path, "magic", f"bad magic token {tokens[0][:20]!r}")
    width = _header_int(tokens[1], path, "width", 1, MAX_CELLS_PER_SIDE)
    height = _header_int(tokens[2], path, "height", 1, MAX_CELLS_PER_SIDE)
    maxval = _header_int(tokens[3], path, "maxval", 1, 65535)
    check_grid_size(width, height, path)
    body = _checked_body(data, pos, magic, width, height, maxval, path)
    full = 255 if maxval <= 255 else 65535
    canonical = b"%s\n%d %d\n%d\n" % (magic, width, height, full) + body
    image = cv2.imdecode(np.frombuffer(canonical, dtype=np.uint8), cv2.IMREAD_UNCHANGED)
    if image is None or image.shape != (height, width):  # not reached after the checks above
        raise EeslamInputError(path, "pixels", "OpenCV could not decode the samples")
    if int(image.max()) > maxval:
        raise EeslamInputError(path, "pixels", f"sample {int(image.max())} > maxval {maxval}")
    return image.astype(np.uint16).reshape(height, width), maxval


def read_pgm(path: str | Path) -> tuple[np.ndarray, int]:
    """Read a PGM file; see :func:`parse_pgm`."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except (OSError, ValueError) as exc:
        raise EeslamInputError(path, "image", f"cannot read: {exc}") from None
    return parse_pgm(data, path)


def encode_pgm(image: np.ndarray, maxval: int = 255, binary: bool = True) -> bytes:
    """Encode an integer ``(height, width)`` image (row 0 = top) as P5 (``binary``) or P2 bytes."""
    img = np.asarray(image)
    if img.ndim != 2 or img.size == 0:
        raise ValueError(f"expected a non-empty 2-D image, got shape {img.shape}")
    if not 1 <= maxval <= 65535 or int(img.min()) < 0 or int(img.max()) > maxval:
        raise ValueError(f"samples must lie in [0, maxval={maxval}]")
    height, width = img.shape
    header = f"{'P5' if binary else 'P2'}\n# eeslam\n{width} {height}\n{maxval}\n".encode()
    if binary:
        dtype = ">u2" if maxval > 255 else "u1"
        return header + img.astype(dtype).tobytes()
    lines = [" ".join(str(int(v)) for v in row) for row in img]
    return header + ("\n".join(lines) + "\n").encode()
