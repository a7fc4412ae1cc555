# MOLADIS on a public host: Caddy (HTTPS, automatic certificates for MOLADIS_DOMAIN, HSTS,
# compression) in front of the server, and PostgreSQL. Secrets come from the environment and have
# no defaults:
#   MOLADIS_DOMAIN=moladis.example.org MOLADIS_DB_PASSWORD=... MOLADIS_SECRET_KEY=... \
#   MOLADIS_OBJECTS_PASSWORD=... docker compose up --build
# (use URL-safe characters in MOLADIS_DB_PASSWORD: it is part of the database URL). The domain's
# DNS must point at this machine and ports 80/443 reach it, for the certificate.
# Only the proxy publishes ports: the server is reachable through it alone, and it believes
# X-Forwarded-For only from the proxy's fixed address (MOLADIS_TRUSTED_PROXIES), so the login
# limiter counts each real client, never the proxy, nor an address a client claims.
# The server is stateless, so `MOLADIS_WORKERS` (or more server replicas) share one PostgreSQL;
# `moladis serve` runs the Alembic migrations once before its workers start.
# Throw videos go to MinIO (an S3-compatible object store, `objects`) so that server replicas
# share them; `objects-init` creates the bucket once. Any S3 store works the same way: point
# MOLADIS_S3_ENDPOINT_URL (and the keys) at it.
name: moladis

services:
  db:
    image: postgres:15-bookworm
    environment:
      POSTGRES_DB: moladis
      POSTGRES_USER: moladis
      POSTGRES_PASSWORD: ${MOLADIS_DB_PASSWORD:?set MOLADIS_DB_PASSWORD}
    volumes:
      - pgdata:/var/lib/postgresql/data
    networks: [backend]
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U moladis -d moladis"]
      interval: 5s
      timeout: 3s
      retries: 20
    restart: unless-stopped

  objects:
    image: minio/minio:latest
    command: ["server", "/data"]
    environment:
      MINIO_ROOT_USER: moladis
      MINIO_ROOT_PASSWORD: ${MOLADIS_OBJECTS_PASSWORD:?set MOLADIS_OBJECTS_PASSWORD (8 or more characters)}
    volumes:
      - objectdata:/data
    networks: [backend]
    healthcheck:
      test: ["CMD", "mc", "ready", "local"]
      interval: 5s
      timeout: 3s
      retries: 20
    restart: unless-stopped

  objects-init:
    image: minio/mc:latest
    depends_on:
      objects:
        condition: service_healthy
    environment:
      MOLADIS_OBJECTS_PASSWORD: ${MOLADIS_OBJECTS_PASSWORD:?set MOLADIS_OBJECTS_PASSWORD (8 or more characters)}
    entrypoint: ["/bin/sh", "-c", "mc alias set store http://objects:9000 moladis \"$$MOLADIS_OBJECTS_PASSWORD\" && mc mb --ignore-existing store/moladis-media"]
    networks: [backend]

  server:
    build:
      context: .
      dockerfile: server/Dockerfile
    depends_on:
      db:
        condition: service_healthy
      objects-init:
        condition: service_completed_successfully
    environment:
      MOLADIS_DATABASE_URL: postgresql+psycopg://moladis:${MOLADIS_DB_PASSWORD:?set MOLADIS_DB_PASSWORD}@db:5432/moladis
      MOLADIS_SECRET_KEY: ${MOLADIS_SECRET_KEY:?set MOLADIS_SECRET_KEY (32 or more random characters)}
      MOLADIS_WORKERS: ${MOLADIS_WORKERS:-4}
      MOLADIS_CORS_ORIGINS: ${MOLADIS_CORS_ORIGINS:-}
      MOLADIS_MAX_UPLOAD_BYTES: ${MOLADIS_MAX_UPLOAD_BYTES:-4194304}
      MOLADIS_TRUSTED_PROXIES: 172.30.58.2
      MOLADIS_MEDIA_STORE: s3
      MOLADIS_S3_ENDPOINT_URL: http://objects:9000
      MOLADIS_S3_BUCKET: moladis-media
      MOLADIS_S3_ACCESS_KEY_ID: moladis
      MOLADIS_S3_SECRET_ACCESS_KEY: ${MOLADIS_OBJECTS_PASSWORD:?set MOLADIS_OBJECTS_PASSWORD (8 or more characters)}
      MOLADIS_MAX_VIDEO_BYTES: ${MOLADIS_MAX_VIDEO_BYTES:-33554432}
    command: ["moladis", "serve", "--host", "0.0.0.0", "--port", "8000"]
    expose: ["8000"]  # to the proxy on the edge network; no published port
    networks:
      backend: {}
      edge:
        ipv4_address: 172.30.58.3
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/api/health', timeout=3)"]
      interval: 10s
      timeout: 5s
      retries: 6
      start_period: 20s
    restart: unless-stopped

  proxy:
    image: caddy:2
    depends_on:
      server:
        condition: service_healthy
    environment:
      MOLADIS_DOMAIN: ${MOLADIS_DOMAIN:?set MOLADIS_DOMAIN (the public host name, e.g. moladis.example.org)}
      MOLADIS_UPSTREAM: server:8000
    ports:
      - "80:80"
      - "443:443"
      - "443:443/udp"  # HTTP/3
    volumes:
      - ./deploy/Caddyfile:/etc/caddy/Caddyfile:ro
      - ./deploy/moladis-site.caddy:/etc/caddy/moladis-site.caddy:ro
      - caddy_data:/data  # the certificates and the ACME account: keep them across restarts
      - caddy_config:/config
    networks:
      edge:
        ipv4_address: 172.30.58.2
    restart: unless-stopped

networks:
  # PostgreSQL and the server only; no way out to the internet.
  backend:
    internal: true
  # The proxy and the server, on fixed addresses so the server can name the one it trusts.
  edge:
    ipam:
      config:
        - subnet: 172.30.58.0/24

volumes:
  pgdata:
  objectdata:
  caddy_data:
  caddy_config:
