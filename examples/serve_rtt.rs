//! Round trip of one order through `essaim serve`, as the study's pilot
//! sends it (no newline) or with a newline: the time from writing
//! `turn:90` to reading its acknowledgement, median and 90th percentile.
//!
//! ```text
//!   serve_rtt ──PILROBLCH/robord~turn:90──▶ essaim serve (robot 0)
//!             ◀──ROBPILLCH/roback~turned:90──
//! ```
//!
//! ```sh
//! essaim serve scenarios/rooms.ron --tick-ms 1 --host-base 127.0.0.1 --port 4700 &
//! cargo run --release --example serve_rtt -- 127.0.0.1:4700 200
//! ```
//!
//! A turn takes `turn_ticks` ticks of `--tick-ms` on the body: that is in
//! the figure; the rest is framing and the network stack.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let addr = args.next().unwrap_or_else(|| "127.0.0.1:4646".into());
    let n: usize = args.next().map_or(Ok(200), |s| s.parse())?;
    if n == 0 {
        return Err("the number of orders must be at least 1".into());
    }
    for newline in [false, true] {
        let mut s = TcpStream::connect(&addr)
            .map_err(|e| format!("cannot connect to {addr}: {e} (is `essaim serve` running?)"))?;
        s.set_nodelay(true)?;
        s.set_read_timeout(Some(Duration::from_secs(5)))?;
        let mut buf = [0u8; 512];
        let _ = s.read(&mut buf)?;
        s.write_all(b"^app~PIL")?;
        let _ = s.read(&mut buf)?;
        s.write_all(b"^begair~PIL")?;
        std::thread::sleep(Duration::from_millis(50));
        let order: &[u8] = if newline {
            b"PILROBLCH/robord~turn:90\n"
        } else {
            b"PILROBLCH/robord~turn:90"
        };
        let mut ms: Vec<f64> = Vec::with_capacity(n);
        for _ in 0..n {
            let t = Instant::now();
            s.write_all(order)?;
            let k = s.read(&mut buf)?;
            if k == 0 {
                return Err("the server closed the connection".into());
            }
            ms.push(t.elapsed().as_secs_f64() * 1000.0);
        }
        ms.sort_by(f64::total_cmp);
        println!(
            "{}: median {:.2} ms, p90 {:.2} ms over {n} turn:90",
            if newline {
                "with newline"
            } else {
                "no newline"
            },
            ms[n / 2],
            ms[(n * 9 / 10).min(n - 1)]
        );
    }
    Ok(())
}
