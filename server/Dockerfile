# The MOLADIS server with the built web app. Build from the repository root:
#   docker build -f server/Dockerfile .
FROM node:20-bookworm-slim AS web
WORKDIR /src/web
COPY web/package.json web/package-lock.json ./
RUN npm ci --no-audit --no-fund
COPY web/ ./
RUN npx vite build

FROM python:3.11-slim-bookworm
WORKDIR /app
COPY requirements.lock ./
RUN pip install --no-cache-dir -r requirements.lock
COPY server/ ./server/
RUN pip install --no-cache-dir --no-deps ./server
COPY --from=web /src/web/dist /app/web/dist
# An installed (non-editable) package cannot find web/dist beside the checkout: say where it is.
ENV MOLADIS_WEB_DIST=/app/web/dist \
    MOLADIS_DATA_DIR=/app/data
RUN useradd --system --uid 10001 moladis && mkdir -p /app/data && chown moladis /app/data
USER moladis
EXPOSE 8000
HEALTHCHECK --interval=10s --timeout=5s --start-period=20s \
  CMD python -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/api/health', timeout=3)"
CMD ["moladis", "serve", "--host", "0.0.0.0", "--port", "8000"]
