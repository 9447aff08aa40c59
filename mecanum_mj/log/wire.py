"""Protobuf wire encoding of the per-step Foxglove messages, written by hand (the hot path).

Field numbers are those of foxglove.FrameTransform (timestamp 1, parent 2, child 3,
translation 4, rotation 5), foxglove.PoseInFrame (timestamp 1, frame_id 2, pose 3),
foxglove.Pose (position 1, orientation 2), Vector3 (x 1, y 2, z 3), Quaternion (x 1, y 2,
z 3, w 4), google.protobuf.Timestamp (seconds 1, nanos 2) and
foxglove.TriangleListPrimitive (points 2, indices 5). Every double is written, zeros
included, which any protobuf parser accepts; the tests parse the bytes with the official
classes.
"""

from __future__ import annotations

import struct

import numpy as np
import trimesh
from foxglove_schemas_protobuf.TriangleListPrimitive_pb2 import TriangleListPrimitive

from analytic.core.errors import ParameterError

POSE_FIELD = struct.Struct("<BBBBBdBdBdBBBdBdBdBd")
"""Tag, length 67, then a Pose: position (tag, 27, 3 x (tag, double)) and orientation
(tag, 36, 4 x (tag, double)); 69 bytes."""
TRANSFORM_TAIL = struct.Struct("<BBBdBdBdBBBdBdBdBd")
"""translation (tag 0x22, 27, x, y, z) and rotation (tag 0x2A, 36, x, y, z, w); 67 bytes."""

_SMALL_VARINTS = tuple(bytes((n,)) for n in range(0x80))

_POINT_DTYPE = np.dtype({"names": ["tag", "len", "tx", "x", "ty", "y", "tz", "z"],
                         "formats": ["u1", "u1", "u1", "<f8", "u1", "<f8", "u1", "<f8"],
                         "offsets": [0, 1, 2, 3, 11, 12, 20, 21], "itemsize": 29})
"""One ``points`` entry of a foxglove.TriangleListPrimitive on the wire (29 bytes)."""


def varint(n: int) -> bytes:
    """Base-128 varint of ``n`` (two's complement on 64 bits if negative)."""
    if 0 <= n < 0x80:
        return _SMALL_VARINTS[n]
    if n < 0:
        n += 1 << 64
    out = bytearray()
    while n > 0x7F:
        out.append((n & 0x7F) | 0x80)
        n >>= 7
    out.append(n)
    return bytes(out)


def string_field(number: int, text: str) -> bytes:
    """Field ``number`` holding ``text`` (UTF-8), length-delimited."""
    data = text.encode()
    return varint(number << 3 | 2) + varint(len(data)) + data


def frame_names(parent: str, child: str) -> bytes:
    """Fields 2 and 3 (parent and child frame) of a foxglove.FrameTransform."""
    return string_field(2, parent) + string_field(3, child)


def timestamp_field(ns: int) -> bytes:
    """Field 1 (a google.protobuf.Timestamp) of a FrameTransform or PoseInFrame."""
    seconds, nanos = divmod(ns, 1_000_000_000)
    body = (b"\x08" + varint(seconds) if seconds else b"") + \
        (b"\x10" + varint(nanos) if nanos else b"")
    return b"\x0a" + varint(len(body)) + body


def frame_transform(stamp: bytes, names: bytes, x: float, y: float, z: float,
                    qx: float, qy: float, qz: float, qw: float) -> bytes:
    """One ``transforms`` entry (field 1) of a foxglove.FrameTransforms.

    Args:
      stamp: :func:`timestamp_field` of the step.
      names: :func:`frame_names` of the transform.
      x, y, z: Translation of the child in the parent [m].
      qx, qy, qz, qw: Rotation of the child in the parent (unit quaternion).
    """
    body = stamp + names + TRANSFORM_TAIL.pack(0x22, 27, 0x09, x, 0x11, y, 0x19, z,
                                               0x2A, 36, 0x09, qx, 0x11, qy, 0x19, qz,
                                               0x21, qw)
    return b"\x0a" + varint(len(body)) + body


def pose_field(px: float, py: float, pz: float, qx: float, qy: float, qz: float,
               qw: float) -> bytes:
    """Field 3 (a foxglove.Pose: position [m], orientation) of a foxglove.PoseInFrame."""
    return POSE_FIELD.pack(0x1A, 67, 0x0A, 27, 0x09, px, 0x11, py, 0x19, pz,
                           0x12, 36, 0x09, qx, 0x11, qy, 0x19, qz, 0x21, qw)


def triangles(mesh: trimesh.Trimesh) -> TriangleListPrimitive:
    """An indexed triangle list of ``mesh`` in its own frame (identity pose).

    Raises:
      ParameterError: no vertices (N, 3) or faces, non-finite vertices, bad face indices.
    """
    vertices = np.asarray(mesh.vertices, dtype=float)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    if vertices.ndim != 2 or vertices.shape[1] != 3 or faces.size == 0:
        raise ParameterError("meshes", mesh, "each mesh needs vertices (N, 3) and faces (F, 3)")
    if not np.all(np.isfinite(vertices)):
        raise ParameterError("meshes", "non-finite vertex", "mesh vertices must be finite")
    if faces.min() < 0 or faces.max() >= len(vertices) or faces.max() >= 1 << 32:
        raise ParameterError("meshes", "face index", "faces must index the vertices")
    # Encoded in bulk: each point is field 2 (tag 0x12, length 27) holding a foxglove.Point3
    # (x 1, y 2, z 3, doubles); the indices are field 5, packed little-endian fixed32.
    points = np.empty(len(vertices), dtype=_POINT_DTYPE)
    points["tag"], points["len"] = 0x12, 27
    points["tx"], points["ty"], points["tz"] = 0x09, 0x11, 0x19
    points["x"], points["y"], points["z"] = vertices.T
    index_bytes = faces.astype("<u4").tobytes()
    prim = TriangleListPrimitive()
    prim.ParseFromString(points.tobytes() + b"\x2a" + varint(len(index_bytes)) + index_bytes)
    prim.pose.orientation.w = 1.0
    return prim
