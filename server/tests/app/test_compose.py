"""docker-compose.yml and server/Dockerfile: no Docker engine here, so check their structure and
that every setting they pass is one the server reads."""

from __future__ import annotations

import inspect
import ipaddress
import os
import re
import shutil
import subprocess

import pytest
import yaml

from moladis.app.core import config
from moladis.app.media import config as media_config

from .helpers import REPO_ROOT

SECRET_NAMES = ("MOLADIS_SECRET_KEY", "MOLADIS_DB_PASSWORD", "MOLADIS_DOMAIN", "MOLADIS_OBJECTS_PASSWORD")
SERVER_ENV_NAMES = set(config.ENV_NAMES) | set(media_config.MEDIA_ENV_NAMES)


@pytest.fixture(scope="module")
def compose() -> dict:
    path = REPO_ROOT / "docker-compose.yml"
    assert path.is_file(), f"missing {path}"
    return yaml.safe_load(path.read_text())


def test_env_names_list_is_what_the_settings_read():
    source = inspect.getsource(config.get_settings)
    for name in config.ENV_NAMES:
        assert f'"{name}"' in source, f"{name} is listed but get_settings does not read it"
    read = set(re.findall(r'"(MOLADIS_[A-Z_]+)"', source))
    assert read == set(config.ENV_NAMES)


def test_services_healthchecks_and_start_order(compose):
    services = compose["services"]
    assert set(services) == {"db", "objects", "objects-init", "server", "proxy"}
    assert services["db"]["image"].startswith("postgres:")
    for name in ("db", "server"):
        assert services[name]["healthcheck"]["test"], name
    assert services["server"]["depends_on"]["db"]["condition"] == "service_healthy"
    assert services["server"]["build"]["dockerfile"] == "server/Dockerfile"
    # `moladis serve` runs the migrations before the workers start.
    assert services["server"]["command"][:2] == ["moladis", "serve"]
    assert "/api/health" in " ".join(services["server"]["healthcheck"]["test"])


def test_server_environment_matches_the_settings(compose):
    env = compose["services"]["server"]["environment"]
    assert set(env) <= SERVER_ENV_NAMES, set(env) - SERVER_ENV_NAMES
    assert {"MOLADIS_DATABASE_URL", "MOLADIS_SECRET_KEY"} <= set(env)
    url = env["MOLADIS_DATABASE_URL"]
    assert url.startswith("postgresql+psycopg://moladis:") and url.endswith("@db:5432/moladis")
    db_env = compose["services"]["db"]["environment"]
    assert url.rsplit("/", 1)[1] == db_env["POSTGRES_DB"] and f"//{db_env['POSTGRES_USER']}:" in url


def _all_values(compose: dict) -> list[str]:
    out = []
    for service in compose["services"].values():
        out.extend(str(v) for v in service.get("environment", {}).values())
    return out


def test_secrets_come_from_the_environment_without_defaults(compose):
    values = _all_values(compose)
    for name in SECRET_NAMES:
        uses = [v for v in values if name in v]
        assert uses, f"{name} is not used"
        for v in uses:
            assert f"${{{name}:?" in v, f"{name} must be required (${{{name}:?...}}), got {v!r}"
            assert f"${{{name}:-" not in v and f"${{{name}-" not in v, f"{name} has a default in {v!r}"
    assert compose["services"]["proxy"]["environment"]["MOLADIS_DOMAIN"].startswith("${MOLADIS_DOMAIN:?")
    db_pw = compose["services"]["db"]["environment"]["POSTGRES_PASSWORD"]
    assert db_pw.startswith("${MOLADIS_DB_PASSWORD:?")
    assert compose["services"]["server"]["environment"]["MOLADIS_SECRET_KEY"].startswith("${MOLADIS_SECRET_KEY:?")


def test_dockerfile_serves_with_known_settings():
    text = (REPO_ROOT / "server" / "Dockerfile").read_text()
    assert 'CMD ["moladis", "serve", "--host", "0.0.0.0", "--port", "8000"]' in text
    env_names = set(re.findall(r"\b(MOLADIS_[A-Z_]+)=", text))
    assert env_names and env_names <= set(config.ENV_NAMES)
    assert "MOLADIS_SECRET_KEY" not in text  # never baked into an image
    assert "/api/health" in text


def test_server_port_is_the_same_in_command_healthcheck_and_proxy(compose):
    server = compose["services"]["server"]
    command = server["command"]
    port = command[command.index("--port") + 1]
    assert command[command.index("--host") + 1] == "0.0.0.0"  # reachable from the proxy's network
    assert f"127.0.0.1:{port}/api/health" in " ".join(server["healthcheck"]["test"])
    assert compose["services"]["proxy"]["environment"]["MOLADIS_UPSTREAM"] == f"server:{port}"


