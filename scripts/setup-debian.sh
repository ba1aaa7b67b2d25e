#!/bin/sh
# Installs what hexflow needs on Debian 12 (bookworm), only what is missing.
# Run as root, or as a user with sudo.
set -eu
pkgs="g++ make cmake libcgal-dev libgmp-dev libmpfr-dev libeigen3-dev libboost-dev libglpk-dev catch2 libtbb-dev zlib1g-dev libexodusii-dev"
missing=""
for p in $pkgs; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -z "$missing" ]; then
  echo "setup: all packages present"
  exit 0
fi
echo "setup: installing$missing"
if [ "$(id -u)" -eq 0 ]; then SUDO=""; else SUDO="sudo"; fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $missing
