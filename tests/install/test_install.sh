#!/bin/sh
# test_install.sh BUILD SRC -- cmake --install into a scratch root, then: every file in place;
# the manual pages name every flag of foamd --help and every command of foamctl help, and
# render without warnings; the installed configuration reads back (foamd --print-config); the
# unit's own ExecStart line starts the installed foamd (its store moved to a scratch
# directory) and it answers; systemd-analyze verify passes on the unit (that part is skipped,
# exit 77, without systemd-analyze).
set -eu
build=$1
dest=$(mktemp -d /tmp/foamd-install-XXXXXX)
pid=""
cleanup() {
    [ -n "$pid" ] && kill "$pid" 2>/dev/null && wait "$pid" 2>/dev/null
    rm -rf "$dest"
}
trap cleanup EXIT
fail() {
    echo "test_install: $*" >&2
    exit 1
}

DESTDIR=$dest cmake --install "$build" >/dev/null
unit=$(find "$dest" -name foamd.service)
conf=$(find "$dest" -path '*/foamd/foamd.conf')
man1=$(dirname "$(find "$dest" -name foamd.1)")
for f in "$unit" "$conf" "$man1/foamd.1" "$man1/foamctl.1"; do
    [ -f "$f" ] || fail "missing: $f"
done
bindir=$(dirname "$(find "$dest" -name foamd -type f -perm -u+x)")
[ -x "$bindir/foamctl" ] || fail "foamctl not installed beside foamd"
[ -f "$(find "$dest" -path '*/bash-completion/completions/foamctl')" ] || fail "no bash completion"
bash -n "$(find "$dest" -path '*/bash-completion/completions/foamctl')" || fail "completion: syntax"

# the manual pages: every flag and every command, and no roff warning
for flag in $("$bindir/foamd" --help | grep -o '^  --[a-z0-9-]*' | sed 's/^  //'); do
    esc=$(printf '%s' "$flag" | sed 's/-/\\\\-/g')
    grep -q "^\.B $esc\\b" "$man1/foamd.1" || fail "foamd.1 lacks $flag"
done
for cmd in $("$bindir/foamctl" help | awk '/^Commands:/{on=1;next} /^$/{on=0} on{print $1}'); do
    [ "$cmd" = help ] && continue
    grep -q "^\.SS $cmd\\b" "$man1/foamctl.1" || fail "foamctl.1 lacks $cmd"
done
skipped=""
if command -v man >/dev/null; then
    for page in foamd foamctl; do
        warn=$(MANWIDTH=80 man --warnings -l "$man1/$page.1" 2>&1 >/dev/null) || fail "man $page"
        [ -z "$warn" ] || fail "$page.1: $warn"
    done
else
    skipped="the pages' rendering (man-db is not installed)"
fi

# the configuration reads back, with the package's store
"$bindir/foamd" --config "$conf" --print-config >"$dest/printed" || fail "installed foamd.conf refused"
grep -q '^data-dir = /var/lib/foamd ' "$dest/printed" || fail "data-dir not from foamd.conf"

# the unit's ExecStart, run from the install tree (the store and port moved aside)
exec_start=$(sed -n 's/^ExecStart=//p' "$unit")
set -- $exec_start
[ "$1" = "$(echo "$bindir/foamd" | sed "s|^$dest||")" ] || fail "ExecStart runs $1, not the installed foamd"
shift
args=$(echo "$*" | sed "s| /| $dest/|g")
"$bindir/foamd" $args --data-dir "$dest/store" --port 0 >"$dest/out" 2>"$dest/err" &
pid=$!
for _ in $(seq 300); do
    grep -q 'listening on' "$dest/out" && break
    sleep 0.1
done
url=$(grep -o 'http://[0-9.:]*' "$dest/out") || fail "ExecStart did not start: $(cat "$dest/err")"
"$bindir/foamctl" --server "$url" health | grep -q '^ok' || fail "the started service does not answer"
kill "$pid"
wait "$pid" || fail "the service did not stop cleanly"
pid=""

if command -v systemd-analyze >/dev/null; then
    # verify the unit as installed, its ExecStart pointed into the install tree
    sed "s|^ExecStart=/|ExecStart=$dest/|" "$unit" >"$dest/foamd.service"
    [ -n "$skipped" ] && sed -i '/^Documentation=/d' "$dest/foamd.service" # it runs man
    MANPATH=$(dirname "$man1") systemd-analyze verify "$dest/foamd.service" ||
        fail "systemd-analyze verify"
else
    skipped="${skipped:+$skipped; }systemd-analyze verify (systemd is not installed)"
fi
if [ -n "$skipped" ]; then
    echo "SKIPPED: $skipped; the rest passed"
    exit 77
fi
echo "install tree, manual pages, configuration, ExecStart and systemd-analyze verify: ok"
