#!/usr/bin/env python3
"""Writes the fuzzers' seed corpora into tests/fuzz/seeds/<reader>/ (all but the bundle seed, which
fuzz_bundle writes itself: tests/fuzz/README.md): tiny .npy and .npz files
(npy), FLAME sequence JSON and a tracker-written speaker track (flame_json), projects (project),
WAV files (wav), synth configs (synth_config) and model configs (model_config).

Plain Python (no numpy): the .npy and WAV layouts are written by hand, as documented.
"""
import json
import os
import struct
import zipfile

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "seeds", "npy")


def npy(descr, shape, payload, fortran=False, major=1):
    shape_text = "(" + ", ".join(str(d) for d in shape) + ("," if len(shape) == 1 else "") + ")"
    header = "{'descr': '%s', 'fortran_order': %s, 'shape': %s, }" % (descr, fortran, shape_text)
    prefix = 10 if major == 1 else 12
    header += " " * ((64 - (prefix + len(header) + 1) % 64) % 64) + "\n"
    size = struct.pack("<H", len(header)) if major == 1 else struct.pack("<I", len(header))
    return b"\x93NUMPY" + bytes([major, 0]) + size + header.encode("latin1") + payload


def write(folder, name, data):
    path = os.path.join(HERE, "seeds", folder)
    os.makedirs(path, exist_ok=True)
    with open(os.path.join(path, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode("utf-8"))


def flame(frames, fps=30, provenance=None):
    rows = lambda cols, k: [[round(0.01 * ((t + c + k) % 7 - 3), 4) for c in range(cols)]
                            for t in range(frames)]
    return json.dumps({"format": "listener-studio/flame-sequence", "version": 1, "fps": fps, "frames": frames,
                       "provenance": provenance or {}, "expression": rows(50, 0),
                       "jaw_pose": rows(3, 1), "global_orient": rows(3, 2)}, indent=1)


def wav(rate, channels, bits, samples, fmt=1):
    block = channels * bits // 8
    if bits == 8:
        data = bytes((128 + (i * 37) % 100) & 255 for i in range(samples * channels))
    elif bits == 16:
        data = b"".join(struct.pack("<h", (i * 997) % 20000 - 10000)
                        for i in range(samples * channels))
    else:
        data = b"".join(struct.pack("<f", ((i * 13) % 200 - 100) / 100.0)
                        for i in range(samples * channels))
    fmt_chunk = struct.pack("<HHIIHH", fmt, channels, rate, rate * block, block, bits)
    body = b"WAVE" + b"fmt " + struct.pack("<I", 16) + fmt_chunk
    body += b"LIST" + struct.pack("<I", 4) + b"INFO"
    body += b"data" + struct.pack("<I", len(data)) + data
    return b"RIFF" + struct.pack("<I", len(body)) + body


def project(windows, face="proxy"):
    return json.dumps({
        "format": "listener-studio/project", "version": 1,
        "clip": {"audio": "clip.wav", "video": "", "speaker_motion": "speaker.json",
                 "ground_truth": ""},
        "model": {"path": "../models/studio.lsm", "id": "studio-listening-a9235bd4"},
        "face": face, "seed": "0000000000000007",
        "windows": [{"code": (k * 37) % 256, "p": 0.25, "pinned": k == 1,
                     "seed": "%016x" % (k + 1), "origin": ["sampled", "take", "manual"][k % 3]}
                    for k in range(windows)],
        "sampling": [{"begin": 0, "end": windows, "temperature": 0.7, "top_p": 0.9,
                      "guidance": 3.25}]}, indent=1)


def text_seeds():
    write("flame_json", "three_frames.json", flame(3))
    write("flame_json", "empty.json", flame(0, fps=25))
    write("flame_json", "speaker_track.json", flame(4, provenance={
        "generator": "listener-cli track", "command": "listener-cli track talk.mp4 -o t.json",
        "tracking": {"source": "talk.mp4", "face": "proxy", "coverage": 0.95,
                     "missing_ranges": [[1, 2]], "confidence": [1.0, 0.2, 0.3, 1.0],
                     "lip_curvature": [0.01, 0.0, 0.0, 0.02]}}))
    write("project", "three_windows.lsproj", project(3))
    write("project", "flame_face.lsproj", project(2, face="faces/head.npz"))
    write("wav", "pcm16_mono.wav", wav(16000, 1, 16, 64))
    write("wav", "pcm8_stereo.wav", wav(8000, 2, 8, 32))
    write("wav", "float_mono.wav", wav(44100, 1, 32, 32, fmt=3))
    write("synth_config", "empty.json", "{}")
    write("synth_config", "bare.json", json.dumps({
        "conversation_seconds": 12, "fps": 30, "window_stride": 16, "train_conversations": 2,
        "listener": {"p_nod": 0.8}}))
    write("synth_config", "corpus.json", json.dumps({
        "format": "ls-synth-config", "seed": 7, "config": {"conversation_seconds": 20}}))
    configs = os.path.join(HERE, "..", "..", "models", "configs")
    for name in sorted(os.listdir(configs)):
        with open(os.path.join(configs, name)) as f:
            write("model_config", name, f.read())
    write("model_config", "reference.json", json.dumps({"base": "reference"}))


def main():
    text_seeds()
    os.makedirs(OUT, exist_ok=True)
    seeds = {
        "f4.npy": npy("<f4", (2, 3), struct.pack("<6f", *range(6))),
        "f8_be.npy": npy(">f8", (3,), struct.pack(">3d", 1.5, -2.0, 3.25)),
        "i8_fortran.npy": npy("<i8", (2, 2), struct.pack("<4q", 1, 3, 2, 4), fortran=True),
        "u1_v2.npy": npy("|u1", (4,), bytes([1, 2, 3, 4]), major=2),
        "unicode.npy": npy("<U3", (2,), "ab\0cde".encode("utf-32-le")),
        "bool.npy": npy("|b1", (2,), bytes([0, 1])),
    }
    for name, data in seeds.items():
        with open(os.path.join(OUT, name), "wb") as f:
            f.write(data)
    with zipfile.ZipFile(os.path.join(OUT, "stats.npz"), "w", zipfile.ZIP_DEFLATED) as z:
        for member in ("body_mean_X", "body_std_X"):
            info = zipfile.ZipInfo(member + ".npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, seeds["f4.npy"])


if __name__ == "__main__":
    main()
