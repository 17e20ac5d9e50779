#!/usr/bin/env python3
"""The docs, checked: README.md and docs/*.md against the repository and the built CLI.

- every relative link and image resolves (files, and #anchors as GitHub makes them);
- every `evalt ...` line in a fenced block, and every example line of each command's
  --help, parses with the current command line (`evalt --parse-only ...`);
- every option a command defines (`evalt --list-options`) appears in a code span of that
  command's section of docs/cli.md;
- README.md has at most 250 lines and no sentence over 45 words; no docs page over 500 lines.

  check_docs.py --root REPO --evalt BIN              check, exit 1 on any finding
  check_docs.py --root REPO --evalt BIN --breakage   check that a broken link and an option
                                                     missing from cli.md are both caught
"""
import argparse
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile

README_MAX_LINES = 250
PAGE_MAX_LINES = 500
SENTENCE_MAX_WORDS = 45

FENCE = re.compile(r"^\s*(```|~~~)")
LINK = re.compile(r"!?\[(?:[^\]\[]|\[[^\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
HTML_REF = re.compile(r"<(?:img|a)\b[^>]*?\b(?:src|href)=\"([^\"]+)\"", re.IGNORECASE)
HTML_ID = re.compile(r"<a\b[^>]*\b(?:id|name)=\"([^\"]+)\"", re.IGNORECASE)
CODE_SPAN = re.compile(r"`[^`]*`")


def pages(root):
    docs = os.path.join(root, "docs")
    names = sorted(n for n in os.listdir(docs) if n.endswith(".md")) if os.path.isdir(docs) else []
    return [os.path.join(root, "README.md")] + [os.path.join(docs, n) for n in names]


def split_fences(lines):
    """(prose lines with their numbers, fenced blocks as (info string, [(number, line)]))."""
    prose, blocks, block, info = [], [], None, ""
    for number, line in enumerate(lines, 1):
        m = FENCE.match(line)
        if m and block is None:
            block, info = [], line.strip()[3:].strip()
        elif m and block is not None:
            blocks.append((info, block))
            block = None
        elif block is not None:
            block.append((number, line))
        else:
            prose.append((number, line))
    return prose, blocks


def slug(heading):
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = re.sub(r"<[^>]+>", "", heading).strip().lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors_of(path, cache):
    if path not in cache:
        with open(path, encoding="utf-8") as f:
            prose, _ = split_fences(f.read().splitlines())
        found, seen = set(), {}
        for _, line in prose:
            m = re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", line)
            if m:
                base = slug(m.group(1))
                n = seen.get(base, 0)
                seen[base] = n + 1
                found.add(base if n == 0 else f"{base}-{n}")
            found.update(HTML_ID.findall(line))
        cache[path] = found
    return cache[path]


def check_links(root, findings):
    cache = {}
    for page in pages(root):
        with open(page, encoding="utf-8") as f:
            prose, _ = split_fences(f.read().splitlines())
        for number, line in prose:
            bare = CODE_SPAN.sub("", line)
            for target in LINK.findall(bare) + HTML_REF.findall(bare):
                if re.match(r"^[a-z][a-z0-9+.-]*:", target, re.IGNORECASE):
                    continue  # a URL: not this repository's to check
                where = f"{os.path.relpath(page, root)}:{number}"
                file_part, _, anchor = target.partition("#")
                dest = os.path.normpath(os.path.join(os.path.dirname(page), file_part)) if file_part else page
                if not os.path.exists(dest):
                    findings.append(f"{where}: broken link '{target}' (no {os.path.relpath(dest, root)})")
                elif anchor and dest.endswith(".md") and anchor not in anchors_of(dest, cache):
                    findings.append(f"{where}: broken link '{target}' (no heading #{anchor})")


def run(evalt, args):
    return subprocess.run([evalt] + args, capture_output=True, text=True, timeout=60)


def evalt_lines(text):
    """The command lines of a fenced block: `evalt ...`, a `$ ` prompt and `# comment` dropped."""
    for number, line in text:
        line = line.strip()
        if line.startswith("$ "):
            line = line[2:]
        if line.startswith("evalt "):
            yield number, shlex.split(line, comments=True)[1:]


def check_command_lines(root, evalt, commands, findings):
    examples = []
    for page in pages(root):
        with open(page, encoding="utf-8") as f:
            _, blocks = split_fences(f.read().splitlines())
        for info, block in blocks:
            if info in ("", "sh", "bash", "shell", "console"):
                for number, args in evalt_lines(block):
                    examples.append((f"{os.path.relpath(page, root)}:{number}", args))
    for command in commands:
        help_text = run(evalt, [command, "--help"]).stdout
        lines = help_text.splitlines()
        if "Examples:" not in lines:
            findings.append(f"evalt {command} --help: no 'Examples:' at its end")
            continue
        block = list(enumerate(lines[lines.index("Examples:") + 1:], 1))
        found = list(evalt_lines(block))
        if len(found) < 2:
            findings.append(f"evalt {command} --help: {len(found)} example lines, want two or three")
        examples += [(f"evalt {command} --help, example {n}", args) for n, args in found]
    for where, args in examples:
        result = run(evalt, ["--parse-only"] + args)
        if result.returncode != 0:
            message = (result.stderr.strip().splitlines() or ["(no message)"])[-1]
            findings.append(f"{where}: 'evalt {shlex.join(args)}' does not parse: {message}")


def cli_sections(path):
    sections, current = {}, None
    with open(path, encoding="utf-8") as f:
        for line in f:
            m = re.match(r"^## evalt (\S+)\s*$", line)
            if m:
                current = m.group(1)
                sections[current] = ""
            elif line.startswith("## "):
                current = None
            elif current is not None:
                sections[current] += line
    return sections


def check_options(root, evalt, findings):
    listed = run(evalt, ["--list-options"])
    if listed.returncode != 0:
        findings.append(f"evalt --list-options failed: {listed.stderr.strip()}")
        return []
    options = [line.split(None, 1) for line in listed.stdout.splitlines() if line.strip()]
    commands = list(dict.fromkeys(command for command, _ in options))
    cli_md = os.path.join(root, "docs", "cli.md")
    sections = cli_sections(cli_md)
    for command, option in options:
        text = sections.get(command)
        if text is None:
            findings.append(f"docs/cli.md: no section '## evalt {command}'")
            sections[command] = ""  # say it once
            continue
        name = re.escape(option.strip("<>"))
        spans = CODE_SPAN.findall(text)
        if not any(re.search(rf"(?<![\w-]){name}(?![\w-])", span) for span in spans):
            findings.append(f"docs/cli.md: '{option}' of 'evalt {command}' is not in its section")
    return commands


def check_lengths(root, findings):
    for page in pages(root):
        with open(page, encoding="utf-8") as f:
            lines = f.read().splitlines()
        limit = README_MAX_LINES if page.endswith("README.md") and os.path.dirname(page) == root else PAGE_MAX_LINES
        if len(lines) > limit:
            findings.append(f"{os.path.relpath(page, root)}: {len(lines)} lines, at most {limit}")
    with open(os.path.join(root, "README.md"), encoding="utf-8") as f:
        prose, _ = split_fences(f.read().splitlines())

    def flush(text, numbers):
        for sentence in re.split(r"(?<=[.!?])\s+(?=[A-Z`(\[])", " ".join(text)):
            words = len(CODE_SPAN.sub("CODE", sentence).split())
            if words > SENTENCE_MAX_WORDS:
                findings.append(f"README.md:{numbers[0]}: a sentence of {words} words "
                                f"(at most {SENTENCE_MAX_WORDS}): '{sentence[:80]}...'")

    # Prose only: headings, tables and images are not sentences; paragraphs end at blank lines.
    text, numbers = [], []
    for number, line in prose + [(0, "")]:
        if not line.strip() or line.lstrip().startswith(("#", "|", "![")):
            if text:
                flush(text, numbers)
            text, numbers = [], []
            continue
        if re.match(r"^\s*([-*+]|\d+\.)\s", line) and text:
            flush(text, numbers)  # a list item starts a sentence of its own
            text, numbers = [], []
        text.append(line.strip())
        numbers.append(number)


def check(root, evalt):
    findings = []
    check_links(root, findings)
    commands = check_options(root, evalt, findings)
    check_command_lines(root, evalt, commands, findings)
    check_lengths(root, findings)
    return findings


def breakage(root, evalt):
    """The checker must catch a broken link and an option missing from cli.md."""
    failures = []
    cases = {
        "a broken link": ("README.md", lambda s: s.replace("(docs/method.md)", "(docs/no-such-page.md)", 1),
                          "broken link 'docs/no-such-page.md'"),
        "an option missing from cli.md": ("docs/cli.md", lambda s: s.replace("`--min-gt M`", "`--min-truth M`"),
                                          "'--min-gt' of 'evalt run' is not in its section"),
    }
    for name, (page, damage, expected) in cases.items():
        with tempfile.TemporaryDirectory() as copy:
            for entry in os.listdir(root):
                if entry in ("README.md", "docs"):
                    continue
                os.symlink(os.path.join(root, entry), os.path.join(copy, entry))
            shutil.copy(os.path.join(root, "README.md"), copy)
            shutil.copytree(os.path.join(root, "docs"), os.path.join(copy, "docs"))
            target = os.path.join(copy, page)
            with open(target, encoding="utf-8") as f:
                original = f.read()
            damaged = damage(original)
            if damaged == original:
                failures.append(f"{name}: the damage did not apply to {page}")
                continue
            with open(target, "w", encoding="utf-8") as f:
                f.write(damaged)
            findings = check(copy, evalt)
            if not any(expected in finding for finding in findings):
                failures.append(f"{name} was not caught; findings: {findings}")
            else:
                print(f"caught {name}: " + next(f for f in findings if expected in f))
    return failures


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--root", required=True)
    parser.add_argument("--evalt", required=True)
    parser.add_argument("--breakage", action="store_true")
    a = parser.parse_args()
    root, evalt = os.path.abspath(a.root), os.path.abspath(a.evalt)
    findings = breakage(root, evalt) if a.breakage else check(root, evalt)
    for finding in findings:
        print(finding)
    if not findings:
        print("docs: all checks passed")
    return 1 if findings else 0


if __name__ == "__main__":
    sys.exit(main())
