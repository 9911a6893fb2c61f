#!/usr/bin/env bash
# apt-install.sh NAME PACKAGE...: installs the Debian packages that are not installed yet, with
# apt-get, non-interactively (sudo when not root); NAME labels its messages. Idempotent: when
# every package is present it costs one dpkg query each and installs nothing.
set -euo pipefail
name="$1"
shift
missing=()
for p in "$@"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "$name: all $# packages present" >&2
  exit 0
fi
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "$name: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
