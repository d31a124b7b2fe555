//! The study's robot protocol (SR05, TCP port 4646): handshake strings,
//! framing by 9-character headers, orders and acknowledgements, and the
//! pilot's coordinate frame. Pure functions; the server drives them.
//!
//! ```text
//!  server: ^ ~ app beglch begair endlch endair rmtend
//!  pilot:  ^app~PIL
//!  server: ROB
//!  pilot:  ^begair~PIL
//!  pilot:  PILROBLCH/robord~move:10        server: ROBPILLCH/roback~moved:5
//! ```
//!
//! The pilot's frame: x to the right, **y up from the bottom row**, heading
//! in degrees counter-clockwise from east (0 east, 90 north). essaim's
//! frame (y down from the top, compass headings) is translated here and
//! nowhere else.

use crate::geom::{Cell, Dims, Heading};

/// First line the server sends.
pub const HELLO: &str = "^ ~ app beglch begair endlch endair rmtend";
/// The pilot's answer.
pub const APP: &str = "^app~PIL";
/// The apps the robot end reaches.
pub const FILTER: &str = "ROB";
/// The pilot's subscription, the last handshake step.
pub const SUBSCRIBE: &str = "^begair~PIL";
/// Longest message the protocol allows.
pub const MAX_MESSAGE: usize = 1440;

/// An order from a pilot, in the pilot's frame.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum WireOrder {
    /// `init:x,y,h`: where the pilot believes the body starts.
    Init {
        /// Column.
        x: i64,
        /// Row, from the bottom.
        y: i64,
        /// Degrees, 0 east, 90 north.
        heading: i64,
    },
    /// `move:d`: cells forward (a negative count turns around first).
    Move {
        /// Cells.
        cells: i64,
    },
    /// `turn:a`: degrees counter-clockwise, a multiple of 90.
    Turn {
        /// Degrees.
        degrees: i64,
    },
    /// `join:x,y`: go to a cell, along x then y.
    Join {
        /// Column.
        x: i64,
        /// Row, from the bottom.
        y: i64,
    },
}

/// Why a message was not an order we can carry out.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum BadOrder {
    /// No `robord` pair, or not for ROB.
    NotAnOrder(String),
    /// A `robord` with an unknown verb or unusable arguments.
    BadArg(String),
}

fn is_header(b: &[u8]) -> bool {
    b.len() >= 10 && b[..9].iter().all(|c| c.is_ascii_uppercase()) && b[9] == b'/'
}

/// Splits a pilot's byte stream into messages by their 9-character headers
/// (`PILROBLCH/...`), not by lines: the study's pilot writes no newline. A
/// message ends where the next header starts, at a newline, or when the
/// stream goes quiet ([`Framer::flush`], called by the server after a short
/// gap). Bytes before a header are junk and are reported. The buffer is
/// bounded: a message longer than the protocol's 1440 characters is dropped.
#[derive(Debug, Default)]
pub struct Framer {
    buf: Vec<u8>,
    /// Was a newline seen after a message (answer with newlines too)?
    pub newline_seen: bool,
}

/// What the framer found.
#[derive(Debug, PartialEq, Eq)]
pub enum Frame {
    /// A whole message, header included.
    Message(String),
    /// Bytes that are not a message (binary junk, text without a header).
    Junk(usize),
    /// A message over the length limit, dropped.
    TooLong(usize),
}

impl Framer {
    /// Takes bytes as they arrive and returns what they complete.
    pub fn push(&mut self, bytes: &[u8]) -> Vec<Frame> {
        self.buf.extend_from_slice(bytes);
        let mut out = Vec::new();
        loop {
            // Drop leading whitespace and junk up to the first header.
            let start = (0..self.buf.len()).find(|&i| is_header(&self.buf[i..]));
            let lead = start.unwrap_or_else(|| {
                // Keep a tail that may be the start of a header.
                self.buf.len().saturating_sub(9)
            });
            let junk = self.buf[..lead]
                .iter()
                .filter(|b| !b.is_ascii_whitespace())
                .count();
            if lead > 0 {
                if self.buf[..lead].contains(&b'\n') {
                    self.newline_seen = true;
                }
                self.buf.drain(..lead);
                if junk > 0 {
                    out.push(Frame::Junk(junk));
                }
            }
            let Some(_) = start else {
                if self.buf.len() > MAX_MESSAGE {
                    out.push(Frame::TooLong(self.buf.len()));
                    self.buf.clear();
                }
                return out;
            };
            // A message runs to the next header or newline.
            let end = (9..self.buf.len()).find(|&i| {
                self.buf[i] == b'\n' || self.buf[i] == b'\r' || is_header(&self.buf[i..])
            });
            match end {
                Some(e) => {
                    if matches!(self.buf[e], b'\n' | b'\r') {
                        self.newline_seen = true;
                    }
                    let msg: Vec<u8> = self.buf.drain(..e).collect();
                    out.push(self.finish(msg));
                }
                None => {
                    if self.buf.len() > MAX_MESSAGE {
                        out.push(Frame::TooLong(self.buf.len()));
                        self.buf.clear();
                    }
                    return out;
                }
            }
        }
    }

