# MOLADIS: PostgreSQL and the server. Secrets come from the environment and have no defaults:
#   MOLADIS_DB_PASSWORD=... MOLADIS_SECRET_KEY=... docker compose up --build
# (use URL-safe characters in MOLADIS_DB_PASSWORD: it is part of the database URL).
# The server is stateless, so `MOLADIS_WORKERS` (or more server replicas) share one PostgreSQL;
# `moladis serve` runs the Alembic migrations once before its workers start.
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
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U moladis -d moladis"]
      interval: 5s
      timeout: 3s
      retries: 20
    restart: unless-stopped

  server:
    build:
      context: .
      dockerfile: server/Dockerfile
    depends_on:
      db:
        condition: service_healthy
    environment:
      MOLADIS_DATABASE_URL: postgresql+psycopg://moladis:${MOLADIS_DB_PASSWORD:?set MOLADIS_DB_PASSWORD}@db:5432/moladis
      MOLADIS_SECRET_KEY: ${MOLADIS_SECRET_KEY:?set MOLADIS_SECRET_KEY (32 or more random characters)}
      MOLADIS_WORKERS: ${MOLADIS_WORKERS:-4}
      MOLADIS_CORS_ORIGINS: ${MOLADIS_CORS_ORIGINS:-}
      MOLADIS_MAX_UPLOAD_BYTES: ${MOLADIS_MAX_UPLOAD_BYTES:-4194304}
    command: ["moladis", "serve", "--host", "0.0.0.0", "--port", "8000"]
    ports:
      - "8000:8000"
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/api/health', timeout=3)"]
      interval: 10s
      timeout: 5s
      retries: 6
      start_period: 20s
    restart: unless-stopped

volumes:
  pgdata:
