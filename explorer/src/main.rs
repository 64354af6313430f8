//! `cargo run --release -p explorer` → open the address it prints (http://127.0.0.1:8860 by
//! default). docs/explorer.md describes the page and the API.

use clap::Parser;
use explorer::Limits;
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::time::Duration;

/// The two machines of lagrangian (ZYJ860B pile press, JLG 660SJ boom lift) in a browser.
#[derive(Parser, Debug)]
#[command(name = "explorer", version)]
struct Cli {
    /// Address to listen on (127.0.0.1: this machine only; 0.0.0.0 exposes the server to the
    /// network, which it is not hardened for)
    #[arg(long, default_value_t = IpAddr::V4(Ipv4Addr::LOCALHOST))]
    bind: IpAddr,
    /// Port (0: any free port, printed)
    #[arg(long, default_value_t = 8860)]
    port: u16,
    /// Runs computed at once [default: the number of cores, 2 to 8]
    #[arg(long, value_name = "N")]
    concurrent_runs: Option<usize>,
    /// Longest a run may take, waiting included [s]
    #[arg(long, value_name = "SECONDS", default_value_t = 30.0)]
    run_timeout: f64,
}

fn main() {
    let cli = Cli::parse();
    let mut limits = Limits::default();
    if let Some(n) = cli.concurrent_runs {
        if n == 0 {
            eprintln!("error: --concurrent-runs must be at least 1");
            std::process::exit(2);
        }
        limits.concurrent_runs = n;
    }
    match Duration::try_from_secs_f64(cli.run_timeout) {
        Ok(d) if !d.is_zero() => limits.run_timeout = d,
        _ => {
            eprintln!(
                "error: --run-timeout must be a time > 0 s, not {}",
                cli.run_timeout
            );
            std::process::exit(2);
        }
    }
    let runtime = match tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
    {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: cannot start the runtime: {e}");
            std::process::exit(1);
        }
    };
    let addr = SocketAddr::new(cli.bind, cli.port);
    let result = runtime.block_on(async move {
        let listener = tokio::net::TcpListener::bind(addr).await?;
        let local = listener.local_addr()?;
        // One line, flushed: tests/browser/run.sh reads the address from it.
        println!("explorer listening: open http://{local}/");
        axum::serve(listener, explorer::app(limits)).await
    });
    if let Err(e) = result {
        eprintln!("error: cannot serve on {addr}: {e}");
        std::process::exit(1);
    }
}
