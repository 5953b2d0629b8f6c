#!/usr/bin/env bash
# open3d needs libusb-1.0 at import time; install it from Debian when we can, else say how.
set -euo pipefail
if ldconfig -p 2>/dev/null | grep -q 'libusb-1\.0\.so\.0'; then
    exit 0
fi
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libusb-1.0-0
else
    echo "wrivinder: open3d needs the system library libusb-1.0." >&2
    echo "  Install it as root:  apt-get install libusb-1.0-0   (Debian/Ubuntu)" >&2
    exit 1
fi
