//! One pilot's connection to one body: the study's handshake, framing of
//! the orders as they arrive, carrying each order out at the pace of the
//! clock and answering in the pilot's frame; and the listener that accepts
//! (and replaces) connections. It may not touch the radio relay.

use super::protocol::{self, BadOrder, Frame, Framer, WireOrder};
use super::{Core, Framing};
use crate::body::{Ack, Leg, Order};
use crate::geom::Heading;
use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

impl Core {
    /// Carries out one body order at the pace of the clock; returns the
    /// acknowledgements.
    fn drive(&self, r: usize, order: Order) -> Vec<Ack> {
        let mut acks = Vec::new();
        // A pilot that took over a body still carrying out its predecessor's
        // order waits for that order to end: the body would refuse, and the
        // pilot would read a refusal as a wall (`moved:0`) or believe a turn
        // that never happened.
        let mut out = loop {
            let mut s = self.shared.lock().expect("no panic holds the lock");
            if !s.world.is_busy(r) || self.stop.load(Ordering::SeqCst) {
                let out = s.world.order(r, order);
                self.record(&mut s, r, &out);
                break out;
            }
            drop(s);
            std::thread::sleep(Duration::from_millis(self.cfg.tick_ms));
        };
        loop {
            acks.append(&mut out.acks);
            let Some(w) = out.wake_in else { break };
            std::thread::sleep(Duration::from_millis(w * self.cfg.tick_ms));
            let mut s = self.shared.lock().expect("no panic holds the lock");
            out = s.world.wake(r);
            self.record(&mut s, r, &out);
        }
        acks
    }

    /// Answers one order, in the pilot's frame.
    fn execute(&self, r: usize, o: WireOrder) -> String {
        let pose = |me: &Core| {
            me.shared
                .lock()
                .expect("no panic holds the lock")
                .world
                .pose(r)
        };
        match o {
            WireOrder::Init { .. } => {
                // The body stands where the scenario put it; it reports that,
                // and looks around as in `run` (the start observation, so
                // that the start cell and what is seen from it count).
                let p = self
                    .drive(r, Order::Init)
                    .iter()
                    .find_map(|a| match a {
                        Ack::Init { pose } => Some(*pose),
                        _ => None,
                    })
                    .unwrap_or_else(|| pose(self));
                // From now on the pilot may hear the radio.
                self.shared.lock().expect("no panic holds the lock").ready[r] = true;
                let (x, y) = protocol::to_pilot(p.cell, self.dims);
                format!("init:{x},{y},{}", protocol::heading_degrees(p.heading))
            }
            WireOrder::Turn { degrees } => {
                let h = protocol::turned(pose(self).heading, degrees);
                self.drive(r, Order::Turn { heading: h });
                format!("turned:{degrees}")
            }
            WireOrder::Move { cells } => {
                if cells < 0 {
                    let back = protocol::turned(pose(self).heading, 180);
                    self.drive(r, Order::Turn { heading: back });
                }
                let n = cells.unsigned_abs().min(u32::MAX as u64) as u32;
                let done = self
                    .drive(r, Order::Move { cells: n })
                    .iter()
                    .find_map(|a| match a {
                        Ack::Moved { done, .. } => Some(*done),
                        _ => None,
                    })
                    .unwrap_or(0);
                format!("moved:{done}")
            }
            WireOrder::Join { x, y } => {
                let Some(target) = protocol::from_pilot(x, y, self.dims) else {
                    return protocol::IGNORED.to_string();
                };
                let here = pose(self).cell;
                let mut legs = Vec::new();
                if target.x != here.x {
                    legs.push(Leg {
                        heading: if target.x > here.x {
                            Heading::E
                        } else {
                            Heading::W
                        },
                        cells: target.x.abs_diff(here.x),
                    });
                }
                if target.y != here.y {
                    legs.push(Leg {
                        heading: if target.y > here.y {
                            Heading::S
                        } else {
                            Heading::N
                        },
                        cells: target.y.abs_diff(here.y),
                    });
                }
                let acks = self.drive(r, Order::Join { target, legs });
                let at = acks
                    .iter()
                    .find_map(|a| match a {
                        Ack::Joined { at, .. } => Some(*at),
                        _ => None,
                    })
                    .unwrap_or(here);
                let (px, py) = protocol::to_pilot(at, self.dims);
                format!("joined:{px},{py}")
            }
        }
    }
}

