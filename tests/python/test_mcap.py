"""The MCAP log of `acsm sim` opens with the official `mcap` package (SPEC §2.3), and the
summary JSON holds the fields of SPEC §2.2 with values consistent with the log."""
import json
import math
import pathlib
import subprocess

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


def test_bad_crack_file_names_the_line(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("x_mm,y_mm\n0,0\n10,zz\n")
    r = subprocess.run([str(BIN), "sim", "--crack", str(bad)], capture_output=True, text=True)
    assert r.returncode != 0
    assert "line 3" in r.stderr and "not a number" in r.stderr


def test_a_mode_1_log_holds_every_transition_and_icu_message(tmp_path):
    """SPEC §2.3 (ICU messages, mode/state): a Mode 1 run with a 3 in VOC error logs the
    supervisor's transitions on /rps/state, chained, and both directions of the ICU link on
    /icu, with the paths the RPS received."""
    log, summ = tmp_path / "m1.mcap", tmp_path / "s.json"
    subprocess.run([str(BIN), "sim", "--scenario", "voc-3in", "--mode", "1", "--mcap", str(log), "--summary-json", str(summ)], check=True)
    s = json.loads(summ.read_text())
    states, icu = [], []
    with open(log, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages(topics=["/rps/state", "/icu"]):
            d = json.loads(message.data)
            (states if channel.topic == "/rps/state" else icu).append(d)
    assert states[0]["from"] == "awaiting_path" and all(d["mode"] == 1 for d in states)
    for a, b in zip(states, states[1:]):
        assert a["to"] == b["from"], (a, b)
    assert {"searching", "centring", "awaiting_update", "following"} <= {d["to"] for d in states}
    paths = [d for d in icu if d["direction"] == "to_rps"]
    assert len(paths) == s["paths_received"] and all(len(p["path"]) == p["points"] > 1 for p in paths)
    sent = [d["kind"] for d in icu if d["direction"] == "to_icu"]
    assert sent.count("crack_pos") >= 1 and "beg_srch" in sent and len(sent) == s["icu_messages"]
