# The shared setup (deploy/README.md): PostgreSQL, and two daemons on one job store
# (--store postgres://..., issue 7) with the simulated arm of compose.yaml. On top of it:
#
#   echo 'SPRINGTUNE_DB_PASSWORD=...' > deploy/.env
#   docker compose -f deploy/compose.yaml -f deploy/compose.postgres.yaml up -d
#
# http://127.0.0.1:8080 and http://127.0.0.1:8081 serve the same queue; a job is taken by
# exactly one of their workers, and a daemon that dies has its jobs finished by the other.
# PostgreSQL comes from its registry image here; any PostgreSQL 13+ reachable from the
# daemons will do (SPRINGTUNED_STORE).
services:
  postgres:
    image: ${SPRINGTUNE_POSTGRES_IMAGE:-docker.io/library/postgres:15-bookworm}
    environment:
      POSTGRES_DB: springtune
      POSTGRES_USER: springtune
      POSTGRES_PASSWORD: ${SPRINGTUNE_DB_PASSWORD:?set SPRINGTUNE_DB_PASSWORD in deploy/.env}
    volumes:
      - springtune-postgres:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "springtune", "-d", "springtune"]
      interval: 5s
      timeout: 5s
      retries: 10
    restart: unless-stopped

  springtuned:
    environment:
      SPRINGTUNED_STORE: postgres://springtune:${SPRINGTUNE_DB_PASSWORD}@postgres:5432/springtune
      SPRINGTUNED_LEASE: "10"
    depends_on:
      postgres:
        condition: service_healthy

  springtuned-b:
    image: ${SPRINGTUNE_IMAGE:-localhost/springtune:latest}
    environment:
      SPRINGTUNED_TOKENS: /run/secrets/springtune-tokens
      SPRINGTUNED_STORE: postgres://springtune:${SPRINGTUNE_DB_PASSWORD}@postgres:5432/springtune
      SPRINGTUNED_LEASE: "10"
      SPRINGTUNED_WORKERS: ${SPRINGTUNED_WORKERS:-2}
      SPRINGTUNED_GRACE: "30"
    secrets:
      - springtune-tokens
    ports:
      - "127.0.0.1:8081:8080"
    stop_signal: SIGTERM
    stop_grace_period: 45s
    restart: unless-stopped
    depends_on:
      postgres:
        condition: service_healthy

volumes:
  springtune-postgres:
