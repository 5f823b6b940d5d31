//! `qicli`: talk to a NAOqi (or any libqi peer) from the command line, with
//! the habits of libqi's own `qicli`.
//!
//! ```text
//! qicli --url tcp://127.0.0.1:9559 services
//! qicli --url tcp://127.0.0.1:9559 info ALMotion
//! qicli --url tcp://127.0.0.1:9559 call ALMotion.getAngles '["Body", true]'
//! qicli --url tcp://127.0.0.1:9559 call ALRobotPosture.goToPosture '["StandInit", 0.5]'
//! ```
//!
//! NAOqi 2.9 (TLS, feature `tls`: `cargo run -p nbv-qi --features tls --example qicli`):
//!
//! ```text
//! qicli --url tcps://NAO_IP:9503 --user nao --token PASSWORD --tls-ca nao-cert.pem services
//! qicli --url tcps://NAO_IP:9503 --user nao --token PASSWORD --tls-accept-any services
//! ```
//!
//! `--tls-ca FILE` trusts the certificates of a PEM file (the robot's own
//! self-signed certificate, saved once with `openssl s_client -connect
//! NAO_IP:9503 -showcerts`, or the CA that signed it); `--tls-accept-any`
//! skips the certificate check (encrypted, but unauthenticated); by default
//! the certificate must chain to Mozilla's root CAs.
//!
//! `call` converts the JSON arguments to the parameter signature of the
//! overload with that many parameters and prints the reply as JSON. A remote
//! error, a signature mismatch or a lost connection exits with status 1 and
//! the message on stderr.

use clap::{Parser, Subcommand};
use nbv_qi::{ClientConfig, QiError, Session, TlsVerification};
use std::io::Write;
use std::process::ExitCode;
use std::time::Duration;

#[derive(Parser)]
#[command(name = "qicli", about = "Call NAOqi services over the qi protocol")]
struct Args {
    /// Address of the NAOqi ServiceDirectory.
    #[arg(long, default_value = "tcp://127.0.0.1:9559")]
    url: String,
    /// Timeout of each call, seconds.
    #[arg(long, default_value_t = 10.0)]
    timeout: f64,
    /// NAOqi 2.9 user (with a tcps:// URL).
    #[arg(long)]
    user: Option<String>,
    /// NAOqi 2.9 token.
    #[arg(long)]
    token: Option<String>,
    /// With tcps://: trust the certificates of this PEM file (the robot's
    /// self-signed certificate, or its CA).
    #[arg(long, value_name = "FILE", conflicts_with = "tls_accept_any")]
    tls_ca: Option<std::path::PathBuf>,
    /// With tcps://: accept any server certificate (no authentication of
    /// the robot; trusted networks only).
    #[arg(long)]
    tls_accept_any: bool,
    /// With tcps://: the name the certificate must carry, when not the URL's host.
    #[arg(long, value_name = "NAME")]
    tls_server_name: Option<String>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the registered services.
    Services,
    /// Show a service's methods and signatures.
    Info {
        /// Service name.
        service: String,
    },
    /// Call `Service.method` with JSON arguments (a JSON array).
    Call {
        /// `Service.method`.
        target: String,
        /// JSON array of arguments (default: none).
        #[arg(default_value = "[]")]
        args: String,
    },
}

/// println! that does not panic when stdout is closed (`qicli ... | head`).
macro_rules! out {
    ($($t:tt)*) => {{
        let _ = writeln!(std::io::stdout().lock(), $($t)*);
    }};
}

fn run(args: Args) -> Result<(), String> {
    let config = ClientConfig {
        call_timeout_s: args.timeout,
        user: args.user,
        token: args.token,
        tls: match (args.tls_ca, args.tls_accept_any) {
            (Some(file), _) => TlsVerification::TrustPem(file),
            (None, true) => TlsVerification::AcceptAny,
            (None, false) => TlsVerification::WebPkiRoots,
        },
        tls_server_name: args.tls_server_name,
        ..ClientConfig::default()
    };
    let session = Session::connect(&args.url, config).map_err(|e| e.to_string())?;
    match args.command {
        Command::Services => {
            let mut services = session.services().map_err(|e| e.to_string())?;
            services.sort_by_key(|s| s.service_id);
            for s in services {
                out!("{:>4} {}", s.service_id, s.name);
            }
        }
        Command::Info { service } => {
            let proxy = session.service(&service).map_err(|e| e.to_string())?;
            let meta = proxy.meta().map_err(|e| e.to_string())?;
            out!("{service}");
            for m in meta.methods.iter().filter(|m| m.uid >= 100) {
                out!(
                    "  {:>4} {} {}{}",
                    m.uid,
                    m.return_signature,
                    m.name,
                    m.parameters_signature
                );
            }
            for s in &meta.signals {
                out!("  {:>4} signal {} {}", s.uid, s.name, s.signature);
            }
        }
        Command::Call { target, args } => {
            let (service, method) = target
                .split_once('.')
                .ok_or_else(|| format!("expected Service.method, got {target:?}"))?;
            let json: serde_json::Value = serde_json::from_str(&args)
                .map_err(|e| format!("arguments are not JSON ({e}): {args}"))?;
            let proxy = session.service(service).map_err(|e| e.to_string())?;
            let reply = proxy
                .call_json(
                    method,
                    &json,
                    Duration::from_secs_f64(args_timeout(&session)),
                )
                .map_err(|e| match e {
                    QiError::Remote { message, .. } => format!("{target}: {message}"),
                    e => e.to_string(),
                })?;
            out!("{reply}");
        }
    }
    Ok(())
}

fn args_timeout(session: &Session) -> f64 {
    let t = session.config().call_timeout_s;
    if t.is_finite() && t > 0.0 {
        t
    } else {
        10.0
    }
}

fn main() -> ExitCode {
    match run(Args::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("qicli: {msg}");
            ExitCode::FAILURE
        }
    }
}
