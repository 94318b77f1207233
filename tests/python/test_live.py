"""Issue #14, the live view: `acsm rig --foxglove` and `acsm follow --foxglove` serve the log's
channels over the Foxglove WebSocket protocol while a crack is followed over pseudo-terminal
pairs. A real client — the `websockets` package — connects to both before the run starts, subscribes to every channel as it is advertised, and checks
that every channel brings at least one message, that each message decodes as JSON and
validates against the JSON Schema its advertisement carries, and that the channels a view
needs are there (the tool and the scan from the rig; readings, moves, states and paths from
the controller).

The subprotocol: the Foxglove SDK's server (the `foxglove` crate, 0.20 and later) negotiates
`foxglove.sdk.v1`, the ws-protocol's v1 messages (inline JSON schemas, the same ops and binary
frames) under the SDK's name; it refuses a client that offers only the older name
`foxglove.websocket.v1`. The client here offers both, as current Foxglove does."""
import asyncio
import json
import os
import pathlib
import re
import select
import struct
import subprocess
import threading
import time

import jsonschema
import websockets

ROOT = pathlib.Path(__file__).resolve().parents[2]
BIN = ROOT / "target" / "release" / "acsm"


class Cable:
    """Two pty pairs with their masters joined: a null-modem cable between two slave paths."""

    def __init__(self):
        self.a_master, a_slave = os.openpty()
        self.b_master, b_slave = os.openpty()
        self.a, self.b = os.ttyname(a_slave), os.ttyname(b_slave)
        self._slaves = (a_slave, b_slave)
        for fd in (self.a_master, self.b_master, *self._slaves):
            os.set_inheritable(fd, False)
        # Raw mode on the slaves is the programs' business (serialport sets it); the
        # masters pass bytes both ways.
        self.stop = False
        self.thread = threading.Thread(target=self._relay, daemon=True)
        self.thread.start()

    def _relay(self):
        pair = {self.a_master: self.b_master, self.b_master: self.a_master}
        while not self.stop:
            ready, _, _ = select.select(list(pair), [], [], 0.05)
            for fd in ready:
                try:
                    data = os.read(fd, 4096)
                except OSError:
                    continue
                if data:
                    os.write(pair[fd], data)


