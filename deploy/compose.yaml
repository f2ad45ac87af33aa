# springtuned and a simulated arm (deploy/README.md). From the repository's top folder:
#
#   deploy/base-image.sh > /dev/null               # or set SPRINGTUNE_BASE to a Debian 12 image
#   install -d -m 0750 deploy/secrets              # the tokens, readable by uid 10001:
#   printf 'ADMIN-TOKEN admin\nARM-TOKEN driver\n' > deploy/secrets/tokens
#   printf 'ARM-TOKEN\n' > deploy/secrets/arm-token
#   chgrp 10001 deploy/secrets/* && chmod 0640 deploy/secrets/*
#   docker compose -f deploy/compose.yaml up -d    # or podman-compose
#
# The dashboard and the API: http://127.0.0.1:8080 (a token of deploy/secrets/tokens).
name: springtune

services:
  springtuned:
    image: ${SPRINGTUNE_IMAGE:-localhost/springtune:latest}
    build:
      context: ..
      dockerfile: deploy/Containerfile
      args:
        BASE: ${SPRINGTUNE_BASE:-localhost/springtune-base:bookworm}
    # Every flag is also a variable (springtuned --help); the image sets SPRINGTUNED_LISTEN=
    # 0.0.0.0:8080, SPRINGTUNED_DATA=/var/lib/springtune, SPRINGTUNED_TOKENS below.
    environment:
      SPRINGTUNED_TOKENS: /run/secrets/springtune-tokens
      SPRINGTUNED_WORKERS: ${SPRINGTUNED_WORKERS:-2}
      SPRINGTUNED_LOG_LEVEL: info
      SPRINGTUNED_GRACE: "30"
    secrets:
      - springtune-tokens
    volumes:
      - springtune-data:/var/lib/springtune
    ports:
      - "127.0.0.1:8080:8080"
    # SIGTERM drains: running solves get --grace, then the rest wait in the store.
    stop_signal: SIGTERM
    stop_grace_period: 45s
    restart: unless-stopped
    # The image's HEALTHCHECK: `springtune health` against /healthz.

  sim-arm:
    image: ${SPRINGTUNE_IMAGE:-localhost/springtune:latest}
    # The same image: the entrypoint runs the program named first (deploy/entrypoint.sh).
    command:
      - springtune-sim-arm
      - --server
      - http://springtuned:8080
      - --name
      - sim-arm-1
      - --arm
      - /usr/local/share/springtune/examples/table3_sea_j2_optimize.json
    environment:
      SPRINGTUNE_TOKEN_FILE: /run/secrets/springtune-arm-token
    secrets:
      - springtune-arm-token
    depends_on:
      springtuned:
        condition: service_healthy
    restart: unless-stopped
    # The image's health check asks a daemon on 127.0.0.1: not this container's business.
    healthcheck:
      disable: true

secrets:
  springtune-tokens:
    file: ./secrets/tokens
  springtune-arm-token:
    file: ./secrets/arm-token

volumes:
  springtune-data:
