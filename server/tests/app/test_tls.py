"""`moladis serve --tls` (the local CA and server certificate) and MOLADIS_TRUSTED_PROXIES.

The tests talk to loopback addresses only; the LAN addresses are read from the certificate and
compared with what `ip` (iproute2) lists for this machine, a source independent of the code."""

from __future__ import annotations

import datetime as dt
import ipaddress
import json
import os
import shutil
import socket
import ssl
import subprocess
import sys
import time

import httpx
import pytest
from cryptography import x509

from moladis.app import pgcluster as pg
from moladis.app import tls
from moladis.app.core.config import SettingsError, get_settings

MOLADIS = [sys.executable, "-m", "moladis.cli"]


def _env(tmp_path, **extra) -> dict:  # noqa: ANN001, ANN003
    env = {k: v for k, v in os.environ.items() if not k.startswith("MOLADIS_")}
    env.update({"MOLADIS_DATA_DIR": str(tmp_path / "data"), "MOLADIS_WEB_DIST": str(tmp_path / "no-dist"), **extra})
    return env


class Served:
    def __init__(self, tmp_path, *args: str, **env: str) -> None:  # noqa: ANN001
        self.port = pg.free_port()
        self.log = tmp_path / f"serve-{self.port}.log"
        self._out = open(self.log, "w")  # noqa: SIM115 - closed in stop()
        self.proc = subprocess.Popen([*MOLADIS, "serve", "--port", str(self.port), *args], env=_env(tmp_path, **env),
                                     cwd=tmp_path, stdout=self._out, stderr=subprocess.STDOUT, text=True)

    def wait(self, base: str, verify: ssl.SSLContext | bool = True, timeout_s: float = 60.0) -> dict:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise AssertionError(f"serve exited with {self.proc.returncode}: {self.log.read_text()}")
            try:
                res = httpx.get(f"{base}/api/health", verify=verify, timeout=2)
                if res.status_code == 200:
                    return res.json()
            except httpx.TransportError:
                pass
            time.sleep(0.2)
        raise AssertionError(f"no /api/health within {timeout_s} s: {self.log.read_text()}")

    def output(self) -> str:
        self._out.flush()
        return self.log.read_text()

    def stop(self) -> None:
        self.proc.terminate()
        self.proc.wait(timeout=20)
        self._out.close()


def _machine_addresses() -> set[ipaddress.IPv4Address | ipaddress.IPv6Address]:
    """Global-scope addresses as iproute2 lists them."""
    listing = json.loads(subprocess.run(["ip", "-j", "addr"], capture_output=True, text=True, check=True).stdout)
    out = set()
    for interface in listing:
        for a in interface.get("addr_info", []):
            if a.get("scope") == "global":
                out.add(ipaddress.ip_address(a["local"]))
    return out


def test_serve_tls_answers_health_verified_with_its_ca_and_names_the_lan_addresses(tmp_path):
    served = Served(tmp_path, "--tls", "--host", "127.0.0.1")
    try:
        ca_file = tmp_path / "data" / "tls" / "ca.pem"
        deadline = time.monotonic() + 60
        while not ca_file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        context = ssl.create_default_context(cafile=str(ca_file))  # only this CA, hostname checked
        body = served.wait(f"https://127.0.0.1:{served.port}", verify=context)
        assert body["status"] == "ok"
        # By name too (localhost is in the certificate), and the CA is downloadable for the phone.
        ca_download = httpx.get(f"https://localhost:{served.port}/moladis-ca.pem", verify=context)
        assert ca_download.status_code == 200 and ca_download.content == ca_file.read_bytes()
        assert ca_download.headers["content-type"] == "application/x-x509-ca-cert"
        # Without the CA, the default trust store refuses the certificate: it really is checked.
        with pytest.raises(httpx.ConnectError, match="CERTIFICATE_VERIFY_FAILED"):
            httpx.get(f"https://127.0.0.1:{served.port}/api/health", verify=ssl.create_default_context())
        out = served.output()
        assert f"MOLADIS on https://127.0.0.1:{served.port}" in out
        assert "Listening on 127.0.0.1 only: a phone cannot reach it" in out
    finally:
        served.stop()

    leaf, ca_in_chain = x509.load_pem_x509_certificates((tmp_path / "data" / "tls" / "server.pem").read_bytes())
    ca = x509.load_pem_x509_certificate(ca_file.read_bytes())
    assert ca_in_chain == ca
    leaf.verify_directly_issued_by(ca)
    names, addresses = tls.subject_alt_names(leaf)
    assert {socket.gethostname(), "localhost"} <= set(names)
    assert {ipaddress.ip_address("127.0.0.1"), ipaddress.ip_address("::1")} <= set(addresses)
    assert shutil.which("ip"), "the `ip` tool is missing: apt-get install iproute2 (scripts/install-system-packages.sh)"
    lan = {a for a in _machine_addresses() if not a.is_link_local}
    assert lan, "this machine lists no global address: the LAN check would prove nothing"
    assert lan <= set(addresses), f"certificate lacks LAN addresses {lan - set(addresses)}"
    constraints = ca.extensions.get_extension_for_class(x509.BasicConstraints).value
    assert constraints.ca  # Android installs only a CA certificate as a CA
    assert leaf.not_valid_after_utc - leaf.not_valid_before_utc <= dt.timedelta(days=398)
    for key in ("server-key.pem", "ca-key.pem"):
        assert (tmp_path / "data" / "tls" / key).stat().st_mode & 0o777 == 0o600, key


def test_certificates_are_reused_and_reissued_by_the_same_ca_when_an_address_is_new(tmp_path):
    lan = [ipaddress.ip_address("192.168.7.20")]
    first = tls.ensure_certificates(tmp_path, names=["field-laptop"], addresses=lan)
    ca_pem, leaf_pem, key_pem = first.ca.read_bytes(), first.cert.read_bytes(), first.key.read_bytes()
    again = tls.ensure_certificates(tmp_path, names=["field-laptop"], addresses=lan)
    assert (again.ca.read_bytes(), again.cert.read_bytes(), again.key.read_bytes()) == (ca_pem, leaf_pem, key_pem)
    # A new Wi-Fi, a new address: a new leaf from the same CA, so the phone needs nothing new.
    moved = tls.ensure_certificates(tmp_path, names=["field-laptop"], addresses=[ipaddress.ip_address("10.1.2.3")])
    assert moved.ca.read_bytes() == ca_pem and moved.cert.read_bytes() != leaf_pem
    leaf = x509.load_pem_x509_certificates(moved.cert.read_bytes())[0]
    leaf.verify_directly_issued_by(x509.load_pem_x509_certificate(ca_pem))
    assert ipaddress.ip_address("10.1.2.3") in tls.subject_alt_names(leaf)[1]
    moved_pem = moved.cert.read_bytes()
    # Near its end, the leaf is renewed on the next start.
    later = dt.datetime.now(dt.UTC) + dt.timedelta(days=tls.SERVER_DAYS - 10)
    renewed = tls.ensure_certificates(tmp_path, names=["field-laptop"], addresses=[ipaddress.ip_address("10.1.2.3")],
                                      now=later)
    assert renewed.cert.read_bytes() != moved_pem and renewed.ca.read_bytes() == ca_pem
    # A key file left readable by others is narrowed back to 0600 when it is reused.
    os.chmod(renewed.key, 0o644)
    tls.ensure_certificates(tmp_path, names=["field-laptop"], addresses=[ipaddress.ip_address("10.1.2.3")], now=later)
    assert renewed.key.stat().st_mode & 0o777 == 0o600


def test_field_instructions_give_the_phone_url_qr_and_android_steps(tmp_path):
    files = tls.ensure_certificates(tmp_path, names=["field-laptop"], addresses=[])
    text = tls.field_instructions(files, "192.168.7.20", 8443)
    assert "open in Chrome:  https://192.168.7.20:8443/" in text
    assert "https://192.168.7.20:8443/moladis-ca.pem" in text
    assert "Install a certificate > CA certificate" in text
    assert tls.ca_fingerprint(files) in text
    assert "\u2588" in text  # the QR code's full blocks
    assert tls.phone_url("127.0.0.1", 8443) is None


def test_trusted_proxies_setting_is_checked():
    env = {"MOLADIS_TRUSTED_PROXIES": "172.30.58.2, 10.0.0.0/8"}
    assert get_settings(env).trusted_proxies == ("172.30.58.2", "10.0.0.0/8")
    assert get_settings({}).trusted_proxies == ()
    with pytest.raises(SettingsError, match=r"MOLADIS_TRUSTED_PROXIES must list IP addresses or networks .* got 'caddy'"):
        get_settings({"MOLADIS_TRUSTED_PROXIES": "caddy"})


@pytest.mark.parametrize("trusted", [False, True])
def test_forwarded_for_is_believed_only_from_a_trusted_proxy(tmp_path, trusted):
    """What uvicorn resolves as the client (its access log; the login limiter reads the same
    request.client.host) for a request that claims another address in X-Forwarded-For."""
    env = {"MOLADIS_TRUSTED_PROXIES": "127.0.0.1"} if trusted else {}
    served = Served(tmp_path, "--host", "127.0.0.1", "--log-level", "info", **env)
    try:
        served.wait(f"http://127.0.0.1:{served.port}")
        res = httpx.post(f"http://127.0.0.1:{served.port}/api/auth/token", headers={"X-Forwarded-For": "203.0.113.9"},
                         data={"username": "nobody@example.org", "password": "wrong-password", "grant_type": "password"})
        assert res.status_code == 401
        time.sleep(0.3)
        line = next(ln for ln in served.output().splitlines() if "POST /api/auth/token" in ln)
    finally:
        served.stop()
    if trusted:
        assert "203.0.113.9:" in line, line
    else:
        assert "127.0.0.1:" in line and "203.0.113.9" not in line, line