def test_only_the_proxy_publishes_ports_and_the_server_trusts_only_it(compose):
    services = compose["services"]
    assert all("ports" not in services[name] for name in ("server", "db", "objects", "objects-init"))
    assert sorted(str(p) for p in services["proxy"]["ports"]) == ["443:443", "443:443/udp", "80:80"]
    assert services["proxy"]["image"].startswith("caddy:")  # the official image
    proxy_address = services["proxy"]["networks"]["edge"]["ipv4_address"]
    trusted = services["server"]["environment"]["MOLADIS_TRUSTED_PROXIES"]
    assert trusted == proxy_address  # one address: nobody else on the network is believed
    subnet = ipaddress.ip_network(compose["networks"]["edge"]["ipam"]["config"][0]["subnet"])
    assert ipaddress.ip_address(proxy_address) in subnet
    assert ipaddress.ip_address(services["server"]["networks"]["edge"]["ipv4_address"]) in subnet
    assert services["db"]["networks"] == ["backend"] and compose["networks"]["backend"]["internal"] is True
    assert get_settings_trusted(trusted) == (trusted,)


def get_settings_trusted(value: str) -> tuple[str, ...]:
    return config.get_settings({"MOLADIS_TRUSTED_PROXIES": value, "MOLADIS_DATA_DIR": "/nonexistent-unused",
                                "MOLADIS_DATABASE_URL": "sqlite://",
                                "MOLADIS_SECRET_KEY": "x" * 32}).trusted_proxies


def test_caddyfile_has_hsts_compression_and_the_upstream(compose):
    proxy = compose["services"]["proxy"]
    mounts = {v.split(":")[1]: v.split(":")[0] for v in proxy["volumes"] if v.startswith("./")}
    assert mounts["/etc/caddy/Caddyfile"] == "./deploy/Caddyfile"
    assert mounts["/etc/caddy/moladis-site.caddy"] == "./deploy/moladis-site.caddy"
    caddyfile = (REPO_ROOT / "deploy" / "Caddyfile").read_text()
    assert re.search(r"^\{\$MOLADIS_DOMAIN\} \{\s+import moladis-site.caddy\s+\}", caddyfile, re.M)
    assert "tls internal" not in caddyfile  # public certificates, automatic
    site = (REPO_ROOT / "deploy" / "moladis-site.caddy").read_text()
    assert re.search(r'^header \{\s+defer\s+Strict-Transport-Security "max-age=31536000"\s+\}$', site, re.M)
    assert re.search(r"^encode zstd gzip$", site, re.M)
    assert re.search(r"^reverse_proxy \{\$MOLADIS_UPSTREAM\}( \{|$)", site, re.M)
    directives = [ln for ln in site.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    assert not any("trusted_proxies" in ln for ln in directives)  # a client's own X-Forwarded-For is never passed on


def test_caddy_accepts_the_caddyfile():
    caddy = shutil.which("caddy")
    assert caddy, "caddy is missing: apt-get install caddy (scripts/install-system-packages.sh)"
    env = {**os.environ, "MOLADIS_DOMAIN": "moladis.example.org", "MOLADIS_UPSTREAM": "server:8000"}
    done = subprocess.run([caddy, "validate", "--config", str(REPO_ROOT / "deploy" / "Caddyfile")],
                          capture_output=True, text=True, env=env, timeout=60)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "Valid configuration" in done.stdout + done.stderr


def test_media_env_names_list_is_what_media_settings_read():
    source = inspect.getsource(media_config.media_settings)
    read = set(re.findall(r'"(MOLADIS_[A-Z0-9_]+)"', source))
    assert read == set(media_config.MEDIA_ENV_NAMES)
    assert not read & set(config.ENV_NAMES)  # each name is read in one place


def test_the_server_keeps_videos_in_the_object_store_service(compose):
    services = compose["services"]
    env = services["server"]["environment"]
    assert services["objects"]["image"].startswith("minio/minio")
    assert services["objects"]["networks"] == ["backend"]  # not reachable from the internet
    assert "/data" in services["objects"]["command"] and any(v.endswith(":/data") for v in services["objects"]["volumes"])
    assert services["server"]["depends_on"]["objects-init"]["condition"] == "service_completed_successfully"
    init = " ".join(services["objects-init"]["entrypoint"])
    assert f"store/{env['MOLADIS_S3_BUCKET']}" in init and "http://objects:9000" in init
    assert env["MOLADIS_S3_ENDPOINT_URL"] == "http://objects:9000"
    assert env["MOLADIS_S3_ACCESS_KEY_ID"] == services["objects"]["environment"]["MINIO_ROOT_USER"]
    secret = services["objects"]["environment"]["MINIO_ROOT_PASSWORD"]
    assert env["MOLADIS_S3_SECRET_ACCESS_KEY"] == secret
    settings = media_config.media_settings({k: v for k, v in env.items() if k in media_config.MEDIA_ENV_NAMES
                                            and "${" not in v})
    assert settings.store == "s3" and settings.s3.bucket == "moladis-media" and settings.s3.endpoint_url == env["MOLADIS_S3_ENDPOINT_URL"]
