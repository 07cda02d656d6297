#!/usr/bin/python3
"""Writes the seed corpora under fuzz/corpus/<target>/ (committed; rerun only to change them).

Standard library only, plus `sqlite3` (deploy/install-deps.sh) for the recording seeds and
ImageMagick's `convert`, when present, for the JPEG seed. Every seed is small: libFuzzer mutates
from them, so they only need to reach each format's inner code paths.
"""
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
CORPUS = os.path.join(HERE, "corpus")


def put(target, name, data):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


# --- frame_perception: encoding, width, height (u16 LE), sonar byte, pixel bytes -------------
W = H = 32
SKY, STRAND, FRUIT, RACHIS = (230, 200, 150), (56, 148, 200), (63, 180, 133), (50, 110, 190)  # BGR


def bunch_image():
    """A 32x32 bgr8 frame: a bunch in the renderer's colours (docs/vision.md) on a pale sky."""
    px = [[SKY] * W for _ in range(H)]
    for y in range(3, 9):
        for x in range(15, 17):
            px[y][x] = RACHIS
    for y in range(9, 29):
        for x in range(10, 22):
            if (x + y) % 3 == 0:
                px[y][x] = FRUIT
            elif abs(x - 16) <= (y - 9) // 3:
                px[y][x] = STRAND
    return px


def frame(encoding, w, h, sonar, body):
    return struct.pack("<BHHB", encoding, w, h, sonar) + body


