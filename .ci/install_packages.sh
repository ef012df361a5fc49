# Sourced by .ci/setup and .ci/sanitize: install_missing PACKAGE... installs the Debian packages that are not
# installed yet (apt-get, through sudo when not root) and nothing else; without a missing package it does not
# touch apt at all, so the scripts stay idempotent and fast on a machine that is set up.
install_missing() {
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "${0##*/}: installing ${missing[*]}"
  local SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}
