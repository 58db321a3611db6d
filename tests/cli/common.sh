# Shared by the CLI contract tests (*.test.sh): the binary, a temporary directory, counters and
# the two checks. Source it; it sets bin, src, py, tmp, pass, fail.
bin=${GRANVOX_BIN:?GRANVOX_BIN must point at the granvox executable}
src=${GRANVOX_SOURCE_DIR:-.}
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*"; }

# expect CODE PATTERN command...: the exit code, and an extended regex on stdout + stderr
expect() {
    local code=$1 pattern=$2; shift 2
    local out rc
    out=$("$@" 2>&1); rc=$?
    if [ "$rc" -ne "$code" ]; then bad "exit $rc (wanted $code): $* -> $out"; return; fi
    if [ -n "$pattern" ] && ! grep -qE -- "$pattern" <<<"$out"; then
        bad "output of '$*' lacks /$pattern/: $out"; return
    fi
    ok
}
# json_check FILE PYTHON-EXPR: the expression over j (parsed JSON) must be true
json_check() {
    if $py -c "import json,sys,math; j=json.load(open('$1')); sys.exit(0 if ($2) else 1)"; then ok
    else bad "json check failed: $2 on $(head -c 800 "$1")"; fi
}