/// Reads until `expected` arrived (leading whitespace and a trailing
/// newline allowed), with a deadline. Returns what came after it (a pilot
/// may send its first order right behind the handshake), or `None` if
/// something else came.
fn expect(stream: &mut TcpStream, expected: &str, within: Duration) -> Option<Vec<u8>> {
    let deadline = Instant::now() + within;
    let mut got: Vec<u8> = Vec::new();
    let mut buf = [0u8; 256];
    let want = expected.as_bytes();
    while Instant::now() < deadline {
        let _ = stream.set_read_timeout(Some(Duration::from_millis(50)));
        match stream.read(&mut buf) {
            Ok(0) => return None,
            Ok(n) => {
                got.extend_from_slice(&buf[..n]);
                let start = got
                    .iter()
                    .position(|b| !b.is_ascii_whitespace())
                    .unwrap_or(got.len());
                let body = &got[start..];
                if body.len() >= want.len() {
                    if &body[..want.len()] != want {
                        return None;
                    }
                    let mut rest = body[want.len()..].to_vec();
                    while rest.first().is_some_and(|b| matches!(b, b'\r' | b'\n')) {
                        rest.remove(0);
                    }
                    return Some(rest);
                }
                if !want.starts_with(body) {
                    return None;
                }
            }
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) => {}
            Err(_) => return None,
        }
    }
    None
}

fn connection(core: Arc<Core>, r: usize, mut stream: TcpStream) {
    let _ = stream.set_nodelay(true);
    let rest = (|| {
        stream.write_all(protocol::HELLO.as_bytes()).ok()?;
        expect(&mut stream, protocol::APP, Duration::from_secs(5))?;
        stream.write_all(protocol::FILTER.as_bytes()).ok()?;
        expect(&mut stream, protocol::SUBSCRIBE, Duration::from_secs(5))
    })();
    let ok = rest.is_some();
    // A newcomer replaces the pilot in charge only once its handshake is
    // done, so that a port probe or a stray connect never drops a working
    // pilot (the study's robots dropped the old connection at once).
    let epoch = if ok {
        let mut cur = core.current[r].lock().unwrap_or_else(|e| e.into_inner());
        let epoch = core.epochs[r].fetch_add(1, Ordering::SeqCst) + 1;
        if let Some(old) = cur.take() {
            let _ = old.shutdown(std::net::Shutdown::Both);
        }
        *cur = stream.try_clone().ok();
        epoch
    } else {
        0
    };
    {
        let mut s = core.shared.lock().expect("no panic holds the lock");
        let text = if ok {
            "handshake done"
        } else {
            "handshake failed: connection dropped (the pilot in charge, if any, keeps the robot)"
        };
        core.log(&mut s, "connect", Some(r), text);
        if ok && core.epochs[r].load(Ordering::SeqCst) == epoch {
            s.connected[r] = true;
        }
    }
    if !ok {
        let _ = stream.shutdown(std::net::Shutdown::Both);
        return;
    }
    let gap = Duration::from_millis(core.cfg.frame_gap_ms.max(1));
    let _ = stream.set_read_timeout(Some(gap));
    let mut framer = Framer::default();
    let mut buf = [0u8; 2048];
    // A pilot may send its first order right behind the handshake, in the
    // same read.
    let mut early = framer.push(&rest.unwrap_or_default());
    if core.cfg.framing == Framing::Read {
        early.extend(framer.end_of_read());
    }
    loop {
        if core.epochs[r].load(Ordering::SeqCst) != epoch || core.stop.load(Ordering::SeqCst) {
            break;
        }
        let frames = if !early.is_empty() {
            std::mem::take(&mut early)
        } else {
            match stream.read(&mut buf) {
                Ok(0) => break,
                Ok(n) => {
                    let mut f = framer.push(&buf[..n]);
                    if core.cfg.framing == Framing::Read {
                        f.extend(framer.end_of_read());
                    }
                    f
                }
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) =>
                {
                    framer.flush().into_iter().collect()
                }
                Err(_) => break,
            }
        };
        for f in frames {
            let reply = match f {
                Frame::Message(m) => {
                    let order = protocol::parse_order(&m);
                    let mut s = core.shared.lock().expect("no panic holds the lock");
                    if let Err(BadOrder::NotAnOrder(_)) = order {
                        // Not answered, so that junk never comes back as
                        // more bytes than it took.
                        s.junk += 1;
                        let text = format!("{} bytes that are no order for ROB, ignored", m.len());
                        core.log(&mut s, "junk", Some(r), &text);
                        continue;
                    }
                    s.orders += 1;
                    s.last_activity = Some(Instant::now());
                    core.log(&mut s, "order", Some(r), &m);
                    drop(s);
                    match order {
                        Ok(o) => Some(core.execute(r, o)),
                        // A `robord` it cannot carry out is answered, as the
                        // study's robot did.
                        Err(_) => Some(protocol::IGNORED.to_string()),
                    }
                }
                Frame::Junk(n) | Frame::TooLong(n) => {
                    let mut s = core.shared.lock().expect("no panic holds the lock");
                    s.junk += 1;
                    core.log(
                        &mut s,
                        "junk",
                        Some(r),
                        &format!("{n} bytes that are no message, ignored"),
                    );
                    None
                }
            };
            if let Some(reply) = reply {
                let newline = core.cfg.newline.unwrap_or(framer.newline_seen);
                // A pilot replaced while its order was carried out never
                // reads the answer: the trace says so, not `ack`.
                let replaced = core.epochs[r].load(Ordering::SeqCst) != epoch;
                // One write per acknowledgement: the study's pilot takes any
                // incoming bytes as the whole answer.
                let written = !replaced
                    && stream
                        .write_all(protocol::ack(&reply, newline).as_bytes())
                        .is_ok();
                let mut s = core.shared.lock().expect("no panic holds the lock");
                s.last_activity = Some(Instant::now());
                if written {
                    core.log(&mut s, "ack", Some(r), &reply);
                } else {
                    let why = if replaced {
                        "another pilot took the robot over"
                    } else {
                        "the connection is closed"
                    };
                    core.log(
                        &mut s,
                        "ack-lost",
                        Some(r),
                        &format!("{reply} (not answered: {why})"),
                    );
                    break;
                }
            }
        }
    }
    // Closed both ways at once, so that a pilot that closed only its own
    // side (half-open) gets its FIN now, not when another pilot takes over.
    let _ = stream.shutdown(std::net::Shutdown::Both);
    let mut s = core.shared.lock().expect("no panic holds the lock");
    if core.epochs[r].load(Ordering::SeqCst) == epoch {
        s.connected[r] = false;
        // The clone kept for a successor to close goes too.
        core.current[r]
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .take();
    }
    core.log(&mut s, "disconnect", Some(r), "connection closed");
}