def spawn(*args):
    return subprocess.Popen([str(BIN), *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def live_port(proc, lines):
    """Reads the process's standard error until it says where its live view is; keeps
    draining it afterwards (into `lines`) so that it never blocks on a full pipe."""
    deadline = time.time() + 20
    port = None
    while port is None and time.time() < deadline:
        line = proc.stderr.readline()
        if not line:
            break
        lines.append(line)
        m = re.search(r"live view on ws://[^:]+:(\d+)", line)
        if m:
            port = int(m.group(1))
    threading.Thread(target=lambda: lines.extend(proc.stderr), daemon=True).start()
    assert port, "".join(lines)
    return port


async def watch(port, seen, schemas, ready, until):
    """One Foxglove client: subscribe to every channel as advertised, decode every message."""
    uri = f"ws://127.0.0.1:{port}"
    async with websockets.connect(uri, subprotocols=["foxglove.websocket.v1", "foxglove.sdk.v1"],
                                  max_size=None) as ws:
        assert ws.subprotocol == "foxglove.sdk.v1"
        subs, validators = {}, {}
        ready.set()
        try:
            while not until.is_set():
                try:
                    msg = await asyncio.wait_for(ws.recv(), timeout=0.5)
                except asyncio.TimeoutError:
                    continue
                if isinstance(msg, str):
                    op = json.loads(msg)
                    if op["op"] == "advertise":
                        new = []
                        for ch in op["channels"]:
                            assert ch["encoding"] == "json" and ch["schemaEncoding"] == "jsonschema", ch
                            sid = len(subs) + 1
                            subs[sid] = ch["topic"]
                            schema = json.loads(ch["schema"])
                            schemas[ch["topic"]] = (ch["schemaName"], schema)
                            validators[ch["topic"]] = jsonschema.validators.validator_for(schema)(schema)
                            new.append({"id": sid, "channelId": ch["id"]})
                        await ws.send(json.dumps({"op": "subscribe", "subscriptions": new}))
                    continue
                # Binary: opcode 1 (message data), subscription id, receive timestamp, payload.
                opcode, sid, _ts = struct.unpack_from("<BIQ", msg)
                assert opcode == 1
                topic = subs[sid]
                payload = json.loads(msg[13:])
                validators[topic].validate(payload)
                seen.setdefault(topic, []).append(payload)
        except websockets.ConnectionClosed:
            pass


def test_rig_and_follow_serve_every_channel_live(tmp_path):
    lss, motion, icu = Cable(), Cable(), Cable()
    rig_err, follow_err = [], []
    rig = spawn("rig", "--lss-port", lss.a, "--motion-port", motion.a, "--scenario", "turn25",
                "--max-s", "40", "--foxglove", "127.0.0.1:0")
    follow = spawn("follow", "--lss-port", lss.b, "--motion-port", motion.b, "--icu-port", icu.a,
                   "--lss-timeout-ms", "300", "--foxglove", "127.0.0.1:0")
    icu_end = None
    try:
        ports = {"rig": live_port(rig, rig_err), "follow": live_port(follow, follow_err)}
        seen = {name: {} for name in ports}
        schemas = {name: {} for name in ports}

        async def main():
            nonlocal icu_end
            until = asyncio.Event()
            readies = {name: asyncio.Event() for name in ports}
            clients = [asyncio.create_task(watch(p, seen[n], schemas[n], readies[n], until))
                       for n, p in ports.items()]
            for r in readies.values():
                await asyncio.wait_for(r.wait(), 20)
            await asyncio.sleep(0.5)
            # Both views are watched: the ICU end sends the crack's path, and the run starts.
            icu_end = spawn("icu", "--port", icu.b, "--scenario", "turn25", "--plan", "exact")
            deadline = time.time() + 60
            while follow.poll() is None and time.time() < deadline:
                await asyncio.sleep(0.2)
            await asyncio.sleep(0.5)
            until.set()
            await asyncio.wait_for(asyncio.gather(*clients), 20)

        asyncio.run(main())
        assert follow.wait(10) == 0, "".join(follow_err)
        # The rig runs on (the relay keeps its lines open): the run is over, stop it.
        rig.terminate()
        rig.wait(10)
    finally:
        for p in (rig, follow, icu_end):
            if p is not None and p.poll() is None:
                p.kill()
        for c in (lss, motion, icu):
            c.stop = True
    for name in ports:
        advertised = set(schemas[name])
        empty = advertised - set(seen[name])
        assert not empty, f"{name}: channels advertised with no message: {empty}"
    rig_channels = {"/crack", "/scene", "/tool/pose", "/tool/trail", "/tool/true_offset",
                    "/lss/profile", "/lss/points", "/lss/offset", "/command", "/events", "/log"}
    assert rig_channels <= set(seen["rig"]), set(seen["rig"])
    follow_channels = {"/lss/offset", "/tool/pose", "/tool/trail", "/command", "/rps/state",
                       "/icu", "/scene", "/events", "/log"}
    assert follow_channels <= set(seen["follow"]), set(seen["follow"])
    # The drawables carry Foxglove's own schema names, so its panels draw them.
    for name, topic, schema in [("rig", "/tool/pose", "foxglove.PoseInFrame"),
                                ("rig", "/lss/points", "foxglove.PointCloud"),
                                ("rig", "/scene", "foxglove.SceneUpdate"),
                                ("follow", "/tool/trail", "foxglove.PosesInFrame"),
                                ("follow", "/log", "foxglove.Log")]:
        assert schemas[name][topic][0] == schema, (name, topic, schemas[name][topic][0])
    # What the messages say: the rig's crack is the scenario's; the controller's moves went
    # to the rig (their counts agree within the last in flight); the controller ended the
    # crack.
    assert seen["rig"]["/crack"][0]["length_mm"] > 500
    moves_rig, moves_ctl = len(seen["rig"]["/command"]), len(seen["follow"]["/command"])
    assert moves_ctl > 20 and abs(moves_rig - moves_ctl) <= 2, (moves_rig, moves_ctl)
    assert any(m["kind"] == "end_crack" for m in seen["follow"]["/icu"]), seen["follow"]["/icu"][-3:]
    assert any(s["to"] == "following" for s in seen["follow"]["/rps/state"])
    summary = {n: sorted((t, len(v)) for t, v in seen[n].items()) for n in seen}
    (tmp_path / "channels.json").write_text(json.dumps(summary, indent=1))
    print(json.dumps({n: {t: [schemas[n][t][0], c] for t, c in s} for n, s in summary.items()}, indent=1))
