#!/usr/bin/env bash
# The system tools some tests and commands need, from Debian:
# - `ip` (iproute2) makes the network namespaces and `nft` (nftables) drops packets in
#   them: the multi-host tests and `psp-ros bench network`;
# - `chromium` opens `psp-ros monitor` headlessly: the browser tests;
# - `ffmpeg` encodes `psp-ros bag render -o match.mp4` (without it: a GIF, with a note).
# As root on a Debian machine, install whichever is missing, quietly; otherwise say
# nothing (those tests then skip, naming what is missing). --required (CI): fail if any
# is still missing afterwards.
set -euo pipefail
required=0
[ "${1:-}" = "--required" ] && required=1
# command -> Debian package
declare -A tools=([ip]=iproute2 [nft]=nftables [chromium]=chromium [ffmpeg]=ffmpeg)
missing=()
for cmd in "${!tools[@]}"; do
    command -v "$cmd" >/dev/null 2>&1 || missing+=("${tools[$cmd]}")
done
if [ ${#missing[@]} -gt 0 ] && [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "installing ${missing[*]} (network namespaces, packet loss, a headless browser, a video encoder)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y -qq "${missing[@]}" >/dev/null 2>&1 \
        || { apt-get update -qq >/dev/null 2>&1 \
             && apt-get install -y -qq "${missing[@]}" >/dev/null 2>&1; } \
        || echo "could not install ${missing[*]}: the tests that need them will skip"
fi
if [ "$required" = 1 ]; then
    for cmd in "${!tools[@]}"; do
        command -v "$cmd" >/dev/null 2>&1 \
            || { echo "error: $cmd (${tools[$cmd]}) is needed (run as root on Debian)" >&2; exit 1; }
    done
fi
exit 0
