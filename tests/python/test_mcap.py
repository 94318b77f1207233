"""The MCAP log of `acsm sim` opens with the official `mcap` package (SPEC §2.3), and the
summary JSON holds the fields of SPEC §2.2 with values consistent with the log."""
import json
import math
import pathlib
import subprocess
import pytest

from mcap.reader import make_reader

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = ROOT / "target" / "release" / "acsm"


def test_mcap_and_summary(tmp_path):
    log, summ = tmp_path / "run.mcap", tmp_path / "s.json"
    subprocess.run([str(BIN), "sim", "--scenario", "turn45", "--mcap", str(log), "--summary-json", str(summ), "--plot", str(tmp_path / "p.svg")], check=True)
    s = json.loads(summ.read_text())
    for k in ("completed", "rms_offset_mm", "max_offset_mm", "lost_events", "searches", "duration_s", "mean_speed_mm_s", "crack_length_mm", "cycles"):
        assert k in s, k
    topics = {}
    offsets = []
    with open(log, "rb") as f:
        reader = make_reader(f)
        for schema, channel, message in reader.iter_messages():
            assert schema.encoding == "jsonschema" and channel.message_encoding == "json"
            topics[channel.topic] = topics.get(channel.topic, 0) + 1
            if channel.topic == "/tool/true_offset":
                offsets.append(json.loads(message.data)["true_offset_mm"])
    for t in ("/crack", "/tool/pose", "/tool/true_offset", "/lss/profile", "/lss/offset", "/command"):
        assert topics.get(t, 0) > 0, (t, topics)
    assert topics["/lss/profile"] == s["profiles"]
    # The logged true offsets (every 10 ms) never exceed the summary's max (every 1 ms).
    assert max(offsets) <= s["max_offset_mm"] + 1e-9
    rms = math.sqrt(sum(o * o for o in offsets) / len(offsets))
    assert abs(rms - s["rms_offset_mm"]) < 0.5 * s["rms_offset_mm"] + 0.05
    assert (tmp_path / "p.svg").read_text().startswith("<svg")


def test_every_message_validates_against_its_channel_s_schema(tmp_path):
    """Issue #14: /lss/offset failed its own schema whenever raw_mm was null (5 of 99 in the
    default run, 41 of 284 in voc-2in Mode 1, 34 of 34 in false-crack), and the schemas gave
    only top-level types. Every message of every channel of these runs validates against a
    schema that names every field (no others allowed)."""
    import jsonschema
    runs = [("wandering", "2"), ("voc-2in", "1"), ("false-crack", "2"), ("rough-voc", "3")]
    seen_null_raw = 0
    for scenario, mode in runs:
        log = tmp_path / f"{scenario}-{mode}.mcap"
        subprocess.run([str(BIN), "sim", "--allow-incomplete", "--scenario", scenario, "--mode", mode, "--mcap", str(log)], check=True, capture_output=True)
        validators = {}
        counts = {}
        with open(log, "rb") as f:
            for schema, channel, message in make_reader(f).iter_messages():
                v = validators.get(schema.id)
                if v is None:
                    s = json.loads(schema.data)
                    assert s.get("additionalProperties") is False and s.get("required"), (schema.name, s)
                    cls = jsonschema.validators.validator_for(s)
                    cls.check_schema(s)
                    v = validators[schema.id] = cls(s)
                d = json.loads(message.data)
                errors = list(v.iter_errors(d))
                assert not errors, (scenario, channel.topic, errors[0].message)
                counts[channel.topic] = counts.get(channel.topic, 0) + 1
                if channel.topic == "/lss/offset" and d["raw_mm"] is None:
                    seen_null_raw += 1
        assert len(counts) >= 7, counts
    assert seen_null_raw > 30, seen_null_raw


def test_the_log_says_how_to_make_the_run_again(tmp_path):
    """Issue #14: the run's seed, scenario, mode and full config as MCAP metadata; the config
    given back to `acsm sim --config` makes the same run."""
    import tomllib
    log = tmp_path / "run.mcap"
    subprocess.run([str(BIN), "sim", "--allow-incomplete", "--scenario", "rough-voc", "--seed", "7", "--mode", "3", "--mcap", str(log), "--summary-json", str(tmp_path / "a.json")], check=True, capture_output=True)
    with open(log, "rb") as f:
        meta = {m.name: m.metadata for m in make_reader(f).iter_metadata()}
    run = meta["acsm.run"]
    assert (run["crack"], run["seed"], run["mode"], run["preset"]) == ("rough-voc", "7", "3", "default")
    cfg = tomllib.loads(run["config_toml"])
    assert cfg["supervisor"]["mode"] == 3
    (tmp_path / "again.toml").write_text(run["config_toml"])
    subprocess.run([str(BIN), "sim", "--allow-incomplete", "--scenario", run["crack"], "--seed", run["seed"], "--config", str(tmp_path / "again.toml"), "--summary-json", str(tmp_path / "b.json")], check=True, capture_output=True)
    a, b = (json.loads((tmp_path / n).read_text()) for n in ("a.json", "b.json"))
    assert a["rms_offset_mm"] == b["rms_offset_mm"] and a["mode"] == b["mode"] == 3


