#!/usr/bin/env python3
"""Writes the small seed corpora of the fuzz targets (tests/fuzz/corpus/<target>/).

Run from anywhere: python3 tests/fuzz/make_seeds.py. The seeds are committed; this script
only documents how they were made. Valid files first, then a few near-misses so the fuzzer
starts next to every rejection branch.
"""
import json
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def out(target, name, data):
    d = os.path.join(HERE, "corpus", target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def st(header, data=b"", pad=True):
    h = json.dumps(header, separators=(",", ":")).encode()
    if pad:
        while (8 + len(h)) % 8:
            h += b" "
    return struct.pack("<Q", len(h)) + h + data


def safetensors():
    f32 = struct.pack("<4f", 1.0, -2.0, 0.5, 3.0)
    out("safetensors", "valid_one", st({"w": {"dtype": "F32", "shape": [2, 2], "data_offsets": [0, 16]}}, f32))
    out("safetensors", "valid_meta", st({"__metadata__": {"format": "spikenerf", "version": "1"},
                                         "a": {"dtype": "I16", "shape": [3], "data_offsets": [0, 6]},
                                         "b": {"dtype": "U8", "shape": [2], "data_offsets": [6, 8]}},
                                        struct.pack("<3h", 1, -1, 7) + b"\x01\x02"))
    out("safetensors", "valid_empty", st({}))
    out("safetensors", "valid_scalar_zero", st({"s": {"dtype": "F64", "shape": [], "data_offsets": [0, 8]},
                                                "z": {"dtype": "I64", "shape": [0, 5], "data_offsets": [8, 8]}},
                                               struct.pack("<d", 1.5)))
    out("safetensors", "overlap", st({"a": {"dtype": "U8", "shape": [2], "data_offsets": [0, 2]},
                                      "b": {"dtype": "U8", "shape": [2], "data_offsets": [1, 3]}}, b"abc"))
    out("safetensors", "dup_key", struct.pack("<Q", 16) + b'{"a":{},"a":{}} ')
    out("safetensors", "len_max", b"\xff" * 8 + b"{}")
    out("safetensors", "bad_shape", st({"w": {"dtype": "U32", "shape": [4294967296, 4294967296],
                                              "data_offsets": [0, 4]}}, b"\0\0\0\0"))


def copy_arch_configs():
    src = os.path.join(HERE, "..", "..", "arch", "configs")
    for f in sorted(os.listdir(src)):
        if f.endswith(".yaml"):
            out("arch", f, open(os.path.join(src, f), "rb").read())
    out("arch", "flow_style", "{name: x, kind: ann, tech_node: 45nm, clock: 1 GHz}")


def dataset():
    eye = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 4], [0, 0, 0, 1]]
    out("dataset", "valid", json.dumps({"camera_angle_x": 0.6911112070083618,
                                        "frames": [{"file_path": "./train/r_0", "rotation": 0.0,
                                                    "transform_matrix": eye}]}))
    out("dataset", "two_frames", json.dumps({"camera_angle_x": 0.5, "frames": [
        {"file_path": "./train/r_0", "transform_matrix": eye},
        {"file_path": "train/r_0.png", "transform_matrix": eye}]}))
    out("dataset", "python_nan", '{"camera_angle_x": NaN, "frames": [{"file_path": "./train/r_0", '
                                 '"transform_matrix": [[1,0,0,0],[0,1,0,Infinity],[0,0,1,-Infinity],[0,0,0,1]]}]}')
    out("dataset", "bad_rotation", json.dumps({"camera_angle_x": 0.5, "frames": [
        {"file_path": "./train/r_0", "transform_matrix": [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 4], [0, 0, 0, 1]]}]}))


# The program seeds are serialized isa::random_program()s; the fuzz target writes them:
#   SPIKENERF_WRITE_SEEDS=tests/fuzz/corpus/program build-fuzz/tests/fuzz/fuzz_program
if __name__ == "__main__":
    safetensors()
    copy_arch_configs()
    dataset()