/// Connections a robot's port holds at once: the pilot in charge and
/// newcomers in their handshake (each given at most 10 s). A connection
/// beyond it is closed at once, so that a flood of idle connections costs
/// no thread and leaves the port accepting.
pub const MAX_CONNECTIONS: usize = 8;

pub(super) fn listener(core: Arc<Core>, r: usize, l: TcpListener) {
    let _ = l.set_nonblocking(true);
    let open = Arc::new(AtomicUsize::new(0));
    while !core.stop.load(Ordering::SeqCst) {
        match l.accept() {
            Ok((stream, _)) => {
                if open.load(Ordering::SeqCst) >= MAX_CONNECTIONS {
                    let _ = stream.shutdown(std::net::Shutdown::Both);
                    let mut s = core.shared.lock().expect("no panic holds the lock");
                    s.refused += 1;
                    continue;
                }
                let _ = stream.set_nonblocking(false);
                let (c, count) = (Arc::clone(&core), Arc::clone(&open));
                count.fetch_add(1, Ordering::SeqCst);
                let started = std::thread::Builder::new().spawn(move || {
                    connection(c, r, stream);
                    count.fetch_sub(1, Ordering::SeqCst);
                });
                if started.is_err() {
                    // No thread to be had: this connection is dropped (its
                    // stream went with the closure), the port stays open.
                    open.fetch_sub(1, Ordering::SeqCst);
                    core.shared.lock().expect("no panic holds the lock").refused += 1;
                    std::thread::sleep(Duration::from_millis(50));
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                std::thread::sleep(Duration::from_millis(10))
            }
            Err(_) => std::thread::sleep(Duration::from_millis(10)),
        }
    }
}
