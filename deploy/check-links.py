#!/usr/bin/python3
"""Fails when a relative Markdown link in the repository's pages does not
resolve (issue 30): every tracked .md file (README.md, docs/, the RESULTS.md
pages, and the harness reports in tests/eval/harness/, whose pictures are
kept only where a page shows them). Run by ctest (repo_markdown_links).

    deploy/check-links.py [CHECKOUT]   (default: the checkout holding this script)
    deploy/check-links.py --self-test  (shows that a broken link fails the check)

A link is [text](target) or ![alt](target); a target with a scheme (http:,
https:, mailto:) is not checked. A relative target must name a tracked file
or folder (folder links need not end in /), relative to the page. A #anchor
into a Markdown page (or into the page itself) must match one of its
headings, as GitHub forms them. Links inside code spans and fenced blocks
are ignored. Exit 0 clean, 1 with the broken links listed, 77 (skipped)
outside a git checkout.
"""
import contextlib, io, os, re, subprocess, sys, tempfile

LINK = re.compile(r'!?\[(?:[^\]\\]|\\.)*\]\(\s*<?([^)\s>]+)>?(?:\s+"[^"]*")?\s*\)')
FENCE = re.compile(r'^\s*(```|~~~)')
SCHEME = re.compile(r'^[a-zA-Z][a-zA-Z0-9+.-]*:')


def pages(files):
    for f in files:
        if not f.endswith('.md'):
            continue
        yield f


def slug(heading):
    h = heading.strip().lower()
    h = h.replace('`', '')
    h = re.sub(r'[^\w\- ]', '', h)
    return h.replace(' ', '-')


def anchors(text):
    seen, out = {}, set()
    in_fence = False
    for line in text.split('\n'):
        if FENCE.match(line):
            in_fence = not in_fence
            continue
        m = None if in_fence else re.match(r'^#{1,6}\s+(.*?)\s*#*\s*$', line)
        if m:
            s = slug(m.group(1))
            n = seen.get(s, 0)
            seen[s] = n + 1
            out.add(s if n == 0 else f'{s}-{n}')
    return out


def links(text):
    in_fence = False
    for no, line in enumerate(text.split('\n'), 1):
        if FENCE.match(line):
            in_fence = not in_fence
            continue
        if in_fence:
            continue
        line = re.sub(r'`[^`]*`', '', line)
        for m in LINK.finditer(line):
            yield no, m.group(1)


def check(root):
    out = subprocess.run(['git', '-C', root, 'ls-files', '-z'], capture_output=True)
    if out.returncode != 0:
        print(f'[check-links] {root} is not a git checkout: nothing to check')
        return 77
    files = [f for f in out.stdout.decode().split('\0') if f]
    tracked = set(files)
    folders = {os.path.dirname(f) for f in files}
    for f in list(folders):
        while f:
            f = os.path.dirname(f)
            folders.add(f)
    cache = {}

    def text_of(f):
        if f not in cache:
            with open(os.path.join(root, f), encoding='utf-8') as fh:
                cache[f] = fh.read()
        return cache[f]

    bad = []
    for page in pages(files):
        for no, target in links(text_of(page)):
            if SCHEME.match(target):
                continue
            path, _, anchor = target.partition('#')
            if path:
                dest = os.path.normpath(os.path.join(os.path.dirname(page), path))
                if dest.startswith('..') or (dest not in tracked and dest not in folders):
                    bad.append(f'{page}:{no}: {target} (no such tracked file)')
                    continue
            else:
                dest = page
            if anchor and dest.endswith('.md') and dest in tracked:
                if anchor.lower() not in anchors(text_of(dest)):
                    bad.append(f'{page}:{no}: {target} (no heading #{anchor} in {dest})')
    if bad:
        print('[check-links] relative links that do not resolve:', file=sys.stderr)
        for b in bad:
            print(b, file=sys.stderr)
        return 1
    print(f'[check-links] every relative link of the Markdown pages of {root} resolves')
    return 0


def self_test():
    with tempfile.TemporaryDirectory() as t:
        subprocess.run(['git', '-C', t, 'init', '-q'], check=True)
        os.makedirs(os.path.join(t, 'docs'))
        with open(os.path.join(t, 'README.md'), 'w') as f:
            f.write('# Top\n\n## A `b` c\n\nSee [spec](docs/spec.md#one), [a](#a-b-c), '
                    '[web](https://example.org) and `[not](a link)`.\n')
        with open(os.path.join(t, 'docs', 'spec.md'), 'w') as f:
            f.write('# One\n\n[back](../README.md#top)\n\n```\n[x](missing.md)\n```\n')
        subprocess.run(['git', '-C', t, 'add', '.'], check=True)
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            clean = check(t)
        if clean != 0:
            print('[check-links] self-test: a clean tree was reported', file=sys.stderr)
            return 1
        with open(os.path.join(t, 'docs', 'new.md'), 'w') as f:
            f.write('# New\n\n[gone](old.md) and [anchor](spec.md#two)\n')
        subprocess.run(['git', '-C', t, 'add', '.'], check=True)
        err = io.StringIO()
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
            broken = check(t)
        if broken != 1 or 'docs/new.md:3: old.md' not in err.getvalue() \
                or 'spec.md#two' not in err.getvalue():
            print('[check-links] self-test: broken links not caught', file=sys.stderr)
            return 1
    print('[check-links] self-test: a missing file and a missing heading each fail the check')
    return 0


if __name__ == '__main__':
    if sys.argv[1:2] == ['--self-test']:
        sys.exit(self_test())
    here = os.path.dirname(os.path.abspath(__file__))
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, '..')
    top = subprocess.run(['git', '-C', root, 'rev-parse', '--show-toplevel'],
                         capture_output=True, text=True)
    if top.returncode != 0:
        print(f'[check-links] {root} is not a git checkout: nothing to check')
        sys.exit(77)
    sys.exit(check(top.stdout.strip()))
