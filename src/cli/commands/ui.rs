//! `essaim ui`: the scenario editor and replay in a browser, served until
//! Ctrl-C. Owns this command's flags and printing; the server is
//! [`crate::ui`]. It may hold no logic a library user would need.

use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Edit a scenario in the browser (walls, robots, strategy, radio), save it as RON, import a map, launch and replay a run with every message.
///
/// Serves a local web page on 127.0.0.1 only, unless --addr names another address. The address
/// printed at start carries an access token: open it as printed. Paths typed in the page are
/// relative to the directory essaim ui runs in.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario (.ron) or bare map (.map, .txt, .yaml, .png) to open; default: a new empty room.
    scenario: Option<String>,
    /// Port (0: any free one).
    #[arg(long, default_value_t = 8646)]
    port: u16,
    /// Listen on this address instead of 127.0.0.1 (anyone who can reach it and has the printed address can edit files here).
    #[arg(long, value_name = "IP")]
    addr: Option<IpAddr>,
}

pub fn exec(args: Args) -> Result<(), String> {
    let ip = args.addr.unwrap_or(IpAddr::V4(Ipv4Addr::LOCALHOST));
    let cfg = crate::ui::UiConfig {
        addr: SocketAddr::new(ip, args.port),
        root: ".".into(),
        open: args.scenario,
    };
    let ui = crate::ui::Ui::bind(cfg).map_err(|e| match e {
        crate::ui::UiError::Bind { .. } => {
            format!("{e} (another essaim ui? try --port 0 for any free port)")
        }
        e => e.to_string(),
    })?;
    if ip.is_loopback() {
        eprintln!("essaim ui: listening on this machine only ({ip}); --addr to listen elsewhere");
    } else {
        eprintln!(
            "essaim ui: listening on {ip}: anyone who can reach it and has the address below can edit and write scenario files here"
        );
    }
    eprintln!("open {}", ui.url());
    eprintln!("Ctrl-C to stop.");
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst))
        .map_err(|e| format!("cannot catch Ctrl-C: {e}"))?;
    ui.serve(&stop).map_err(|e| e.to_string())
}
