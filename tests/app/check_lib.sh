# Sourced by the command tests of tests/app: the arguments every one takes (the binary and the
# fixture roadmap), a temporary directory removed on exit, and failure counting.
#   bin, rmap  : $1, $2 of the test
#   tmp        : a fresh directory, removed when the test exits
#   fail MSG   : prints "FAIL: MSG" and counts it
#   finish NAME: "NAME: ok" and exit 0 when nothing failed, else exit 1
bin=$1
rmap=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
finish() {
  [ "$fails" -eq 0 ] && echo "$1: ok"
  exit $((fails > 0))
}