def png_bytes(px):
    raw = b"".join(b"\x00" + b"".join(bytes((r, g, b)) for (b, g, r) in row) for row in px)
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    ihdr = struct.pack(">IIBBBBB", len(px[0]), len(px), 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")


img = bunch_image()
bgr = b"".join(bytes(p) for row in img for p in row)
grey = bytes(int(0.114 * b + 0.587 * g + 0.299 * r) for row in img for (b, g, r) in row)
png = png_bytes(img)
put("frame_perception", "bgr8_bunch", frame(0, W, H, 100, bgr))
put("frame_perception", "mono8_bunch", frame(1, W, H, 100, grey))
put("frame_perception", "png_bunch", frame(2, W, H, 0, png))
put("frame_perception", "bgr8_wrong_size", frame(0, W, H, 0, bgr[:100]))
# The JPEG seed (jpeg_bunch) is this PNG re-encoded with OpenCV (cv::imencode ".jpg", quality 60);
# without an encoder here, an existing jpeg_bunch is kept.
with tempfile.TemporaryDirectory() as t:
    with open(os.path.join(t, "in.png"), "wb") as f:
        f.write(png)
    if shutil.which("convert") and subprocess.run(
            ["convert", os.path.join(t, "in.png"), "-quality", "60", os.path.join(t, "out.jpg")]).returncode == 0:
        with open(os.path.join(t, "out.jpg"), "rb") as f:
            put("frame_perception", "jpeg_bunch", frame(3, W, H, 50, f.read()))

# --- json_config: config file text ------------------------------------------------------------
put("json_config", "empty_object", "{}")
put("json_config", "every_key", json.dumps({"rate_hz": 20.5, "offset_m": -1.25, "count": 12, "seed": 7,
                                            "min_only": 4, "sway": True, "encoding": "png", "name": "x",
                                            "topics": ["CameraFrame", "SonarReading"]}, indent=1))
put("json_config", "bad_type", '{"count": "many", "sway": 1}')
put("json_config", "truncated", '{"rate_hz": 1')

# --- typical_trajectory: CSV text -----------------------------------------------------------
put("typical_trajectory", "small", "# demo\nt,x,y,z\n0,0,0,0\n0.1,0.01,0,0.02\n0.25,0.03,0.01,0.05\n0.4,0.05,0.01,0.1\n")
put("typical_trajectory", "spaces", " t , x , y , z \n0, 1e-3, 2, 3\n1,1,1,1\n2, 2,2,2\n")

# --- model_file: header JSON, NUL, weights file (fnv1a64 "auto": the harness fills it in) --------
def weights_file(values):
    return b"DTLWGT01" + struct.pack("<IIQ", 1, 0, len(values)) + struct.pack("<%df" % len(values), *values)


def model_header(kind, architecture, count, layout):
    return {
        "format": "datethin-learning-model", "format_version": 1, "task": "thinning", "whorl": 1, "epoch": 2,
        "kind": kind, "inputs": [{"name": "FL", "unit": "count"}, {"name": "LS", "unit": "cm"}],
        "outputs": [{"name": "L", "unit": "cm"}], "command": "make_seeds.py", "created_utc": "2026-12-14T00:00:00Z",
        "architecture": architecture,
        "normalisation": {"method": "min-max", "input_min": [1.0, 70.0], "input_max": [5.0, 90.0],
                          "output_min": [30.0], "output_max": [60.0]},
        "input_ranges": [{"name": "FL", "min": 1.0, "max": 5.0}, {"name": "LS", "min": 70.0, "max": 90.0}],
        "training": {"data_file": "train.csv", "samples": 10, "validation_samples": 2, "seed": 1, "output_mean": [45.0],
                     "columns": [{"name": "FL", "mean": 3.0, "std": 1.0, "min": 1.0, "max": 5.0}], "details": {}},
        "metrics": {},
        "weights": {"file": "model.weights.bin", "dtype": "float32", "byte_order": "little", "count": count,
                    "fnv1a64": "auto", "layout": layout},
    }


mlp = model_header("mlp", {"hidden_layers": 1, "neurons": 2, "activation": "relu", "output_activation": "linear",
                           "layer_sizes": [2, 2, 1], "parameters": 9}, 9, "per layer")
put("model_file", "mlp", json.dumps(mlp, indent=1).encode() + b"\0" +
    weights_file([0.5, -0.25, 0.125, 1.0, 0.0, 0.1, 0.7, -0.3, 0.2]))
kernel = model_header("kernel", {"method": "kernel_ridge", "kernel": "gaussian", "bandwidth": 0.5, "ridge": 0.001,
                                 "centres": 2, "offset": [0.1]}, 6, "centres then coefficients")
put("model_file", "kernel", json.dumps(kernel, indent=1).encode() + b"\0" +
    weights_file([0.1, 0.2, 0.8, 0.9, 1.5, -0.5]))
nw = json.loads(json.dumps(kernel))
nw["architecture"]["method"] = "nadaraya_watson"
put("model_file", "nadaraya_watson_no_weights_file", json.dumps(nw).encode())

# --- json_sample: type index (topic_types() order), JSON text -------------------------------------
for i in range(13):
    put("json_sample", "empty_%02d" % i, bytes([i]) + b"{}")
put("json_sample", "camera_frame", b"\x00" + json.dumps({
    "header": {"source_time_ns": 5, "producer": "cam"}, "camera_id": "front", "width_px": 2, "height_px": 1,
    "encoding": "ENCODING_BGR8", "pixels": "AAECAwQF", "intrinsics": {"fx_px": 1.5}}).encode())
put("json_sample", "non_finite", b"\x01" + json.dumps({"range_m": "NaN", "fruitlet_load_estimate": "-Infinity"}).encode())
put("json_sample", "task_parameters", b"\x03" + json.dumps({
    "task_id": 7, "kind": "TASK_THINNING", "spikelet_angle_deg": 12.5, "first_fruitlet_distance_cm": 9.5,
    "quality_flags": 96, "bundling_point_px": {"u_px": 320.5, "v_px": 101.0},
    "box_corners_px": [{"u_px": 300, "v_px": 100}, {"u_px": 340, "v_px": 100}, {"u_px": 340, "v_px": 400},
                       {"u_px": 300, "v_px": "NaN"}]}).encode())
put("json_sample", "meta_parameters", b"\x05" + json.dumps({
    "task_id": 7, "remaining_length_cm": 30.5, "fixed_length_cm": 31.25, "model_id": "thinning_w1_e1.json"}).encode())

# --- recording_file: an SQLite recording (format_version 1) with two samples -----------------------
if shutil.which("sqlite3"):
    with tempfile.TemporaryDirectory() as t:
        db = os.path.join(t, "r.sqlite")
        sql = """PRAGMA page_size=512;
CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT);
CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT UNIQUE, type_name TEXT, qos TEXT);
CREATE TABLE samples(id INTEGER PRIMARY KEY, topic_id INTEGER, source_time_ns INTEGER, receive_time_ns INTEGER,
  writer TEXT, sequence_number INTEGER, data BLOB);
CREATE TABLE topic_stats(topic_id INTEGER PRIMARY KEY, received INTEGER, written INTEGER, dropped INTEGER,
  dds_lost INTEGER, dds_rejected INTEGER);
INSERT INTO meta VALUES('format_version','1'),('producer','make_seeds');
INSERT INTO topics VALUES(1,'SonarReading','datethin::SonarReading','sensor'),(2,'CameraFrame','datethin::CameraFrame','sensor');
INSERT INTO samples VALUES(1,1,10,20,'w',1,X'00010000');
INSERT INTO samples VALUES(2,2,11,21,'w',2,X'000100000000000000000000');
INSERT INTO topic_stats VALUES(1,2,2,0,0,0);
VACUUM;
"""
        subprocess.run(["sqlite3", db], input=sql.encode(), check=True)
        with open(db, "rb") as f:
            put("recording_file", "two_samples", f.read())
        # A recording that stores its contract (recorder record since TaskParameters carried FD),
        # one field short: the readers refuse it naming the field.
        db2 = os.path.join(t, "c.sqlite")
        contract = sql.replace("('producer','make_seeds');", "('producer','make_seeds'),"
                               "('contract.SonarReading','header.producer:string<64>,range_m:f64');")
        subprocess.run(["sqlite3", db2], input=contract.encode(), check=True)
        with open(db2, "rb") as f:
            put("recording_file", "stored_contract", f.read())
put("recording_file", "not_a_database", b"SQLite format 3\0" + b"\0" * 84)
print("seeds written under", CORPUS, file=sys.stderr)
