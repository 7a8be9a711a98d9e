#!/usr/bin/env bash
# The system tools of the multi-host tests and `psp-ros bench network`: `ip` (iproute2)
# makes the network namespaces, `nft` (nftables) drops packets in them. As root on a
# Debian machine, install whichever is missing, quietly; otherwise say nothing (those
# tests then skip, naming what is missing). --required (CI): fail if they are still
# missing afterwards.
set -euo pipefail
required=0
[ "${1:-}" = "--required" ] && required=1
missing=()
command -v ip >/dev/null 2>&1 || missing+=(iproute2)
command -v nft >/dev/null 2>&1 || missing+=(nftables)
if [ ${#missing[@]} -gt 0 ] && [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "installing ${missing[*]} (network namespaces and packet loss for the multi-host tests)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y -qq "${missing[@]}" >/dev/null 2>&1 \
        || { apt-get update -qq >/dev/null 2>&1 \
             && apt-get install -y -qq "${missing[@]}" >/dev/null 2>&1; } \
        || echo "could not install ${missing[*]}: the multi-host tests will skip"
fi
if [ "$required" = 1 ]; then
    command -v ip >/dev/null 2>&1 && command -v nft >/dev/null 2>&1 \
        || { echo "error: ip and nft are needed (run as root on Debian)" >&2; exit 1; }
fi
exit 0
