"""Safe files for learned state: JSON structure plus numpy arrays in a zip, never pickle.

Everything the robot learns (IHDR trees, learner states, whole brains) is a tree of
plain values: ``dict`` (string keys), ``list``/``tuple``, ``str``, ``int``, ``float``,
``bool``, ``None`` and ``numpy.ndarray`` of a numeric or boolean dtype. :func:`pack`
turns such a tree into a JSON-able structure in which every array is replaced by a
reference ``{"__ndarray__": "a0"}``, plus a dict of the arrays; :func:`unpack` reverses
it. :func:`save` / :func:`load` write and read one zip archive::

    manifest.json          {"format": "babbler", "kind": KIND, "version": N, "structure": ...}
    arrays/a0.npy ...      one ``.npy`` per array (``allow_pickle=False``)

:func:`load` treats the file as hostile, and bounds its work before it allocates:

- the archive: its size, its member names (no path traversal, nothing unexpected), no
  encryption and no compression but deflate, and the declared uncompressed sizes — in total,
  per member and, when :attr:`Limits.max_expansion` is set, relative to the file's size;
- the manifest: its declared and real size, and the number of values it can hold (counted on
  its bytes, before it is parsed), then the format, kind and version;
- the arrays: only members the manifest references are decompressed (any other member is
  refused unread); each ``.npy`` header is parsed first, and its dtype, its shape and the
  bytes they need must match the member's declared size exactly before the array is
  allocated; the bytes read must then match it too.

Any problem raises :class:`UnsafeFileError` with a message naming it; nothing is executed
and nothing outside the archive is read.
"""

from __future__ import annotations

import io
import json
import math
import re
import zipfile
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from babbler.errors import InvalidInput, UnsafeFile, WrongType

FORMAT = "babbler"
_ARRAY_KEY = "__ndarray__"
_MEMBER_RE = re.compile(r"^arrays/a\d{1,9}\.npy$")
_ALLOWED_DTYPES = frozenset("bool int8 int16 int32 int64 uint8 uint16 uint32 uint64 float32 float64".split())


class UnsafeFileError(UnsafeFile):
    """A file that is not a valid, safe Babbler file (corrupt, hostile, wrong kind or version)."""


@dataclass(frozen=True)
class Limits:
    """Upper bounds applied while reading a file.

    Attributes:
        max_file_bytes: size of the archive on disk.
        max_members: number of entries in the archive.
        max_total_bytes: sum of the uncompressed sizes of all entries.
        max_manifest_bytes: uncompressed size of ``manifest.json``.
        max_depth: nesting depth of the structure.
        max_member_bytes: uncompressed size of one array member.
        max_values: values (numbers, strings, lists, mappings) the manifest may hold, bounded
            before parsing by the count of its ``[``, ``{`` and ``,`` bytes.
        max_expansion: largest ratio of the declared uncompressed total to the file's size
            (None: no ratio limit).
    """

    max_file_bytes: int = 512 * 1024 * 1024
    max_members: int = 200_000
    max_total_bytes: int = 2 * 1024 * 1024 * 1024
    max_manifest_bytes: int = 64 * 1024 * 1024
    max_depth: int = 64
    max_member_bytes: int = 512 * 1024 * 1024
    max_values: int = 8_000_000
    max_expansion: float | None = None


DEFAULT_LIMITS = Limits()


def pack(tree: Any) -> tuple[Any, dict[str, np.ndarray]]:
    """Split a tree of plain values into a JSON-able structure and a dict of arrays.

    Raises:
        TypeError: for a value of any other type (an object, a dict with a non-string key,
            an array of ``object`` dtype).
        ValueError: for a non-finite float outside an array (JSON cannot carry it).
    """
    arrays: dict[str, np.ndarray] = {}

    def walk(value: Any) -> Any:
        if isinstance(value, np.ndarray):
            if value.dtype.name not in _ALLOWED_DTYPES:
                raise WrongType(f"cannot store an array of dtype {value.dtype}")
            name = f"a{len(arrays)}"
            arrays[name] = np.ascontiguousarray(value)
            return {_ARRAY_KEY: name}
        if isinstance(value, dict):
            out = {}
            for key, item in value.items():
                if not isinstance(key, str):
                    raise WrongType(f"dict keys must be str, got {type(key).__name__}")
                if key == _ARRAY_KEY:
                    raise WrongType(f"the key {_ARRAY_KEY!r} is reserved")
                out[key] = walk(item)
            return out
        if isinstance(value, (list, tuple)):
            return [walk(item) for item in value]
        if isinstance(value, (bool, np.bool_)):
            return bool(value)
        if isinstance(value, (int, np.integer)):
            return int(value)
        if isinstance(value, (float, np.floating)):
            if not math.isfinite(float(value)):
                raise InvalidInput("non-finite floats must be stored inside arrays")
            return float(value)
        if value is None or isinstance(value, str):
            return value
        raise WrongType(f"cannot store a value of type {type(value).__name__}")

    return walk(tree), arrays


def unpack(structure: Any, arrays: dict[str, np.ndarray], max_depth: int = DEFAULT_LIMITS.max_depth) -> Any:
    """Rebuild the tree that :func:`pack` split; raises :class:`UnsafeFileError` on a bad structure."""

    def walk(value: Any, depth: int) -> Any:
        if depth > max_depth:
            raise UnsafeFileError(f"structure nested deeper than {max_depth} levels")
        if isinstance(value, dict):
            if _ARRAY_KEY in value:
                name = value[_ARRAY_KEY]
                if len(value) != 1 or not isinstance(name, str) or name not in arrays:
                    raise UnsafeFileError(f"reference to a missing array: {name!r}")
                return arrays[name]
            return {str(key): walk(item, depth + 1) for key, item in value.items()}
        if isinstance(value, list):
            return [walk(item, depth + 1) for item in value]
        if value is None or isinstance(value, (str, int, float, bool)):
            return value
        raise UnsafeFileError(f"unexpected value of type {type(value).__name__} in the structure")

    return walk(structure, 0)


def dumps(tree: Any, kind: str, version: int) -> bytes:
    """The bytes of a Babbler file holding ``tree`` (see :func:`save`)."""
    structure, arrays = pack(tree)
    manifest = {"format": FORMAT, "kind": kind, "version": int(version), "structure": structure}
    buffer = io.BytesIO()
    # Fixed timestamps make the bytes depend on the content only.
    with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=1) as archive:
        info = zipfile.ZipInfo("manifest.json", date_time=(1980, 1, 1, 0, 0, 0))
        info.compress_type = zipfile.ZIP_DEFLATED
        archive.writestr(info, json.dumps(manifest, separators=(",", ":"), allow_nan=False))
        for name, array in arrays.items():
            member = io.BytesIO()
            np.save(member, array, allow_pickle=False)
            info = zipfile.ZipInfo(f"arrays/{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            archive.writestr(info, member.getvalue())
    return buffer.getvalue()


def save(path: str | Path, tree: Any, kind: str, version: int) -> None:
    """Write ``tree`` to ``path`` atomically (a temporary file renamed over the target)."""
    path = Path(path)
    data = dumps(tree, kind, version)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as handle:
        handle.write(data)
        handle.flush()
    tmp.replace(path)


def loads(
    data: bytes,
    kind: str,
    versions: Iterable[int],
    limits: Limits = DEFAULT_LIMITS,
) -> tuple[Any, int]:
    """Read the bytes of a Babbler file of the given ``kind``.

    Args:
        data: the whole file.
        kind: the expected kind (e.g. ``"ihdr"``, ``"brain"``).
        versions: the format versions the caller can read.
        limits: size bounds (see :class:`Limits`).

    Returns:
        ``(tree, version)``.

    Raises:
        UnsafeFileError: if anything about the file is wrong; the message says what.
    """
    if len(data) > limits.max_file_bytes:
        raise UnsafeFileError(f"file is {len(data)} bytes, over the limit of {limits.max_file_bytes}")
    try:
        archive = zipfile.ZipFile(io.BytesIO(data))
    except (zipfile.BadZipFile, OSError, ValueError, EOFError) as error:
        raise UnsafeFileError(f"not a Babbler file (not a zip archive: {error})") from None
    with archive:
        members = _check_members(archive.infolist(), len(data), limits)
        manifest = _read_manifest(archive, members.pop(_MANIFEST), limits)
        version = _check_manifest(manifest, kind, versions)
        wanted = _references(manifest["structure"], limits.max_depth)
        missing = sorted(wanted - set(members))
        if missing:
            raise UnsafeFileError(f"reference to a missing array: {missing[0][len('arrays/'):-len('.npy')]!r}")
        unreferenced = sorted(set(members) - wanted)
        if unreferenced:
            raise UnsafeFileError(f"entry {unreferenced[0]!r} is not referenced by the manifest")
        arrays: dict[str, np.ndarray] = {}
        budget = limits.max_total_bytes
        for name in sorted(wanted):
            info = members[name]
            arrays[name[len("arrays/"):-len(".npy")]] = _read_array(archive, info, min(budget, limits.max_member_bytes))
            budget -= info.file_size
        return unpack(manifest["structure"], arrays, limits.max_depth), version


_MANIFEST = "manifest.json"
_COMPRESSIONS = (zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED)


def _check_members(infos: list[zipfile.ZipInfo], file_bytes: int, limits: Limits) -> dict[str, zipfile.ZipInfo]:
    """The archive's entries by name, after the checks that need no decompression."""
    if len(infos) > limits.max_members:
        raise UnsafeFileError(f"archive has {len(infos)} entries, over the limit of {limits.max_members}")
    members = {info.filename: info for info in infos}
    if len(members) != len(infos):
        raise UnsafeFileError("archive has duplicate entry names")
    for name, info in members.items():
        if name != _MANIFEST and not _MEMBER_RE.match(name):
            raise UnsafeFileError(f"unexpected entry {name!r} in the archive")
        if info.flag_bits & 0x1:
            raise UnsafeFileError(f"entry {name!r} is encrypted: a Babbler file never is")
        if info.compress_type not in _COMPRESSIONS:
            raise UnsafeFileError(f"entry {name!r} uses compression method {info.compress_type}; "
                                  "a Babbler file is stored or deflated")
        cap = limits.max_manifest_bytes if name == _MANIFEST else limits.max_member_bytes
        if info.file_size > cap:
            raise UnsafeFileError(f"entry {name!r} is {info.file_size} bytes, over the limit of {cap}")
    if _MANIFEST not in members:
        raise UnsafeFileError("archive has no manifest.json")
    declared = sum(info.file_size for info in infos)
    if declared > limits.max_total_bytes:
        raise UnsafeFileError(f"archive expands to {declared} bytes, over the limit of {limits.max_total_bytes}")
    if limits.max_expansion is not None and declared > limits.max_expansion * max(file_bytes, 1024):
        raise UnsafeFileError(f"archive expands {declared / max(file_bytes, 1):.0f} times, over the limit of "
                              f"{limits.max_expansion:g} times its size")
    return members


def _read_member(archive: zipfile.ZipFile, info: zipfile.ZipInfo, cap: int) -> bytes:
    """A member's bytes: its declared size within ``cap``, and exactly that many bytes in it."""
    if info.file_size > cap:
        raise UnsafeFileError(f"entry {info.filename!r} is {info.file_size} bytes, over the limit of {cap}")
    try:
        with archive.open(info) as handle:
            body = handle.read(info.file_size + 1)
    except (zipfile.BadZipFile, OSError, ValueError, EOFError, NotImplementedError, RuntimeError) as error:
        raise UnsafeFileError(f"entry {info.filename!r} is corrupt: {error}") from None
    if len(body) != info.file_size:
        raise UnsafeFileError(f"entry {info.filename!r} does not match its declared size")
    return body


def _read_manifest(archive: zipfile.ZipFile, info: zipfile.ZipInfo, limits: Limits) -> Any:
    body = _read_member(archive, info, limits.max_manifest_bytes)
    values = body.count(b"[") + body.count(b"{") + body.count(b",")
    if values > limits.max_values:
        raise UnsafeFileError(f"manifest.json holds about {values} values, over the limit of {limits.max_values}")
    try:
        return json.loads(body)
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as error:
        raise UnsafeFileError(f"manifest.json is not valid JSON: {error}") from None


def _check_manifest(manifest: Any, kind: str, versions: Iterable[int]) -> int:
    """The manifest's version, once its format, kind and version are the expected ones."""
    if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
        raise UnsafeFileError("not a Babbler file (manifest format is not 'babbler')")
    if manifest.get("kind") != kind:
        raise UnsafeFileError(f"this is a {manifest.get('kind')!r} file, expected {kind!r}")
    version = manifest.get("version")
    allowed = sorted(set(versions))
    if not isinstance(version, int) or isinstance(version, bool) or version not in allowed:
        raise UnsafeFileError(f"unsupported {kind} file version {version!r} (this build reads {allowed})")
    if "structure" not in manifest:
        raise UnsafeFileError("manifest.json has no structure")
    return version


def _references(structure: Any, max_depth: int) -> set[str]:
    """The member names (``arrays/<name>.npy``) of the arrays the structure refers to."""
    found: set[str] = set()
    stack: list[tuple[Any, int]] = [(structure, 0)]
    while stack:
        value, depth = stack.pop()
        if depth > max_depth:
            raise UnsafeFileError(f"structure nested deeper than {max_depth} levels")
        if isinstance(value, dict):
            name = value.get(_ARRAY_KEY)
            if name is not None:
                if len(value) != 1 or not isinstance(name, str) or not _MEMBER_RE.match(f"arrays/{name}.npy"):
                    raise UnsafeFileError(f"reference to a missing array: {name!r}")
                found.add(f"arrays/{name}.npy")
            else:
                stack.extend((item, depth + 1) for item in value.values())
        elif isinstance(value, list):
            stack.extend((item, depth + 1) for item in value)
    return found


def _read_array(archive: zipfile.ZipFile, info: zipfile.ZipInfo, cap: int) -> np.ndarray:
    """One ``.npy`` member, allocated only once its header agrees with its declared size (within ``cap``)."""
    where = f"entry {info.filename!r}"
    if info.file_size > cap:
        raise UnsafeFileError(f"{where} is {info.file_size} bytes, over the limit of {cap}")
    try:
        with archive.open(info) as handle:
            shape, fortran, dtype = _npy_header(handle, where)
            size = math.prod(shape) * dtype.itemsize
            if handle.tell() + size != info.file_size:
                raise UnsafeFileError(f"{where}: an array of shape {shape} and dtype {dtype.name} does not fit its "
                                      f"declared size of {info.file_size} bytes")
            array = np.empty(shape, dtype=dtype, order="F" if fortran else "C")
            view = memoryview(array.reshape(-1, order="A")).cast("B") if size else memoryview(b"")
            got = handle.readinto(view) if size else 0
            if got != size or handle.read(1):
                raise UnsafeFileError(f"{where} does not match its declared size")
    except UnsafeFileError:
        raise
    except (zipfile.BadZipFile, OSError, ValueError, EOFError, NotImplementedError, RuntimeError) as error:
        raise UnsafeFileError(f"{where} is corrupt: {error}") from None
    return array


def _npy_header(handle: Any, where: str) -> tuple[tuple[int, ...], bool, np.dtype]:
    """(shape, Fortran order, dtype) of the ``.npy`` stream at ``handle``, which is left at the data."""
    try:
        major, _ = np.lib.format.read_magic(handle)
        read = np.lib.format.read_array_header_1_0 if major == 1 else np.lib.format.read_array_header_2_0
        if major not in (1, 2):
            raise InvalidInput(f"unsupported .npy version {major}")
        shape, fortran, dtype = read(handle)
    except (ValueError, OSError, EOFError, TypeError, SyntaxError) as error:
        raise UnsafeFileError(f"{where} is not a valid array: {error}") from None
    if dtype.name not in _ALLOWED_DTYPES or dtype.hasobject:
        raise UnsafeFileError(f"{where} has a forbidden dtype {dtype.str!r}")
    if not all(isinstance(n, int) and n >= 0 for n in shape) or len(shape) > 32:
        raise UnsafeFileError(f"{where} has a bad shape {shape!r}")
    return shape, bool(fortran), dtype


def load(
    path: str | Path,
    kind: str,
    versions: Iterable[int],
    limits: Limits = DEFAULT_LIMITS,
) -> tuple[Any, int]:
    """Read a Babbler file from disk; see :func:`loads`."""
    path = Path(path)
    try:
        size = path.stat().st_size
    except OSError as error:
        raise UnsafeFileError(f"cannot read {path}: {error.strerror}") from None
    if size > limits.max_file_bytes:
        raise UnsafeFileError(f"file is {size} bytes, over the limit of {limits.max_file_bytes}")
    return loads(path.read_bytes(), kind, versions, limits)
