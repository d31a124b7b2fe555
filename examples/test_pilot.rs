//! A small external pilot for `essaim serve`, speaking the study's robot
//! protocol over TCP: what a pilot written by someone else looks like.
//!
//! ```text
//!   test_pilot ──TCP (handshake, robord~turn/move)──▶ essaim serve (body k)
//!        │ stdout: /who~k/visited~x,y                     │
//!        └──────────── relayed by essaim's radio ◀────────┘ stdin: the others' lines
//! ```
//!
//! It knows only what its body answers: it explores depth-first by trying
//! to step into each neighbour it has not been to (`moved:0` means a wall
//! or a robot, so it tries a few times), backtracks along its own path, and
//! goes first where no other pilot said it has been. Coordinates are the
//! pilot's frame (y up).
//!
//! `--newline=0 --tries=1` behaves like the study's pilot: no newline after
//! an order, and a cell it could not enter is a wall for good (a robot in
//! the way included). `--deaf=K`: pilot K never reads its standard input;
//! `--chatter-ms=M`: every pilot also says it is alive every M ms.
//!
//! Run by hand against a server, e.g.:
//!
//! ```sh
//! essaim serve scenarios/maze.ron --pilot "target/release/examples/test_pilot --ident={id} --nbNode={n} --x={x} --y={y}" --idle-exit 2
//! ```

use std::collections::BTreeSet;
use std::io::{BufRead, Read, Write};
use std::net::TcpStream;
use std::sync::{Arc, Mutex};
use std::time::Duration;

struct Args {
    ident: u32,
    x: i64,
    y: i64,
    host: String,
    port: u16,
    /// End orders with a newline (`--newline=0`: none, as the study's
    /// pilot writes them).
    newline: bool,
    /// Tries before a `moved:0` cell counts as a wall (`--tries=1`: at
    /// once, as the study's pilot does, robots and walls alike).
    tries: u32,
    /// The pilot with this ident never reads its standard input
    /// (`--deaf=K`): a pilot whose pipe fills up.
    deaf: Option<u32>,
    /// Also say "alive" every this many milliseconds (`--chatter-ms=M`), as
    /// the study's pilot does every 500 ms.
    chatter_ms: Option<u64>,
}

fn args() -> Result<Args, String> {
    let mut a = Args {
        ident: 0,
        x: 1,
        y: 1,
        host: String::new(),
        port: 4646,
        newline: true,
        tries: 5,
        deaf: None,
        chatter_ms: None,
    };
    let mut host = None;
    for arg in std::env::args().skip(1) {
        let (k, v) = arg
            .split_once('=')
            .ok_or_else(|| format!("expected --name=value, got {arg}"))?;
        let bad = |_| format!("bad value in {arg}");
        match k {
            "--ident" => a.ident = v.parse().map_err(bad)?,
            "--nbNode" => {}
            "--x" => a.x = v.parse().map_err(bad)?,
            "--y" => a.y = v.parse().map_err(bad)?,
            "--host" => host = Some(v.to_string()),
            "--port" => a.port = v.parse().map_err(bad)?,
            "--newline" => a.newline = v != "0",
            "--tries" => a.tries = v.parse::<u32>().map_err(bad)?.max(1),
            "--deaf" => a.deaf = Some(v.parse().map_err(bad)?),
            "--chatter-ms" => a.chatter_ms = Some(v.parse::<u64>().map_err(bad)?.max(1)),
            _ => return Err(format!("unknown option {k}")),
        }
    }
    a.host = host.unwrap_or_else(|| format!("127.0.0.{}", a.ident + 1));
    Ok(a)
}

struct Link {
    s: TcpStream,
    newline: bool,
}

impl Link {
    fn read_some(&mut self) -> Result<String, String> {
        let mut buf = [0u8; 512];
        let n = self.s.read(&mut buf).map_err(|e| e.to_string())?;
        if n == 0 {
            return Err("the robot closed the connection".into());
        }
        Ok(String::from_utf8_lossy(&buf[..n]).trim().to_string())
    }

    fn send(&mut self, text: &str) -> Result<(), String> {
        self.s.write_all(text.as_bytes()).map_err(|e| e.to_string())
    }

    /// One order, one acknowledgement. With or without a newline the
    /// robot answers at once (an order whole in one read is complete).
    fn order(&mut self, o: &str) -> Result<String, String> {
        let end = if self.newline { "\n" } else { "" };
        self.send(&format!("PILROBLCH/robord~{o}{end}"))?;
        let ack = self.read_some()?;
        ack.split_once("roback~")
            .map(|(_, v)| v.to_string())
            .ok_or_else(|| format!("not an ack: {ack:?}"))
    }
}

fn main() {
    if let Err(e) = run() {
        eprintln!("test_pilot: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let a = args()?;
    let s = TcpStream::connect((a.host.as_str(), a.port))
        .map_err(|e| format!("cannot connect to {}:{}: {e}", a.host, a.port))?;
    s.set_read_timeout(Some(Duration::from_secs(10)))
        .map_err(|e| e.to_string())?;
    let mut link = Link {
        s,
        newline: a.newline,
    };
    let hello = link.read_some()?;
    if !hello.starts_with("^ ~ app") {
        return Err(format!("unexpected greeting {hello:?}"));
    }
    link.send("^app~PIL")?;
    if link.read_some()? != "ROB" {
        return Err("no ROB filter".into());
    }
    link.send("^begair~PIL")?;
    std::thread::sleep(Duration::from_millis(20));
    let init = link.order(&format!("init:{},{},0", a.x, a.y))?;
    let nums: Vec<i64> = init
        .trim_start_matches("init:")
        .split(',')
        .filter_map(|v| v.parse().ok())
        .collect();
    let (mut x, mut y, mut h) = (nums[0], nums[1], nums[2]);

    // What the other pilots visited, heard on standard input.
    let others: Arc<Mutex<BTreeSet<(i64, i64)>>> = Arc::default();
    let o2 = Arc::clone(&others);
    std::thread::spawn(move || {
        if a.deaf == Some(a.ident) {
            return;
        }
        for line in std::io::stdin().lock().lines() {
            let Ok(line) = line else { break };
            if let Some((_, v)) = line.split_once("visited~")
                && let Some((vx, vy)) = v.split_once(',')
                && let (Ok(vx), Ok(vy)) = (vx.trim().parse(), vy.trim().parse())
            {
                o2.lock().unwrap().insert((vx, vy));
            }
        }
    });

    if let Some(ms) = a.chatter_ms {
        let me = a.ident;
        std::thread::spawn(move || {
            for k in 0u64.. {
                println!("/who~{me}/alive~{k}");
                let _ = std::io::stdout().flush();
                std::thread::sleep(Duration::from_millis(ms));
            }
        });
    }
    let mut visited: BTreeSet<(i64, i64)> = BTreeSet::from([(x, y)]);
    let mut walls: BTreeSet<(i64, i64)> = BTreeSet::new();
    // `moved:0` is a wall or a robot: a cell counts as a wall after a few
    // tries, a little time apart.
    let mut tries: std::collections::BTreeMap<(i64, i64), u32> = Default::default();
    let mut stack: Vec<(i64, i64)> = vec![(x, y)];
    let dir = |d: i64| match d.rem_euclid(360) {
        0 => (1, 0),
        90 => (0, 1),
        180 => (-1, 0),
        _ => (0, -1),
    };
    let say = |x: i64, y: i64| {
        println!("/who~{}/visited~{x},{y}", a.ident);
        let _ = std::io::stdout().flush();
    };
    say(x, y);
    // Face `want` (degrees) with one relative turn.
    let face = |link: &mut Link, h: &mut i64, want: i64| -> Result<(), String> {
        let mut d = (want - *h).rem_euclid(360);
        if d == 270 {
            d = -90;
        }
        if d != 0 {
            link.order(&format!("turn:{d}"))?;
            *h = want.rem_euclid(360);
        }
        Ok(())
    };
    let mut stuck = 0;
    while let Some(&(cx, cy)) = stack.last() {
        let seen = others.lock().unwrap().clone();
        // Neighbours this pilot has not been to, those nobody reported
        // first: the pilots spread out, and each still covers what it can
        // reach, so a lost radio line never leaves a hole.
        let open = |d: &i64| {
            let (dx, dy) = dir(*d);
            let c = (cx + dx, cy + dy);
            !visited.contains(&c) && !walls.contains(&c)
        };
        let fresh = |d: &i64| {
            let (dx, dy) = dir(*d);
            !seen.contains(&(cx + dx, cy + dy))
        };
        let next = [0, 90, 180, 270]
            .into_iter()
            .filter(open)
            .find(fresh)
            .or_else(|| [0, 90, 180, 270].into_iter().find(open));
        match next {
            Some(d) => {
                face(&mut link, &mut h, d)?;
                let (dx, dy) = dir(d);
                if link.order("move:1")? == "moved:1" {
                    x += dx;
                    y += dy;
                    visited.insert((x, y));
                    stack.push((x, y));
                    say(x, y);
                } else {
                    let t = tries.entry((cx + dx, cy + dy)).or_insert(0);
                    *t += 1;
                    if *t >= a.tries {
                        walls.insert((cx + dx, cy + dy));
                    } else {
                        std::thread::sleep(Duration::from_millis(15));
                    }
                }
            }
            None => {
                // Back along our own path.
                stack.pop();
                let Some(&(px, py)) = stack.last() else { break };
                let d = [0, 90, 180, 270]
                    .into_iter()
                    .find(|&d| dir(d) == (px - cx, py - cy))
                    .expect("path steps are neighbours");
                face(&mut link, &mut h, d)?;
                if link.order("move:1")? == "moved:1" {
                    (x, y) = (px, py);
                    stuck = 0;
                } else {
                    // A robot is in the way: wait and try again.
                    stack.push((cx, cy));
                    stuck += 1;
                    if stuck > 200 {
                        return Err("stuck behind another robot".into());
                    }
                    std::thread::sleep(Duration::from_millis(10));
                }
            }
        }
    }
    let _ = (x, y);
    Ok(())
}
