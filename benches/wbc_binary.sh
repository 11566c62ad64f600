# Sourced by the bench scripts: the wbc binary they time.
#
# wbc_binary REPO: sets wbc to $WBC when given, else builds the release CLI of
# REPO (the lock file's versions) and sets wbc to it.
wbc_binary() {
    local repo="$1"
    if [ -n "${WBC:-}" ]; then
        wbc="$WBC"
    else
        (cd "$repo" && cargo build --release --quiet --locked -p wbc-cli)
        wbc="$repo/target/release/wbc"
    fi
}