    /// The stream went quiet: whatever is buffered is a whole message.
    pub fn flush(&mut self) -> Option<Frame> {
        if self.buf.iter().all(|b| b.is_ascii_whitespace()) {
            self.buf.clear();
            return None;
        }
        let msg = std::mem::take(&mut self.buf);
        Some(if is_header(&msg) {
            self.finish(msg)
        } else {
            Frame::Junk(msg.len())
        })
    }

    /// A read has ended: a buffered message that is a whole order
    /// (`parse_order` accepts it) is taken as complete now, as the study's
    /// simulator takes each TCP read as one message; anything else (a
    /// message cut across reads, e.g. `...robord~tu`) waits for more bytes
    /// or the quiet gap. So a pilot that writes no newline is answered at
    /// once, not after the gap.
    pub fn end_of_read(&mut self) -> Option<Frame> {
        if !is_header(&self.buf) || self.buf.len() > MAX_MESSAGE {
            return None;
        }
        let text = std::str::from_utf8(&self.buf).ok()?;
        parse_order(text.trim()).ok()?;
        let msg = std::mem::take(&mut self.buf);
        Some(self.finish(msg))
    }

    /// Bytes held that do not end a message yet.
    pub fn pending(&self) -> usize {
        self.buf.len()
    }

    fn finish(&mut self, msg: Vec<u8>) -> Frame {
        if msg.len() > MAX_MESSAGE {
            return Frame::TooLong(msg.len());
        }
        match String::from_utf8(msg) {
            Ok(s) => Frame::Message(s.trim().to_string()),
            Err(e) => Frame::Junk(e.as_bytes().len()),
        }
    }
}

/// Reads an order out of one message: header, then `/mnemo~value` pairs,
/// one of which is `robord~verb:int,int,...` (a space before the colon is
/// accepted, as the study's simulator does).
pub fn parse_order(msg: &str) -> Result<WireOrder, BadOrder> {
    if msg.len() < 9 || !msg.is_char_boundary(9) {
        return Err(BadOrder::NotAnOrder(msg.to_string()));
    }
    let (header, rest) = msg.split_at(9);
    if &header[3..6] != "ROB" {
        return Err(BadOrder::NotAnOrder(format!(
            "for {} not ROB",
            &header[3..6]
        )));
    }
    let order = rest
        .split('/')
        .filter_map(|pair| pair.split_once('~'))
        .find(|(k, _)| k.trim() == "robord")
        .map(|(_, v)| v.trim())
        .ok_or_else(|| BadOrder::NotAnOrder(msg.to_string()))?;
    let (verb, args) = order
        .split_once(':')
        .ok_or_else(|| BadOrder::BadArg(order.to_string()))?;
    let nums: Result<Vec<i64>, _> = args.split(',').map(|a| a.trim().parse::<i64>()).collect();
    let nums = nums.map_err(|_| BadOrder::BadArg(order.to_string()))?;
    let bad = || BadOrder::BadArg(order.to_string());
    match (verb.trim(), nums.as_slice()) {
        ("init", &[x, y, h]) => Ok(WireOrder::Init { x, y, heading: h }),
        ("move", &[d]) => Ok(WireOrder::Move { cells: d }),
        ("turn", &[a]) if a.abs() <= 360 && a % 90 == 0 => Ok(WireOrder::Turn { degrees: a }),
        ("join", &[x, y]) => Ok(WireOrder::Join { x, y }),
        _ => Err(bad()),
    }
}

/// The acknowledgement message for an ack value such as `moved:5`.
pub fn ack(value: &str, newline: bool) -> String {
    format!(
        "ROBPILLCH/roback~{value}{}",
        if newline { "\n" } else { "" }
    )
}

/// The acknowledgement of an order the robot cannot carry out.
pub const IGNORED: &str = "order:ignoredbadarg";

/// essaim's cell as the pilot sees it (y up from the bottom row).
pub fn to_pilot(c: Cell, dims: Dims) -> (i64, i64) {
    (c.x as i64, dims.height as i64 - 1 - c.y as i64)
}

/// The pilot's (x, y) as an essaim cell, if it is inside the map.
pub fn from_pilot(x: i64, y: i64, dims: Dims) -> Option<Cell> {
    let row = dims.height as i64 - 1 - y;
    (x >= 0 && row >= 0 && x < dims.width as i64 && row < dims.height as i64)
        .then(|| Cell::new(x as u32, row as u32))
}

/// A compass heading as the pilot's angle (0 east, counter-clockwise).
pub fn heading_degrees(h: Heading) -> i64 {
    match h {
        Heading::E => 0,
        Heading::NE => 45,
        Heading::N => 90,
        Heading::NW => 135,
        Heading::W => 180,
        Heading::SW => 225,
        Heading::S => 270,
        Heading::SE => 315,
    }
}

/// The heading after turning `degrees` counter-clockwise from `h` (a
/// multiple of 90).
pub fn turned(h: Heading, degrees: i64) -> Heading {
    degrees_heading(heading_degrees(h) + degrees)
}

/// The compass heading of an angle (a multiple of 45, any sign; other
/// angles round down to one).
pub fn degrees_heading(d: i64) -> Heading {
    match d.rem_euclid(360) / 45 {
        0 => Heading::E,
        1 => Heading::NE,
        2 => Heading::N,
        3 => Heading::NW,
        4 => Heading::W,
        5 => Heading::SW,
        6 => Heading::S,
        _ => Heading::SE,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_split_by_headers_not_lines() {
        let mut f = Framer::default();
        let out = f.push(b"PILROBLCH/robord~turn:90PILROBLCH/robord~move:3");
        assert_eq!(out, vec![Frame::Message("PILROBLCH/robord~turn:90".into())]);
        assert_eq!(
            f.flush(),
            Some(Frame::Message("PILROBLCH/robord~move:3".into()))
        );
        // Split across writes: nothing until the gap.
        assert!(f.push(b"PILROBLCH/robord~mo").is_empty());
        assert!(f.push(b"ve:10").is_empty());
        assert_eq!(
            f.flush(),
            Some(Frame::Message("PILROBLCH/robord~move:10".into()))
        );
        // A newline ends a message at once.
        let out = f.push(b"PILROBLCH/robord~move:1\n");
        assert_eq!(out, vec![Frame::Message("PILROBLCH/robord~move:1".into())]);
        assert!(f.newline_seen);
    }

    #[test]
    fn a_read_ends_a_whole_order_but_not_a_cut_one() {
        let mut f = Framer::default();
        assert!(f.push(b"PILROBLCH/robord~turn:90").is_empty());
        assert_eq!(
            f.end_of_read(),
            Some(Frame::Message("PILROBLCH/robord~turn:90".into()))
        );
        assert_eq!(f.pending(), 0);
        // Cut inside the verb: not an order yet, so it waits.
        assert!(f.push(b"PILROBLCH/robord~tu").is_empty());
        assert_eq!(f.end_of_read(), None);
        assert!(f.push(b"rn:-90").is_empty());
        assert_eq!(
            f.end_of_read(),
            Some(Frame::Message("PILROBLCH/robord~turn:-90".into()))
        );
        // A message that is no order waits for the gap, as before.
        f.push(b"PILROBLCH/hello~there");
        assert_eq!(f.end_of_read(), None);
        assert_eq!(
            f.flush(),
            Some(Frame::Message("PILROBLCH/hello~there".into()))
        );
    }

    #[test]
    fn junk_and_long_messages_are_bounded() {
        let mut f = Framer::default();
        let out = f.push(&[0xff, 0x00, 0x13, b'x']);
        assert!(out.is_empty(), "a short tail may still start a header");
        let out = f.push(b"garbage garbage PILROBLCH/robord~move:1\n");
        assert_eq!(out[0], Frame::Junk(18));
        assert_eq!(out[1], Frame::Message("PILROBLCH/robord~move:1".into()));
        let mut long = b"PILROBLCH/robord~move:1".to_vec();
        long.extend(std::iter::repeat_n(b'9', 2000));
        let out = f.push(&long);
        assert!(matches!(out[0], Frame::TooLong(_)));
        assert_eq!(f.pending(), 0);
    }

    #[test]
    fn orders_parse_as_the_study_writes_them() {
        assert_eq!(
            parse_order("PILROBLCH/robord~move:10"),
            Ok(WireOrder::Move { cells: 10 })
        );
        assert_eq!(
            parse_order("PILROBLCH/robord~move :10"),
            Ok(WireOrder::Move { cells: 10 })
        );
        assert_eq!(
            parse_order("PILROBLCH/robord~init:10,10,90"),
            Ok(WireOrder::Init {
                x: 10,
                y: 10,
                heading: 90
            })
        );
        assert_eq!(
            parse_order("PILROBLCH/robord~turn:-180"),
            Ok(WireOrder::Turn { degrees: -180 })
        );
        assert!(matches!(
            parse_order("PILROBLCH/robord~turn:45"),
            Err(BadOrder::BadArg(_))
        ));
        assert!(matches!(
            parse_order("PILROBLCH/robord~fly:1"),
            Err(BadOrder::BadArg(_))
        ));
        assert!(matches!(
            parse_order("PILROBLCH/robord~move:x"),
            Err(BadOrder::BadArg(_))
        ));
        assert!(matches!(
            parse_order("PILNETLCH/robord~move:1"),
            Err(BadOrder::NotAnOrder(_))
        ));
        assert!(matches!(
            parse_order("PILROBLCH/other~1"),
            Err(BadOrder::NotAnOrder(_))
        ));
    }

    #[test]
    fn the_pilot_frame_is_y_up_and_ccw() {
        let d = Dims::new(50, 50);
        assert_eq!(to_pilot(Cell::new(1, 48), d), (1, 1));
        assert_eq!(from_pilot(1, 1, d), Some(Cell::new(1, 48)));
        assert_eq!(from_pilot(-1, 0, d), None);
        assert_eq!(turned(Heading::E, 90), Heading::N);
        assert_eq!(turned(Heading::N, -270), Heading::W);
        assert_eq!(turned(Heading::S, 180), Heading::N);
        assert_eq!(heading_degrees(Heading::S), 270);
    }
}