def test_bad_crack_file_names_the_line(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("x_mm,y_mm\n0,0\n10,zz\n")
    r = subprocess.run([str(BIN), "sim", "--crack", str(bad)], capture_output=True, text=True)
    assert r.returncode != 0
    assert "line 3" in r.stderr and "not a number" in r.stderr


@pytest.mark.parametrize("follow_on", [True, False])
def test_a_mode_1_log_holds_every_transition_and_icu_message(tmp_path, follow_on):
    """SPEC §2.3 (ICU messages, mode/state): a Mode 1 run with a 3 in VOC error logs the
    supervisor's transitions on /rps/state, chained, and both directions of the ICU link on
    /icu, with the paths the RPS received — following on from its own corrections (the
    default, issue #12) and waiting for the ICU's as App. G does."""
    log, summ, cfg = tmp_path / "m1.mcap", tmp_path / "s.json", tmp_path / "c.toml"
    cfg.write_text(f"[supervisor]\nfollow_on_correction = {str(follow_on).lower()}\n")
    subprocess.run([str(BIN), "sim", "--allow-incomplete", "--scenario", "voc-3in", "--mode", "1", "--config", str(cfg),
                    "--mcap", str(log), "--summary-json", str(summ)], check=True)
    s = json.loads(summ.read_text())
    states, icu = [], []
    with open(log, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages(topics=["/rps/state", "/icu"]):
            d = json.loads(message.data)
            (states if channel.topic == "/rps/state" else icu).append(d)
    assert states[0]["from"] == "awaiting_path" and all(d["mode"] == 1 for d in states)
    for a, b in zip(states, states[1:]):
        assert a["to"] == b["from"], (a, b)
    visited = {d["to"] for d in states}
    assert {"searching", "centring", "following"} <= visited
    # Waiting, each correction is awaited; following on, none is.
    assert ("awaiting_update" in visited) != follow_on, visited
    paths = [d for d in icu if d["direction"] == "to_rps"]
    assert len(paths) == s["paths_received"] and all(len(p["path"]) == p["points"] > 1 for p in paths)
    sent = [d["kind"] for d in icu if d["direction"] == "to_icu"]
    assert sent.count("crack_pos") >= 1 and "beg_srch" in sent and len(sent) == s["icu_messages"]


# Issue #11: logs that survive. A long run (a slow robot, a fine plant step, 400 profiles a
# second of 1024 points: 0.6–1.7 s and 47 MB here, about 12 MB with zstd chunks) stopped from
# outside.
SLOW = "[plant]\ndt_s = 0.00001\nspeed_mm_s = 100.0\n[scan]\nrate_hz = 400.0\npoints = 1024\n"


def _long_run(tmp_path, sig, at_bytes=2_000_000):
    import time
    cfg = tmp_path / "slow.toml"
    cfg.write_text(SLOW)
    log, summ = tmp_path / "long.mcap", tmp_path / "s.json"
    log.unlink(missing_ok=True)
    p = subprocess.Popen([str(BIN), "sim", "--scenario", "rough", "--config", str(cfg), "--mcap", str(log), "--summary-json", str(summ)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    # The signal when about a fifth of the log is written (not after a fixed time: on an
    # idle machine the whole run once took under 0.6 s, and ended before a timed signal).
    while p.poll() is None and not (log.exists() and log.stat().st_size >= at_bytes):
        time.sleep(0.002)
    assert p.poll() is None, "the run ended before the signal"
    p.send_signal(sig)
    p.communicate(timeout=60)
    return p.returncode, log, summ


def _count(reader):
    return sum(1 for _ in reader.iter_messages())


def test_sigterm_and_sigint_finish_the_log(tmp_path):
    import signal
    for sig in (signal.SIGTERM, signal.SIGINT):
        rc, log, summ = _long_run(tmp_path, sig)
        assert rc == 130, rc
        with open(log, "rb") as f:
            reader = make_reader(f)
            n = _count(reader)
            assert reader.get_summary() is not None
        assert n > 1000, n
        s = json.loads(summ.read_text())
        assert s["end_code"] == "interrupted" and s["completed"] is False


def test_after_sigkill_the_whole_chunks_are_read_and_recovered(tmp_path):
    import signal
    import warnings
    from mcap.reader import NonSeekingReader
    rc, log, _ = _long_run(tmp_path, signal.SIGKILL)
    assert rc == -signal.SIGKILL
    with open(log, "rb") as f:
        streamed = 0
        try:
            for _ in NonSeekingReader(f).iter_messages(log_time_order=False):
                streamed += 1
        except Exception:
            pass  # the last record is cut short
    assert streamed > 1000, streamed
    # The Python API reads what is whole, and says the file was cut short.
    import acsm
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        cols = acsm.read_mcap(str(log))
    assert any("cut short" in str(x.message) for x in w), [str(x.message) for x in w]
    got = sum(len(next(iter(c.values()))) for c in cols.values())
    assert got >= streamed - 1, (got, streamed)
    # `acsm log recover` rewrites them as a file every reader opens, the seeking one too.
    out = tmp_path / "recovered.mcap"
    r = subprocess.run([str(BIN), "log", "recover", str(log), str(out)], check=True, capture_output=True, text=True)
    assert "messages written" in r.stdout and "stops there" in r.stdout, r.stdout
    with open(out, "rb") as f:
        n = _count(make_reader(f))
    assert n == got, (n, got)


def test_the_scene_channel_draws_the_crack_the_vss_tiles_and_each_icu_path(tmp_path):
    """Issue #13/#14: Foxglove's 3D panel draws foxglove.SceneUpdate line primitives (metres):
    the crack once, the VSS's tiles as stroke pairs where the ICU planned from them, and the
    ICU's path each time one arrives — here from tiles found in the camera's image."""
    cfg = tmp_path / "image.toml"
    cfg.write_text('[vss]\nsource = "image"\ndetector = "bar"\n')
    log = tmp_path / "scene.mcap"
    subprocess.run([str(BIN), "sim", "--allow-incomplete", "--scenario", "rough", "--seed", "4", "--mode", "3",
                    "--config", str(cfg), "--mcap", str(log)], check=True, capture_output=True)
    ids = {}
    with open(log, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(topics=["/scene"]):
            assert schema.name == "foxglove.SceneUpdate"
            for e in json.loads(message.data)["entities"]:
                (line,) = e["lines"]
                ids.setdefault(e["id"], []).append(line)
    assert {"crack", "vss_tiles", "icu_path"} <= set(ids), ids.keys()
    crack = ids["crack"][0]
    assert crack["type"] == 0 and len(crack["points"]) > 10
    tiles = ids["vss_tiles"][0]
    assert tiles["type"] == 2 and len(tiles["points"]) % 2 == 0 and len(tiles["points"]) >= 20
    # Metres: the crack spans about a metre of x; every tile stroke is 0.8 tile long.
    xs = [p["x"] for p in crack["points"]]
    assert 0.5 < max(xs) - min(xs) < 3.0
    p = tiles["points"]
    for a, b in zip(p[::2], p[1::2]):
        assert abs(((a["x"] - b["x"]) ** 2 + (a["y"] - b["y"]) ** 2) ** 0.5 - 0.8 * 0.0508) < 1e-6


def test_logs_are_zstd_compressed_with_heights_at_the_sensor_s_resolution_and_a_foxglove_log(tmp_path):
    """Issue #14: 85 % of a log was /lss/profile as long decimals. Chunks are zstd by default
    (--mcap-uncompressed for none), heights are rounded to 1 µm (or scan.quantum_mm), and
    /events is also a foxglove.Log channel that Foxglove's Log panel lists."""
    import json
    from mcap.reader import make_reader
    z, u = tmp_path / "z.mcap", tmp_path / "u.mcap"
    args = ["sim", "--allow-incomplete", "--scenario", "false-crack"]
    subprocess.run([str(BIN), *args, "--mcap", str(z)], check=True, capture_output=True)
    subprocess.run([str(BIN), *args, "--mcap", str(u), "--mcap-uncompressed"], check=True, capture_output=True)
    with open(z, "rb") as f:
        summ = make_reader(f).get_summary()
    assert {c.compression for c in summ.chunk_indexes} == {"zstd"}
    with open(u, "rb") as f:
        assert {c.compression for c in make_reader(f).get_summary().chunk_indexes} == {""}
    assert z.stat().st_size * 2 < u.stat().st_size, (z.stat().st_size, u.stat().st_size)
    events, logs, heights = [], [], []
    with open(z, "rb") as f:
        for schema, ch, msg in make_reader(f).iter_messages(topics=["/events", "/log", "/lss/profile"]):
            d = json.loads(msg.data)
            if ch.topic == "/events":
                events.append((msg.log_time, d["text"]))
            elif ch.topic == "/log":
                assert schema.name == "foxglove.Log" and d["level"] in (2, 3)
                assert d["timestamp"]["sec"] * 10**9 + d["timestamp"]["nsec"] == msg.log_time
                logs.append((msg.log_time, d["message"]))
            else:
                heights += [h for h in d["heights_mm"] if h is not None]
    assert events and logs == events
    assert heights and all(abs(h * 1000 - round(h * 1000)) < 1e-6 for h in heights)
    # The sensor's own resolution where it has one.
    q = tmp_path / "q.toml"
    q.write_text("[scan]\nquantum_mm = 0.05\n")
    subprocess.run([str(BIN), *args, "--config", str(q), "--mcap", str(z)], check=True, capture_output=True)
    with open(z, "rb") as f:
        hs = [h for _, _, m in make_reader(f).iter_messages(topics=["/lss/profile"]) for h in json.loads(m.data)["heights_mm"] if h is not None]
    assert hs and all(abs(h / 0.05 - round(h / 0.05)) < 1e-6 for h in hs)


def test_the_profile_as_a_point_cloud_and_the_tool_trail_draw_in_foxglove_3d(tmp_path):
    """Issue #14: /lss/points (foxglove.PointCloud, x y z float32 little-endian, base64 in
    JSON) puts every fourth profile where it lies on the road — the scan line 50 mm ahead of
    the tool, across its heading, heights as z — and /tool/trail (foxglove.PosesInFrame)
    holds the tool's last two seconds."""
    import base64, json, math, struct
    from mcap.reader import make_reader
    log = tmp_path / "p.mcap"
    subprocess.run([str(BIN), "sim", "--scenario", "turn45", "--mcap", str(log)], check=True, capture_output=True)
    profiles, clouds, trails, poses = {}, [], [], []
    with open(log, "rb") as f:
        for schema, ch, msg in make_reader(f).iter_messages(topics=["/lss/profile", "/lss/points", "/tool/trail", "/tool/pose"]):
            d = json.loads(msg.data)
            if ch.topic == "/lss/profile":
                profiles[msg.log_time] = d
            elif ch.topic == "/lss/points":
                assert schema.name == "foxglove.PointCloud" and d["point_stride"] == 12
                assert [(x["name"], x["offset"], x["type"]) for x in d["fields"]] == [("x", 0, 7), ("y", 4, 7), ("z", 8, 7)]
                clouds.append((msg.log_time, d))
            elif ch.topic == "/tool/trail":
                assert schema.name == "foxglove.PosesInFrame"
                trails.append(d)
            else:
                poses.append(d)
    assert len(profiles) >= 4 * (len(clouds) - 1) and len(clouds) > 10
    for t, d in clouds:
        prof = profiles[t]
        raw = base64.b64decode(d["data"])
        pts = [struct.unpack_from("<3f", raw, 12 * i) for i in range(len(raw) // 12)]
        hs = [h for h in prof["heights_mm"] if h is not None]
        assert len(pts) == len(hs)
        assert all(abs(p[2] * 1000 - h) < 1e-3 for p, h in zip(pts, hs))
        # 75 mm long, its middle 50 mm from the tool.
        (x0, y0, _), (x1, y1, _) = pts[0], pts[-1]
        assert abs(math.hypot(x1 - x0, y1 - y0) * 1000 - 75.0) < 1.0
        mx, my = (x0 + x1) / 2 * 1000, (y0 + y1) / 2 * 1000
        assert abs(math.hypot(mx - prof["tool_x_mm"], my - prof["tool_y_mm"]) - 50.0) < 1.0
    assert trails and all(0 < len(t["poses"]) <= 50 for t in trails)
    last = trails[-1]["poses"][-1]["position"]
    assert any(abs(p["pose"]["position"]["x"] - last["x"]) < 1e-9 for p in poses)


def test_the_foxglove_layout_names_only_channels_and_fields_a_log_has(tmp_path):
    """docs/foxglove/acsm-layout.json (Foxglove: Layouts → Import from file) shows the 3D
    scene with the point cloud and trail, the offsets and the state over time, the log and
    the ICU's messages. Every topic and message path it names is in a log of `acsm sim`,
    with the schema the panel expects. (Its format is that of a layout Foxglove exports;
    Foxglove itself, a GUI, is not run here.)"""
    import json
    from mcap.reader import make_reader
    layout = json.loads((ROOT / "docs" / "foxglove" / "acsm-layout.json").read_text())
    log = tmp_path / "l.mcap"
    subprocess.run([str(BIN), "sim", "--scenario", "voc-3in", "--mode", "1", "--mcap", str(log)], check=True, capture_output=True)
    with open(log, "rb") as f:
        reader = make_reader(f)
        summ = reader.get_summary()
        schemas = {c.topic: summ.schemas[c.schema_id].name for c in summ.channels.values()}
        first = {}
        for _, ch, msg in reader.iter_messages():
            first.setdefault(ch.topic, json.loads(msg.data))
    cfg = layout["configById"]
    panels = set(cfg)
    def leaves(node):
        return [node] if isinstance(node, str) else leaves(node["first"]) + leaves(node["second"])
    assert set(leaves(layout["layout"])) == panels
    expected = {"/scene": "foxglove.SceneUpdate", "/tool/pose": "foxglove.PoseInFrame",
                "/tool/trail": "foxglove.PosesInFrame", "/lss/points": "foxglove.PointCloud"}
    for topic in cfg["3D!acsm"]["topics"]:
        assert schemas[topic] == expected[topic], topic
    for key in ("Plot!offsets", "Plot!state"):
        for p in cfg[key]["paths"]:
            topic, field = p["value"].rsplit(".", 1)
            assert field in first[topic], p["value"]
    assert schemas[cfg["Log!events"]["topicToRender"]] == "foxglove.Log"
    assert cfg["RawMessages!icu"]["topicPath"] in schemas
