//! The live view (issue #14): the log's channels served over the Foxglove WebSocket protocol
//! (`foxglove.websocket.v1`) while `acsm rig` or `acsm follow` runs, so Foxglove draws the
//! run as it happens, with the same channels, schemas and layout as a log file.
//!
//! The server is the official `foxglove` crate's, with its `websocket` feature alone (no
//! TLS, no derive: our messages are the typed JSON of [`crate::log::messages`], written once
//! for both outputs). A view advertises the channels it publishes ([`RIG`], [`CONTROLLER`])
//! as it starts, so a client is subscribed before the run's first message. Messages written
//! once — the crack, the scene's entities, the last event — would be lost on a client that
//! joins after they went out: the server keeps the latest of each channel (and of each
//! scene entity) and sends them to a client as it subscribes.

use foxglove::websocket::{ChannelView, Client, ServerListener};
use foxglove::{
    ChannelBuilder, Context, RawChannel, Schema, WebSocketServer, WebSocketServerHandle,
};
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

/// What `acsm rig` publishes: the ground truth, the tool, the scan and the moves it took.
pub const RIG: &[&str] = &[
    "/crack",
    "/scene",
    "/tool/pose",
    "/tool/trail",
    "/tool/true_offset",
    "/lss/profile",
    "/lss/points",
    "/lss/offset",
    "/command",
    "/events",
    "/log",
];

/// What `acsm follow` publishes: its readings and the robot's pose, its moves, states,
/// paths and signals, and its log.
pub const CONTROLLER: &[&str] = &[
    "/lss/offset",
    "/tool/pose",
    "/tool/trail",
    "/command",
    "/rps/state",
    "/icu",
    "/scene",
    "/events",
    "/log",
];

#[derive(Debug, thiserror::Error)]
pub enum LiveError {
    #[error("live view address {0:?}: expected host:port, e.g. 127.0.0.1:8765")]
    Address(String),
    #[error("live view on {addr}: {why}")]
    Server { addr: String, why: String },
}

/// Per topic, per key (a scene entity, or "" for the channel), its channel and last message.
type Latest = BTreeMap<String, BTreeMap<String, (Arc<RawChannel>, Vec<u8>)>>;

/// The latest message of each channel (and of each keyed entity on it), for late joiners.
#[derive(Default)]
struct Latch {
    latest: Mutex<Latest>,
}

impl ServerListener for Latch {
    fn on_subscribe(&self, client: Client, channel: ChannelView) {
        let Ok(latest) = self.latest.lock() else {
            return;
        };
        if let Some(entries) = latest.get(channel.topic()) {
            for (ch, bytes) in entries.values() {
                ch.log_to_sink(bytes, client.sink_id());
            }
        }
    }
}

pub struct LiveOutput {
    // The channels' context: kept for as long as they are.
    _ctx: Arc<Context>,
    server: Option<WebSocketServerHandle>,
    channels: BTreeMap<&'static str, Arc<RawChannel>>,
    latch: Arc<Latch>,
    port: u16,
}

impl LiveOutput {
    /// Starts the server on `addr` (`host:port`, port 0 for any free one), advertising
    /// `topics` (of [`crate::log::channels`]).
    pub fn serve(addr: &str, topics: &[&str]) -> Result<Self, LiveError> {
        let (host, port) = addr
            .rsplit_once(':')
            .and_then(|(h, p)| Some((h.trim_matches(['[', ']']), p.parse::<u16>().ok()?)))
            .ok_or_else(|| LiveError::Address(addr.into()))?;
        let ctx = Context::new();
        let latch = Arc::new(Latch::default());
        let server = WebSocketServer::new()
            .name("acsm")
            .bind(host, port)
            .context(&ctx)
            .listener(latch.clone())
            .start_blocking()
            .map_err(|e| LiveError::Server {
                addr: addr.into(),
                why: e.to_string(),
            })?;
        let port = server.port();
        let mut channels = BTreeMap::new();
        for (topic, name, schema) in crate::log::channels() {
            if !topics.contains(&topic) {
                continue;
            }
            let ch = ChannelBuilder::new(topic)
                .message_encoding("json")
                .schema(Schema::new(name, "jsonschema", schema))
                .context(&ctx)
                .build_raw()
                .map_err(|e| LiveError::Server {
                    addr: addr.into(),
                    why: format!("channel {topic}: {e}"),
                })?;
            channels.insert(topic, ch);
        }
        Ok(Self {
            _ctx: ctx,
            server: Some(server),
            channels,
            latch,
            port,
        })
    }

    pub fn port(&self) -> u16 {
        self.port
    }

    /// Publishes one message on `topic` (one of the view's), and keeps it as the latest
    /// under `key`.
    pub(crate) fn publish(&mut self, topic: &'static str, key: &str, data: &[u8]) {
        let Some(ch) = self.channels.get(topic).cloned() else {
            return;
        };
        ch.log(data);
        if let Ok(mut latest) = self.latch.latest.lock() {
            latest
                .entry(topic.to_string())
                .or_default()
                .insert(key.to_string(), (ch, data.to_vec()));
        }
    }

    /// Closes the server (clients see the connection end).
    pub fn stop(mut self) {
        if let Some(s) = self.server.take() {
            drop(s.stop());
        }
    }
}
