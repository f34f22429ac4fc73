#!/usr/bin/env bash
# What the browser test (test_browser_page.py) needs besides chromium itself:
# Playwright's Python package in target/py-venv (pinned in
# crates/rlsp-py/requirements-browser.txt; its browser download is not used)
# and axe-core from the npm registry, unpacked to target/axe/package/axe.min.js.
# Quick when both are already there. Chromium is the system's (Debian's
# `chromium` package, /usr/bin/chromium), installed by CI, not here.
set -euo pipefail
cd "$(dirname "$0")/../../.."
venv=target/py-venv
axe_version=4.14.1

if ! "$venv/bin/python" -c "import playwright.sync_api" 2>/dev/null; then
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r crates/rlsp-py/requirements-browser.txt
fi

if [ ! -f target/axe/package/axe.min.js ] || ! grep -q "axe v$axe_version" target/axe/package/axe.min.js; then
    if ! command -v npm >/dev/null; then
        echo "browser-deps.sh: no npm, so no axe-core: the browser test will skip (apt-get install npm)" >&2
        [ -z "${CI:-}" ] || exit 1
        exit 0
    fi
    rm -rf target/axe
    mkdir -p target/axe
    (cd target/axe && npm pack --silent "axe-core@$axe_version" >/dev/null && tar -xzf "axe-core-$axe_version.tgz")
    test -f target/axe/package/axe.min.js
fi
