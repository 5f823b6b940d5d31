//! TLS under a qi connection (`tcps://`, NAOqi 2.9), feature `tls`: rustls
//! with the *ring* provider (builds with a C compiler only: no cmake, no nasm).
//!
//! The handshake runs to completion inside [`open`], bounded by the connect
//! timeout. Afterwards one `rustls::ClientConnection` is shared by the
//! connection's reader thread and its writers behind a mutex that is never
//! held while blocking on the socket for incoming bytes: the reader thread
//! reads raw TLS records from its own clone of the socket, then feeds them
//! to rustls under the lock; writers encrypt and send under the lock.

use super::error::QiError;
use super::transport::{Endpoint, Streams, TlsVerification};
use rustls::client::danger::{HandshakeSignatureValid, ServerCertVerified, ServerCertVerifier};
use rustls::client::WebPkiServerVerifier;
use rustls::crypto::{CryptoProvider, WebPkiSupportedAlgorithms};
use rustls::pki_types::pem::PemObject;
use rustls::pki_types::{CertificateDer, ServerName, UnixTime};
use rustls::{ClientConnection, DigitallySignedStruct, RootCertStore, SignatureScheme};
use std::io::{self, Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

/// Size of one raw read from the socket: a whole TLS record (16 KiB of
/// plaintext plus its header and tag) fits.
const RAW_CHUNK: usize = 18 * 1024;

fn lock(m: &Mutex<ClientConnection>) -> MutexGuard<'_, ClientConnection> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

/// rustls' *ring* provider. rustls 0.23.48 marks it deprecated because it
/// lacks post-quantum key exchange; it is used anyway because it builds with
/// a C compiler alone (aws-lc-rs may need cmake and nasm), and NAOqi's
/// OpenSSL offers no post-quantum group to negotiate.
#[allow(deprecated)]
fn provider() -> Arc<CryptoProvider> {
    Arc::new(rustls::crypto::ring::default_provider())
}

fn tls_err(ep: &Endpoint, reason: impl Into<String>) -> QiError {
    QiError::Tls {
        url: ep.to_string(),
        reason: reason.into(),
    }
}

/// Reads every certificate of a PEM file.
fn read_pem(ep: &Endpoint, path: &Path) -> Result<Vec<CertificateDer<'static>>, QiError> {
    let certs: Result<Vec<_>, _> = CertificateDer::pem_file_iter(path)
        .map_err(|e| {
            tls_err(
                ep,
                format!("cannot read the PEM file {}: {e}", path.display()),
            )
        })?
        .collect();
    let certs = certs.map_err(|e| {
        tls_err(
            ep,
            format!("the PEM file {} is malformed: {e}", path.display()),
        )
    })?;
    if certs.is_empty() {
        return Err(tls_err(
            ep,
            format!(
                "the PEM file {} holds no `BEGIN CERTIFICATE` block",
                path.display()
            ),
        ));
    }
    Ok(certs)
}

/// [`TlsVerification::TrustPem`]: a server certificate identical to one of
/// the file's is accepted as it is (a pinned self-signed certificate);
/// any other must chain to one of them, with the host name checked.
#[derive(Debug)]
struct PinnedOrCa {
    pinned: Vec<CertificateDer<'static>>,
    ca: Arc<WebPkiServerVerifier>,
}

impl ServerCertVerifier for PinnedOrCa {
    fn verify_server_cert(
        &self,
        end_entity: &CertificateDer<'_>,
        intermediates: &[CertificateDer<'_>],
        server_name: &ServerName<'_>,
        ocsp_response: &[u8],
        now: UnixTime,
    ) -> Result<ServerCertVerified, rustls::Error> {
        if self
            .pinned
            .iter()
            .any(|p| p.as_ref() == end_entity.as_ref())
        {
            return Ok(ServerCertVerified::assertion());
        }
        self.ca
            .verify_server_cert(end_entity, intermediates, server_name, ocsp_response, now)
    }

    fn verify_tls12_signature(
        &self,
        message: &[u8],
        cert: &CertificateDer<'_>,
        dss: &DigitallySignedStruct,
    ) -> Result<HandshakeSignatureValid, rustls::Error> {
        self.ca.verify_tls12_signature(message, cert, dss)
    }

    fn verify_tls13_signature(
        &self,
        message: &[u8],
        cert: &CertificateDer<'_>,
        dss: &DigitallySignedStruct,
    ) -> Result<HandshakeSignatureValid, rustls::Error> {
        self.ca.verify_tls13_signature(message, cert, dss)
    }

    fn supported_verify_schemes(&self) -> Vec<SignatureScheme> {
        self.ca.supported_verify_schemes()
    }
}

/// [`TlsVerification::AcceptAny`]: no check of the certificate itself; the
/// handshake signatures are still verified against the certificate's key.
#[derive(Debug)]
struct AcceptAny {
    algorithms: WebPkiSupportedAlgorithms,
}

impl ServerCertVerifier for AcceptAny {
    fn verify_server_cert(
        &self,
        _end_entity: &CertificateDer<'_>,
        _intermediates: &[CertificateDer<'_>],
        _server_name: &ServerName<'_>,
        _ocsp_response: &[u8],
        _now: UnixTime,
    ) -> Result<ServerCertVerified, rustls::Error> {
        Ok(ServerCertVerified::assertion())
    }

    fn verify_tls12_signature(
        &self,
        message: &[u8],
        cert: &CertificateDer<'_>,
        dss: &DigitallySignedStruct,
    ) -> Result<HandshakeSignatureValid, rustls::Error> {
        rustls::crypto::verify_tls12_signature(message, cert, dss, &self.algorithms)
    }

    fn verify_tls13_signature(
        &self,
        message: &[u8],
        cert: &CertificateDer<'_>,
        dss: &DigitallySignedStruct,
    ) -> Result<HandshakeSignatureValid, rustls::Error> {
        rustls::crypto::verify_tls13_signature(message, cert, dss, &self.algorithms)
    }

    fn supported_verify_schemes(&self) -> Vec<SignatureScheme> {
        self.algorithms.supported_schemes()
    }
}

fn client_config(
    ep: &Endpoint,
    verification: &TlsVerification,
) -> Result<rustls::ClientConfig, QiError> {
    let provider = provider();
    let builder = rustls::ClientConfig::builder_with_provider(provider.clone())
        .with_safe_default_protocol_versions()
        .map_err(|e| tls_err(ep, format!("no TLS protocol version available: {e}")))?;
    let config = match verification {
        TlsVerification::WebPkiRoots => {
            let roots = RootCertStore {
                roots: webpki_roots::TLS_SERVER_ROOTS.to_vec(),
            };
            builder.with_root_certificates(roots).with_no_client_auth()
        }
        TlsVerification::TrustPem(path) => {
            let pinned = read_pem(ep, path)?;
            let mut roots = RootCertStore::empty();
            for (k, c) in pinned.iter().enumerate() {
                roots.add(c.clone()).map_err(|e| {
                    tls_err(
                        ep,
                        format!(
                            "certificate {} of {} cannot be used as a trust anchor: {e}",
                            k + 1,
                            path.display()
                        ),
                    )
                })?;
            }
            let ca = WebPkiServerVerifier::builder_with_provider(Arc::new(roots), provider)
                .build()
                .map_err(|e| tls_err(ep, format!("cannot build the verifier: {e}")))?;
            builder
                .dangerous()
                .with_custom_certificate_verifier(Arc::new(PinnedOrCa { pinned, ca }))
                .with_no_client_auth()
        }
        TlsVerification::AcceptAny => builder
            .dangerous()
            .with_custom_certificate_verifier(Arc::new(AcceptAny {
                algorithms: provider.signature_verification_algorithms,
            }))
            .with_no_client_auth(),
    };
    Ok(config)
}

/// Turns a handshake failure into an error that says what to do.
fn handshake_error(ep: &Endpoint, e: io::Error, timeout: Duration) -> QiError {
    if matches!(
        e.kind(),
        io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
    ) {
        return tls_err(
            ep,
            format!(
                "no TLS handshake within {:.1} s: is port {} a tcps:// endpoint? (NAOqi 2.9 \
                 serves TLS on 9503, plain tcp:// on 9559)",
                timeout.as_secs_f64(),
                ep.port
            ),
        );
    }
    let inner = e
        .get_ref()
        .and_then(|i| i.downcast_ref::<rustls::Error>())
        .cloned();
    match inner {
        Some(r @ rustls::Error::InvalidCertificate(_)) => tls_err(
            ep,
            format!(
                "the server certificate was refused ({r}); a NAO ships a self-signed \
                 certificate: trust it with TlsVerification::TrustPem(file) (save it with \
                 `openssl s_client -connect {}:{} -showcerts`), or accept any certificate \
                 with TlsVerification::AcceptAny (qicli / nao_real: --tls-ca FILE or \
                 --tls-accept-any)",
                ep.host, ep.port
            ),
        ),
        Some(r) => tls_err(
            ep,
            format!("TLS handshake failed: {r} (is this a tcps:// endpoint?)"),
        ),
        None if e.kind() == io::ErrorKind::UnexpectedEof => tls_err(
            ep,
            "the peer closed the connection during the TLS handshake (is this a tcps:// \
             endpoint? NAOqi 2.9 serves TLS on 9503, plain tcp:// on 9559)",
        ),
        None => tls_err(ep, format!("TLS handshake failed: {e}")),
    }
}

/// Runs the TLS handshake on `socket` and returns the encrypted streams.
pub(crate) fn open(
    ep: &Endpoint,
    mut socket: TcpStream,
    verification: &TlsVerification,
    server_name: Option<&str>,
    timeout: Duration,
) -> Result<Streams, QiError> {
    let config = client_config(ep, verification)?;
    let name_text = server_name.unwrap_or(&ep.host).to_string();
    let name = ServerName::try_from(name_text.clone()).map_err(|_| {
        tls_err(
            ep,
            format!("{name_text:?} is neither a DNS name nor an IP address to check the certificate against"),
        )
    })?;
    let mut conn = ClientConnection::new(Arc::new(config), name)
        .map_err(|e| tls_err(ep, format!("cannot start the TLS session: {e}")))?;
    let io_err = |context: &str, source| QiError::Io {
        context: format!("{context} {ep}"),
        source,
    };
    socket
        .set_read_timeout(Some(timeout))
        .and_then(|_| socket.set_write_timeout(Some(timeout)))
        .map_err(|e| io_err("setting the handshake timeout of", e))?;
    while conn.is_handshaking() {
        conn.complete_io(&mut socket)
            .map_err(|e| handshake_error(ep, e, timeout))?;
    }
    while conn.wants_write() {
        conn.write_tls(&mut socket)
            .map_err(|e| handshake_error(ep, e, timeout))?;
    }
    socket
        .set_read_timeout(None)
        .and_then(|_| socket.set_write_timeout(None))
        .map_err(|e| io_err("clearing the handshake timeout of", e))?;
    let shared = Arc::new(Mutex::new(conn));
    let clone = || {
        socket
            .try_clone()
            .map_err(|e| io_err("cloning the socket to", e))
    };
    let reader = TlsReader {
        conn: shared.clone(),
        socket: clone()?,
        raw: vec![0; RAW_CHUNK],
        plain: Vec::new(),
        pos: 0,
        eof: false,
    };
    let writer = TlsWriter {
        conn: shared,
        socket: clone()?,
    };
    Ok(Streams {
        reader: Box::new(reader),
        writer: Box::new(writer),
        socket,
    })
}

/// The plaintext side of the connection's reader thread.
struct TlsReader {
    conn: Arc<Mutex<ClientConnection>>,
    socket: TcpStream,
    /// One raw read from the socket.
    raw: Vec<u8>,
    /// Decrypted bytes not yet handed out, from `pos`.
    plain: Vec<u8>,
    pos: usize,
    /// The peer closed (close_notify or end of stream).
    eof: bool,
}

impl TlsReader {
    /// Feeds `n` raw bytes to rustls and moves the plaintext into `plain`.
    fn feed(&mut self, n: usize) -> io::Result<()> {
        let mut conn = lock(&self.conn);
        let mut rest = &self.raw[..n];
        let mut chunk = [0u8; 4096];
        loop {
            if !rest.is_empty() {
                conn.read_tls(&mut rest)?;
            } else if n == 0 {
                // end of stream: rustls learns it from an empty read
                conn.read_tls(&mut rest)?;
            }
            let state = conn
                .process_new_packets()
                .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e))?;
            // TLS alerts or key-update answers rustls wants to send
            while conn.wants_write() {
                conn.write_tls(&mut self.socket)?;
            }
            if state.plaintext_bytes_to_read() > 0 {
                loop {
                    match conn.reader().read(&mut chunk) {
                        Ok(0) => break,
                        Ok(k) => self.plain.extend_from_slice(&chunk[..k]),
                        Err(e) if e.kind() == io::ErrorKind::WouldBlock => break,
                        Err(e) => return Err(e),
                    }
                }
            }
            if state.peer_has_closed() || n == 0 {
                self.eof = true;
            }
            if rest.is_empty() {
                return Ok(());
            }
        }
    }
}

impl Read for TlsReader {
    fn read(&mut self, out: &mut [u8]) -> io::Result<usize> {
        loop {
            if self.pos < self.plain.len() {
                let k = out.len().min(self.plain.len() - self.pos);
                out[..k].copy_from_slice(&self.plain[self.pos..self.pos + k]);
                self.pos += k;
                if self.pos == self.plain.len() {
                    self.plain.clear();
                    self.pos = 0;
                }
                return Ok(k);
            }
            if self.eof || out.is_empty() {
                return Ok(0);
            }
            // blocks without holding the lock, so writers go on meanwhile
            let n = self.socket.read(&mut self.raw)?;
            self.feed(n)?;
        }
    }
}

/// The plaintext side of the connection's writers.
struct TlsWriter {
    conn: Arc<Mutex<ClientConnection>>,
    socket: TcpStream,
}

impl Write for TlsWriter {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let mut conn = lock(&self.conn);
        let n = conn.writer().write(buf)?;
        while conn.wants_write() {
            conn.write_tls(&mut self.socket)?;
        }
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        let mut conn = lock(&self.conn);
        conn.writer().flush()?;
        while conn.wants_write() {
            conn.write_tls(&mut self.socket)?;
        }
        self.socket.flush()
    }
}
