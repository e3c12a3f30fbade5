#!/bin/sh
# Install the Debian packages named on the command line that are not installed yet (nothing when all are).
# Used by `make demo` and `make test` (EGL for the review's off-screen renders) and by .ci/run (LIGGGHTS,
# chromium). apt-get needs root; without root it tries sudo, else it names the packages and fails.
# It installs from the package lists at hand and fetches them (apt-get update) only when that fails,
# so that several calls in a row fetch them once at most.
set -eu
missing=""
for pkg in "$@"; do
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
        missing="$missing $pkg"
    fi
done
[ -z "$missing" ] && exit 0
if [ "$(id -u)" -eq 0 ]; then
    SUDO=""
elif command -v sudo >/dev/null 2>&1; then
    SUDO="sudo"
else
    echo "missing Debian packages:$missing (run as root: apt-get install$missing)" >&2
    exit 1
fi
echo "installing Debian packages:$missing"
APT="$SUDO env DEBIAN_FRONTEND=noninteractive apt-get"
# shellcheck disable=SC2086
if ! $APT install -y -qq $missing >/dev/null 2>&1; then
    $APT update -qq
    # shellcheck disable=SC2086
    $APT install -y -qq $missing >/dev/null
fi
