#!/bin/sh
# The image's entrypoint (deploy/Containerfile): runs springtuned unless the command names
# another program of the image, so that one image serves the daemon and the simulated arm.
#
#   (no arguments) or --FLAG ...            springtuned [--FLAG ...]
#   springtune-sim-arm ... | springtune ... that program
#
# SPRINGTUNE_TOKEN_FILE: a file holding the bearer token of the client or the arm (a compose
# or podman secret), read into SPRINGTUNE_TOKEN, so that the token never shows in the process
# list as an argument would.
set -eu

if [ $# -eq 0 ] || [ "${1#-}" != "$1" ]; then
  set -- springtuned "$@"
fi

if [ -n "${SPRINGTUNE_TOKEN_FILE:-}" ] && [ -z "${SPRINGTUNE_TOKEN:-}" ]; then
  if [ ! -r "$SPRINGTUNE_TOKEN_FILE" ]; then
    echo "springtune-entrypoint: SPRINGTUNE_TOKEN_FILE=$SPRINGTUNE_TOKEN_FILE cannot be read by uid $(id -u)" >&2
    exit 2
  fi
  SPRINGTUNE_TOKEN="$(head -n 1 "$SPRINGTUNE_TOKEN_FILE")"
  export SPRINGTUNE_TOKEN
fi

# The daemon listens on 0.0.0.0 here, which it refuses without a token file: say how to give
# one rather than let it fail on a missing default path.
if [ "$1" = springtuned ] && [ -n "${SPRINGTUNED_TOKENS:-}" ] && [ ! -e "$SPRINGTUNED_TOKENS" ]; then
  case " $* " in
    *" --tokens"*) ;;
    *)
      cat >&2 <<MSG
springtune-entrypoint: no token file at $SPRINGTUNED_TOKENS (SPRINGTUNED_TOKENS).
The daemon serves 0.0.0.0:8080 in the container and so needs bearer tokens, one
"TOKEN ROLE[,ROLE...]" a line (roles submit, read, driver, admin). Give the file as a secret
(podman secret create springtune-tokens FILE; podman run --secret springtune-tokens,uid=10001,mode=0400 ...)
or a bind mount (-v FILE:$SPRINGTUNED_TOKENS:ro, readable by uid 10001), or point
SPRINGTUNED_TOKENS or --tokens elsewhere.
MSG
      exit 2
      ;;
  esac
fi

exec "$@"
