"""HTTPS at the field without a domain (`moladis serve --tls`).

Chrome gives a page Web Bluetooth only in a secure context, and the coach's phone reaches this
machine by its LAN address, so the server needs a certificate the phone trusts. On first use this
creates a certificate authority for this install and a server certificate for this machine's host
name and LAN addresses, signed by it, under `<data dir>/tls/`:

    ca.pem          the CA certificate: install it once on the phone (public)
    ca-key.pem      the CA's private key (0600): re-issues server.pem when the addresses change
    server.pem      the server certificate (leaf, then the CA)
    server-key.pem  its private key (0600)

Later runs reuse them; server.pem alone is re-issued, by the same CA, when it no longer names an
address this machine has or nears its end, so the phone keeps trusting it. Addresses are found
without sending any traffic: the host name's own resolution, each interface's IPv4 address
(SIOCGIFADDR), the kernel's IPv6 list, and the source address a UDP socket would use for the
default route (`connect` on UDP only picks a route).
"""

from __future__ import annotations

import datetime as dt
import fcntl
import ipaddress
import os
import socket
import struct
from dataclasses import dataclass
from pathlib import Path

from cryptography import x509
from cryptography.exceptions import InvalidSignature
from cryptography.hazmat.primitives import hashes, serialization
from cryptography.hazmat.primitives.asymmetric import ec
from cryptography.x509.oid import ExtendedKeyUsageOID, NameOID

IPAddress = ipaddress.IPv4Address | ipaddress.IPv6Address

CA_DAYS = 10 * 365
# Browsers cap publicly trusted leaves at 398 days; keep under it so no browser ever objects.
SERVER_DAYS = 397
RENEW_BEFORE = dt.timedelta(days=30)
CLOCK_SKEW = dt.timedelta(days=1)  # a phone's clock a little behind still accepts a new certificate
LOOPBACK_NAMES = ("localhost",)
LOOPBACK_ADDRESSES: tuple[IPAddress, ...] = (ipaddress.ip_address("127.0.0.1"), ipaddress.ip_address("::1"))
CA_DOWNLOAD_PATH = "/moladis-ca.pem"
SIOCGIFADDR = 0x8915  # linux/sockios.h
DOCUMENTATION_V4, DOCUMENTATION_V6 = "192.0.2.1", "2001:db8::1"  # RFC 5737 / 3849: never answered


@dataclass(frozen=True)
class TlsFiles:
    dir: Path

    @property
    def ca(self) -> Path:
        return self.dir / "ca.pem"

    @property
    def ca_key(self) -> Path:
        return self.dir / "ca-key.pem"

    @property
    def cert(self) -> Path:
        return self.dir / "server.pem"

    @property
    def key(self) -> Path:
        return self.dir / "server-key.pem"


# ------------------------------------------------------------------ this machine's names
def _usable(address: IPAddress) -> bool:
    """An address a phone on the same network could use (not loopback, link-local, ...)."""
    return not (address.is_loopback or address.is_link_local or address.is_unspecified or address.is_multicast)


def _interface_ipv4() -> list[IPAddress]:
    out: list[IPAddress] = []
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        for _index, name in socket.if_nameindex():
            try:
                packed = fcntl.ioctl(sock.fileno(), SIOCGIFADDR, struct.pack("256s", name.encode()[:15]))
            except OSError:
                continue  # an interface without an IPv4 address
            out.append(ipaddress.IPv4Address(packed[20:24]))
    return out


def _interface_ipv6() -> list[IPAddress]:
    try:
        lines = Path("/proc/net/if_inet6").read_text().splitlines()
    except OSError:
        return []
    return [ipaddress.IPv6Address(bytes.fromhex(line.split()[0])) for line in lines if line.strip()]


def _route_source(family: socket.AddressFamily, target: str) -> list[IPAddress]:
    """The address the kernel would send from towards `target`: UDP connect sends nothing."""
    try:
        with socket.socket(family, socket.SOCK_DGRAM) as sock:
            sock.connect((target, 9))
            return [ipaddress.ip_address(sock.getsockname()[0].split("%")[0])]
    except OSError:
        return []  # no route (an offline machine): fine


def _resolved(hostname: str) -> list[IPAddress]:
    try:
        infos = socket.getaddrinfo(hostname, None)
    except OSError:
        return []
    return [ipaddress.ip_address(str(info[4][0]).split("%")[0]) for info in infos]


def lan_addresses() -> list[IPAddress]:
    """This machine's LAN addresses, the default route's first (the one to show the phone)."""
    found = [
        *_route_source(socket.AF_INET, DOCUMENTATION_V4),
        *_resolved(socket.gethostname()),
        *_interface_ipv4(),
        *_route_source(socket.AF_INET6, DOCUMENTATION_V6),
        *_interface_ipv6(),
    ]
    out: list[IPAddress] = []
    for address in found:
        if _usable(address) and address not in out:
            out.append(address)
    return out


def host_names() -> list[str]:
    # Not socket.getfqdn(): it may ask a DNS server, and nothing here sends traffic.
    names = [n for n in (socket.gethostname(),) if n]
    return names + [n for n in LOOPBACK_NAMES if n not in names]


# ------------------------------------------------------------------ files
def _write(path: Path, data: bytes, *, private: bool) -> None:
    """Whole or not at all (a temporary file renamed over), keys readable by the owner only."""
    tmp = path.with_name(f".{path.name}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600 if private else 0o644)
    with os.fdopen(fd, "wb") as fh:
        fh.write(data)
    os.chmod(tmp, 0o600 if private else 0o644)  # O_CREAT's mode is masked by the umask
    os.replace(tmp, path)


def _key_pem(key: ec.EllipticCurvePrivateKey) -> bytes:
    return key.private_bytes(serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8,
                             serialization.NoEncryption())


def _load_key(path: Path) -> ec.EllipticCurvePrivateKey:
    key = serialization.load_pem_private_key(path.read_bytes(), password=None)
    if not isinstance(key, ec.EllipticCurvePrivateKey):
        raise ValueError(f"{path}: expected an EC private key, found {type(key).__name__}")
    if path.stat().st_mode & 0o077:
        os.chmod(path, 0o600)
    return key


def _new_ca(files: TlsFiles, now: dt.datetime) -> tuple[x509.Certificate, ec.EllipticCurvePrivateKey]:
    key = ec.generate_private_key(ec.SECP256R1())
    name = x509.Name([
        x509.NameAttribute(NameOID.ORGANIZATION_NAME, "MOLADIS"),
        x509.NameAttribute(NameOID.COMMON_NAME, f"MOLADIS local CA ({socket.gethostname()})"[:64]),
    ])
    public = key.public_key()
    cert = (
        x509.CertificateBuilder()
        .subject_name(name).issuer_name(name).public_key(public)
        .serial_number(x509.random_serial_number())
        .not_valid_before(now - CLOCK_SKEW).not_valid_after(now + dt.timedelta(days=CA_DAYS))
        .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
        .add_extension(x509.KeyUsage(digital_signature=True, key_cert_sign=True, crl_sign=True,
                                     content_commitment=False, key_encipherment=False, data_encipherment=False,
                                     key_agreement=False, encipher_only=False, decipher_only=False), critical=True)
        .add_extension(x509.SubjectKeyIdentifier.from_public_key(public), critical=False)
        .sign(key, hashes.SHA256())
    )
    _write(files.ca_key, _key_pem(key), private=True)
    _write(files.ca, cert.public_bytes(serialization.Encoding.PEM), private=False)
    return cert, key


def _new_server(files: TlsFiles, ca: x509.Certificate, ca_key: ec.EllipticCurvePrivateKey, names: list[str],
                addresses: list[IPAddress], now: dt.datetime) -> None:
    key = ec.generate_private_key(ec.SECP256R1())
    public = key.public_key()
    san = [x509.DNSName(n) for n in names] + [x509.IPAddress(a) for a in addresses]
    cert = (
        x509.CertificateBuilder()
        .subject_name(x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, names[0][:64])]))
        .issuer_name(ca.subject).public_key(public)
        .serial_number(x509.random_serial_number())
        .not_valid_before(now - CLOCK_SKEW).not_valid_after(now + dt.timedelta(days=SERVER_DAYS))
        .add_extension(x509.SubjectAlternativeName(san), critical=False)
        .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
        .add_extension(x509.KeyUsage(digital_signature=True, key_cert_sign=False, crl_sign=False,
                                     content_commitment=False, key_encipherment=False, data_encipherment=False,
                                     key_agreement=False, encipher_only=False, decipher_only=False), critical=True)
        .add_extension(x509.ExtendedKeyUsage([ExtendedKeyUsageOID.SERVER_AUTH]), critical=False)
        .add_extension(x509.SubjectKeyIdentifier.from_public_key(public), critical=False)
        .add_extension(x509.AuthorityKeyIdentifier.from_issuer_public_key(ca_key.public_key()), critical=False)
        .sign(ca_key, hashes.SHA256())
    )
    _write(files.key, _key_pem(key), private=True)
    chain = cert.public_bytes(serialization.Encoding.PEM) + ca.public_bytes(serialization.Encoding.PEM)
    _write(files.cert, chain, private=False)


def subject_alt_names(cert: x509.Certificate) -> tuple[list[str], list[IPAddress]]:
    san = cert.extensions.get_extension_for_class(x509.SubjectAlternativeName).value
    return list(san.get_values_for_type(x509.DNSName)), list(san.get_values_for_type(x509.IPAddress))


def _server_is_current(files: TlsFiles, ca: x509.Certificate, names: list[str], addresses: list[IPAddress],
                       now: dt.datetime) -> bool:
    if not (files.cert.is_file() and files.key.is_file()):
        return False
    try:
        cert = x509.load_pem_x509_certificates(files.cert.read_bytes())[0]
        key = _load_key(files.key)
        cert.verify_directly_issued_by(ca)  # a leaf of an older CA is re-issued
        have_names, have_addresses = subject_alt_names(cert)
    except (ValueError, TypeError, InvalidSignature, x509.ExtensionNotFound):
        return False
    return (
        cert.public_key() == key.public_key()
        and set(names) <= set(have_names)
        and set(addresses) <= set(have_addresses)
        and cert.not_valid_after_utc - RENEW_BEFORE > now
    )


def ensure_certificates(data_dir: Path, *, names: list[str] | None = None,
                        addresses: list[IPAddress] | None = None, now: dt.datetime | None = None) -> TlsFiles:
    """The CA and a server certificate naming `names` and `addresses` (default: this machine's),
    created on first use and reused while they still fit."""
    now = now or dt.datetime.now(dt.UTC)
    files = TlsFiles(Path(data_dir) / "tls")
    files.dir.mkdir(parents=True, exist_ok=True)
    os.chmod(files.dir, 0o700)
    names = names if names is not None else host_names()
    addresses = list(addresses if addresses is not None else lan_addresses())
    addresses += [a for a in LOOPBACK_ADDRESSES if a not in addresses]
    if files.ca.is_file() and files.ca_key.is_file():
        ca = x509.load_pem_x509_certificate(files.ca.read_bytes())
        ca_key = _load_key(files.ca_key)
        if ca.public_key() != ca_key.public_key() or ca.not_valid_after_utc - RENEW_BEFORE < now:
            ca, ca_key = _new_ca(files, now)
    else:
        ca, ca_key = _new_ca(files, now)
    if not _server_is_current(files, ca, names, addresses, now):
        _new_server(files, ca, ca_key, names, addresses, now)
    return files


def ca_fingerprint(files: TlsFiles) -> str:
    digest = x509.load_pem_x509_certificate(files.ca.read_bytes()).fingerprint(hashes.SHA256())
    return ":".join(f"{b:02X}" for b in digest)


# ------------------------------------------------------------------ what the coach reads
def url_host(address: IPAddress) -> str:
    return f"[{address}]" if address.version == 6 else str(address)


def phone_url(host: str, port: int) -> str | None:
    """The URL to open on the phone: this machine's LAN address when the server listens on all
    addresses, the listening address itself when that is a LAN address, else None."""
    if host in ("0.0.0.0", "::", ""):
        lan = [a for a in lan_addresses() if a.version == 4] or lan_addresses()
        return f"https://{url_host(lan[0])}:{port}/" if lan else None
    try:
        address = ipaddress.ip_address(host)
    except ValueError:
        return f"https://{host}:{port}/"
    return f"https://{url_host(address)}:{port}/" if _usable(address) else None


def qr_text(text: str) -> str:
    """A QR code of `text` drawn with block characters, for the terminal."""
    import io

    import segno

    out = io.StringIO()
    segno.make(text, error="m").terminal(out=out, compact=True)
    return out.getvalue().rstrip("\n")


def field_instructions(files: TlsFiles, host: str, port: int) -> str:
    url = phone_url(host, port)
    lines = [f"HTTPS with this install's own certificate authority: {files.ca}"]
    if url is None:
        lines += [
            f"Listening on {host} only: a phone cannot reach it. For the field run "
            f"`moladis serve --tls --host 0.0.0.0` (or `make run-tls`).",
        ]
        return "\n".join(lines)
    lines += [
        "",
        f"On the phone (same Wi-Fi as this machine), open in Chrome:  {url}",
        qr_text(url),
        "First time on this phone, trust this install's certificate authority (once):",
        f"  1. Get ca.pem onto the phone: open {url}{CA_DOWNLOAD_PATH[1:]} (Chrome warns once: Advanced >",
        f"     Proceed; it downloads the file), or copy {files.ca} over USB.",
        "  2. Android Settings > Security & privacy > More security settings > Encryption & credentials >",
        "     Install a certificate > CA certificate > Install anyway, and pick the downloaded ca.pem.",
        f"     Its SHA-256 fingerprint: {ca_fingerprint(files)}",
        f"  3. Open {url} again: no warning, a secure context, and the capture page has Bluetooth.",
    ]
    return "\n".join(lines)


# ------------------------------------------------------------------ serving
class CaDownload:
    """ASGI wrapper for `--tls`: GET /moladis-ca.pem answers the CA certificate (public by
    nature), so the phone can fetch it from the server it is about to trust."""

    def __init__(self, app, ca_path: Path) -> None:  # noqa: ANN001 - any ASGI app
        self.app = app
        self.ca_path = ca_path

    async def __call__(self, scope, receive, send) -> None:  # noqa: ANN001 - the ASGI triple
        if scope["type"] == "http" and scope["path"] == CA_DOWNLOAD_PATH and scope["method"] in ("GET", "HEAD"):
            body = self.ca_path.read_bytes()
            await send({"type": "http.response.start", "status": 200, "headers": [
                (b"content-type", b"application/x-x509-ca-cert"),
                (b"content-disposition", b'attachment; filename="moladis-ca.pem"'),
                (b"content-length", str(len(body)).encode()),
                (b"cache-control", b"no-store"),
            ]})
            await send({"type": "http.response.body", "body": body if scope["method"] == "GET" else b""})
            return
        await self.app(scope, receive, send)


def create_tls_app():  # noqa: ANN201 - uvicorn's factory for `moladis serve --tls`
    from moladis.app.core.config import get_settings
    from moladis.app.main import create_app

    settings = get_settings()
    return CaDownload(create_app(settings), TlsFiles(Path(settings.data_dir) / "tls").ca)
