#!/usr/bin/env bash
# A PostgreSQL server for Optuna studies, in a data folder of its own (the system's clusters are not
# touched). Sweep workers on any machine that can reach it share a study through the URL it prints.
#   bash scripts/postgres.sh start [--dir D] [--port P] [--listen ADDR] [--allow CIDR]   prints the URL
#   bash scripts/postgres.sh stop  [--dir D]
# Defaults: --dir /tmp/mr-suspension-pg, --port 55432, --listen 127.0.0.1 (loopback only). To let other
# machines in: --listen '*' --allow 10.0.0.0/24 (their network), and a password of your own in
# $OPTUNA_DB_PASSWORD (default "optuna", fine on loopback only). Database and role: optuna.
# When no server binaries are found it installs Debian's postgresql package (needs root and apt-get).
set -euo pipefail
cmd=${1:-}
shift || true
DIR=/tmp/mr-suspension-pg
PORT=55432
LISTEN=127.0.0.1
ALLOW=
while [ $# -gt 0 ]; do
  case "$1" in
    --dir) DIR=$2; shift 2 ;;
    --port) PORT=$2; shift 2 ;;
    --listen) LISTEN=$2; shift 2 ;;
    --allow) ALLOW=$2; shift 2 ;;
    *) echo "postgres.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
DIR=$(realpath -m "$DIR")
PASSWORD=${OPTUNA_DB_PASSWORD:-optuna}
case "$PASSWORD" in *[!A-Za-z0-9._~-]*) echo "postgres.sh: OPTUNA_DB_PASSWORD: use letters, digits and . _ ~ - only (it goes into a URL)" >&2; exit 2 ;; esac

bindir() { ls -d /usr/lib/postgresql/*/bin 2>/dev/null | sort -V | tail -n 1; }
BIN=$(bindir)
if [ -z "$BIN" ] && [ "$cmd" = start ]; then
  if [ "$(id -u)" -ne 0 ] || ! command -v apt-get >/dev/null; then
    echo "postgres.sh: no PostgreSQL server found; install Debian's postgresql package (apt-get install postgresql)" >&2
    exit 1
  fi
  echo "postgres.sh: installing Debian's postgresql package" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq >&2
  apt-get install -y -qq postgresql >&2
  BIN=$(bindir)
fi
[ -n "$BIN" ] || { echo "postgres.sh: no PostgreSQL server binaries under /usr/lib/postgresql" >&2; exit 1; }

# The server refuses to run as root: as root, run it as the package's postgres user.
if [ "$(id -u)" -eq 0 ]; then
  as_db() { (cd / && runuser -u postgres -- "$@"); }  # from /: the caller's folder may be closed to postgres
else
  as_db() { "$@"; }
fi

case "$cmd" in
  start)
    if ! as_db "$BIN/pg_ctl" -D "$DIR" status >/dev/null 2>&1; then
      if [ ! -f "$DIR/PG_VERSION" ]; then
        mkdir -p "$DIR"
        chmod 700 "$DIR"
        [ "$(id -u)" -ne 0 ] || chown postgres: "$DIR"
        as_db "$BIN/initdb" -D "$DIR" -U postgres -A trust -E UTF8 >/dev/null
        {
          echo "local all all trust"  # the socket lives in the data folder: only its owner reaches it
          echo "host all all 127.0.0.1/32 scram-sha-256"
          echo "host all all ::1/128 scram-sha-256"
          [ -z "$ALLOW" ] || echo "host all all $ALLOW scram-sha-256"
        } | as_db tee "$DIR/pg_hba.conf" >/dev/null
        fresh=1
      else
        echo "postgres.sh: starting the existing cluster in $DIR (its password and --allow were set when it was made)" >&2
      fi
      as_db "$BIN/pg_ctl" -D "$DIR" -l "$DIR/server.log" -w -s \
        -o "-c listen_addresses='$LISTEN' -p $PORT -k '$DIR'" start >&2
      if [ "${fresh:-0}" = 1 ]; then
        as_db "$BIN/psql" -q -h "$DIR" -p "$PORT" -U postgres -d postgres -v ON_ERROR_STOP=1 \
          -c "CREATE ROLE optuna LOGIN PASSWORD '$PASSWORD'" -c "CREATE DATABASE optuna OWNER optuna" >&2
      fi
    else
      echo "postgres.sh: already running in $DIR" >&2
    fi
    host=127.0.0.1
    case "$LISTEN" in 127.0.0.1|localhost) ;; *) host=$(hostname) ;; esac
    echo "postgresql://optuna:$PASSWORD@$host:$PORT/optuna"
    ;;
  stop)
    if as_db "$BIN/pg_ctl" -D "$DIR" status >/dev/null 2>&1; then
      as_db "$BIN/pg_ctl" -D "$DIR" -w -s stop -m fast
    fi
    ;;
  *)
    echo "usage: bash scripts/postgres.sh start|stop [--dir D] [--port P] [--listen ADDR] [--allow CIDR]" >&2
    exit 2
    ;;
esac
