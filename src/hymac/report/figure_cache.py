"""Reuse of a figure's PNG when a rerun would draw the same image again.

A PNG that ``hymac analyse`` writes carries, in a ``tEXt`` chunk named ``hymac-figure``,
the key of what it was drawn from and a SHA-256 of its own image data (the ``IDAT``
chunks).  The key (:func:`figure_key`) is a SHA-256 of everything the drawing depends on:
the figure function's name and keyword arguments, the plotted object (the motion's
analysis, pickled: every array and number of it, not only the ones drawn), the source
of the modules that draw (:data:`DRAWING_MODULES`), the versions of matplotlib, numpy and
Pillow, and matplotlib's settings (``rcParams``, which a user's ``matplotlibrc`` can
change).  :func:`encode_png` writes a drawn figure's pixels as such a PNG, stamped.  A rerun into the same folder whose key is the file's, and whose file still holds
the image data it was stamped with (:func:`reusable`), keeps the file instead of drawing
it again; anything else (other data, another version, a file edited, truncated or
written by something else) draws it anew.  Nothing here imports matplotlib: the caller
passes its settings.
"""

from __future__ import annotations

import hashlib
import pickle
import struct
import zlib
from pathlib import Path

__all__ = ["figure_key", "reusable", "stamp", "encode_png", "DRAWING_MODULES"]

#: The modules whose source a figure's key includes (the report's figure functions, the
#: conventions and layout they use, and this module, which encodes the PNG).
DRAWING_MODULES = ("hymac.report.figures", "hymac.pages.figures", "hymac.report.conventions",
                   "hymac.report.figure_cache", "hymac.report.figure_canvas")
_CHUNK = b"hymac-figure"
_PNG = b"\x89PNG\r\n\x1a\n"
_style: dict = {}


def _style_digest(rc_params) -> bytes:
    """Digest of the drawing code, the libraries' versions and matplotlib's settings
    (computed once a process: they do not change while it runs)."""
    key = id(rc_params)
    if key not in _style:
        import importlib
        import importlib.metadata as md

        h = hashlib.sha256()
        for name in DRAWING_MODULES:
            h.update(name.encode() + b"\0" + Path(importlib.import_module(name).__file__).read_bytes())
        for dist in ("matplotlib", "numpy", "pillow"):
            try:
                h.update(f"{dist}={md.version(dist)}\0".encode())
            except md.PackageNotFoundError:
                h.update(f"{dist}=?\0".encode())
        h.update(repr(sorted((k, repr(v)) for k, v in dict(rc_params).items())).encode())
        _style[key] = h.digest()
    return _style[key]


def figure_key(function: str, subject, kwargs: dict, rc_params, fmt: str = "png") -> str | None:
    """SHA-256 (hex) of what the figure ``function(subject, **kwargs)`` is drawn from,
    with matplotlib's settings ``rc_params`` (see the module's docstring); None when the
    subject cannot be pickled (e.g. a script's own callable in it): the figure is then
    drawn every time."""
    h = hashlib.sha256(_style_digest(rc_params))
    h.update(f"{function}\0{fmt}\0{sorted(kwargs.items())!r}\0".encode())
    try:
        h.update(pickle.dumps(subject, protocol=pickle.HIGHEST_PROTOCOL))
    except (pickle.PicklingError, TypeError, AttributeError):
        return None
    return h.hexdigest()


def _chunks(data: bytes):
    """``(type, body)`` of each chunk of a PNG file's bytes; ValueError when malformed."""
    if not data.startswith(_PNG):
        raise ValueError("not a PNG")
    i = len(_PNG)
    while i < len(data):
        if i + 12 > len(data):
            raise ValueError("truncated chunk")
        n, kind = struct.unpack(">I4s", data[i:i + 8])
        body = data[i + 8:i + 8 + n]
        crc = data[i + 8 + n:i + 12 + n]
        if len(body) != n or len(crc) != 4 or struct.unpack(">I", crc)[0] != zlib.crc32(kind + body):
            raise ValueError("bad chunk")
        yield kind, body
        if kind == b"IEND":
            return
        i += 12 + n
    raise ValueError("no IEND")


def _image_digest(chunks) -> str:
    h = hashlib.sha256()
    for kind, body in chunks:
        if kind == b"IDAT":
            h.update(body)
    return h.hexdigest()


def _png_chunk(kind: bytes, body: bytes) -> bytes:
    return struct.pack(">I4s", len(body), kind) + body + struct.pack(
        ">I", zlib.crc32(kind + body))


def _stamp_text(key: str, idat_digest: str) -> bytes:
    return _CHUNK + b"\0" + f"{key} {idat_digest}".encode()


def encode_png(rgba, dpi: float, key: str | None = None, level: int = 3) -> bytes:
    """The PNG file (bytes) of the image ``rgba`` (an ``(height, width, 4)`` uint8 array,
    rows top down, as matplotlib's Agg canvas holds a drawn figure), stamped with ``key``
    (see :func:`stamp`) when one is given.  Lossless: the pixels decode as given; an
    opaque image (every alpha 255, as a report figure on its white background) is written
    as RGB.  Each row is stored unfiltered (PNG filter type 0) and the data compressed by
    zlib at ``level``: for plots (large flat areas, thin lines) that is smaller than
    Pillow's adaptive per-row filters at the same level and 2.3x as fast to write
    (thesis-rig report figures, 2026-12-17: 9.4 ms and 68 kB a figure, against 21.7 ms and
    78 kB through ``savefig``); the resolution ``dpi`` goes in a ``pHYs`` chunk."""
    import numpy as np

    img = np.asarray(rgba)
    if img.ndim != 3 or img.shape[2] != 4 or img.dtype != np.uint8:
        raise ValueError(f"an RGBA image of uint8 is needed, not {img.dtype} {img.shape}")
    h, w = img.shape[:2]
    opaque = bool((img[..., 3] == 255).all())
    channels = 3 if opaque else 4
    raw = np.zeros((h, w * channels + 1), np.uint8)     # column 0: filter type 0 (none)
    raw[:, 1:] = (img[..., :3] if opaque else img).reshape(h, w * channels)
    idat = zlib.compress(raw.tobytes(), level)
    ppm = round(dpi / 0.0254)
    out = [_PNG, _png_chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2 if opaque else 6, 0, 0, 0)),
           _png_chunk(b"pHYs", struct.pack(">IIB", ppm, ppm, 1)), _png_chunk(b"IDAT", idat)]
    if key is not None:
        out.append(_png_chunk(b"tEXt", _stamp_text(key, hashlib.sha256(idat).hexdigest())))
    out.append(_png_chunk(b"IEND", b""))
    return b"".join(out)


def stamp(path: Path, key: str) -> None:
    """Add to the PNG ``path`` (just written, not yet in place) its key and the digest of
    its image data, as a ``tEXt`` chunk before ``IEND``."""
    data = Path(path).read_bytes()
    chunks = list(_chunks(data))
    chunk = _png_chunk(b"tEXt", _stamp_text(key, _image_digest(chunks)))
    end = len(data) - 12                            # the IEND chunk: 12 bytes, last
    if data[end:end + 8] != b"\0\0\0\0IEND":
        raise ValueError(f"{path}: the PNG does not end with its IEND chunk")
    Path(path).write_bytes(data[:end] + chunk + data[end:])


def reusable(path: Path, key: str) -> bool:
    """True when the PNG ``path`` was stamped with ``key`` and still holds the image data
    it was stamped with."""
    try:
        chunks = list(_chunks(Path(path).read_bytes()))
    except (OSError, ValueError):
        return False
    stamps = [body[len(_CHUNK) + 1:].decode("ascii", "replace") for kind, body in chunks
              if kind == b"tEXt" and body.startswith(_CHUNK + b"\0")]
    return len(stamps) == 1 and stamps[0] == f"{key} {_image_digest(chunks)}"
