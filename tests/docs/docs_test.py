#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""The project's Markdown pages and the references into them, checked from the files.

  docs_test.py links      every relative link between the pages resolves: the file exists and
                          an anchor (#...) is a heading of the target page (GitHub's slug rule)
  docs_test.py sections   every source reference to a section of a page, written
                          PAGE, "Section" (PAGE one of README.md, docs/*.md, tests/README.md,
                          config/README.md, EQUATIONS.md, ...), names a heading of that page
  docs_test.py spdx       every tracked source file carries the SPDX line (tools/spdx --check)
  docs_test.py readme     README.md stays at most 250 lines

Exit codes: 0 pass, 1 a check failed (each finding on stderr, one line naming file and line),
2 bad usage, 77 skipped (not a git checkout). Needs only Python 3 and git (the tracked files).
"""

import os
import re
import subprocess
import sys
import unicodedata

ROOT = os.environ.get(
    "DMPFIELD_ROOT", os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
)

# The pages whose links are checked, relative to the root (docs/*.md added below).
PAGES = [
    "README.md",
    "CONTRIBUTING.md",
    "CHANGELOG.md",
    "tests/README.md",
    "config/README.md",
    "include/dmpfield/EQUATIONS.md",
]

# How a source reference names a page: the spelling in the code -> the page (relative to ROOT).
PAGE_NAMES = {
    "README": "README.md",
    "README.md": "README.md",
    "EQUATIONS.md": "include/dmpfield/EQUATIONS.md",
    "include/dmpfield/EQUATIONS.md": "include/dmpfield/EQUATIONS.md",
}

# The folders whose tracked files are searched for section references.
REFERENCE_FOLDERS = ("src/", "include/", "tests/", "tools/", "lcmtypes/", "config/", ".ci/")


def doc_pages() -> list[str]:
    pages = list(PAGES)
    docs = os.path.join(ROOT, "docs")
    for name in sorted(os.listdir(docs)):
        if name.endswith(".md"):
            pages.append("docs/" + name)
    return pages


def read(path: str) -> str:
    with open(os.path.join(ROOT, path), encoding="utf-8") as f:
        return f.read()


def tracked_files() -> list[str]:
    run = subprocess.run(["git", "-C", ROOT, "ls-files", "-z"], capture_output=True)
    if run.returncode != 0:
        print(f"skipped: {ROOT} is not a git checkout (the tracked files are git's)")
        sys.exit(77)
    out = run.stdout.decode()
    return [f for f in out.split("\0") if f and os.path.isfile(os.path.join(ROOT, f))]


def outside_code(text: str) -> list[str]:
    """The page's lines with fenced code blocks blanked (kept as empty lines for line numbers)."""
    lines = []
    fence = None
    for line in text.split("\n"):
        stripped = line.lstrip()
        if fence is None and (stripped.startswith("```") or stripped.startswith("~~~")):
            fence = stripped[:3]
            lines.append("")
            continue
        if fence is not None:
            if stripped.startswith(fence):
                fence = None
            lines.append("")
            continue
        if line.startswith("    ") and (
            not lines or lines[-1].strip() == "" or lines[-1].startswith("    ")
        ):
            lines.append("")  # an indented code block
            continue
        lines.append(line)
    return lines


def heading_text(line: str) -> str | None:
    """The text of an ATX heading line ("## Text"), None for other lines."""
    m = re.match(r"^(#{1,6})\s+(.*?)\s*#*\s*$", line)
    return m.group(2) if m else None


def plain(text: str) -> str:
    """Heading text as GitHub renders it: links and images by their text, no code marks or
    emphasis."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", text)
    text = text.replace("`", "")
    text = re.sub(r"(\*\*|__|\*)", "", text)
    return text.strip()


def slug(text: str) -> str:
    """GitHub's heading anchor: lower case, letters, digits, spaces, '-' and '_' kept, other
    characters dropped, each space a '-'."""
    out = []
    for ch in plain(text).lower():
        cat = unicodedata.category(ch)
        if ch in "-_" or ch == " " or cat[0] in "LN":
            out.append("-" if ch == " " else ch)
    return "".join(out)


def headings(path: str) -> tuple[list[str], set[str]]:
    """(plain texts, anchors) of a page's headings; repeated slugs get -1, -2, ... as on GitHub."""
    texts, anchors, seen = [], set(), {}
    for line in outside_code(read(path)):
        text = heading_text(line)
        if text is None:
            continue
        texts.append(plain(text))
        s = slug(text)
        if s in seen:
            seen[s] += 1
            s = f"{s}-{seen[s]}"
        else:
            seen[s] = 0
        anchors.add(s)
    return texts, anchors


LINK = re.compile(r"!?\[(?:[^\]\[]|\[[^\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")


def check_links() -> list[str]:
    failures = []
    cache = {}
    for page in doc_pages():
        folder = os.path.dirname(page)
        if not os.path.exists(os.path.join(ROOT, page)):
            failures.append(f"{page}: the page is missing")
            continue
        for number, line in enumerate(outside_code(read(page)), 1):
            line = re.sub(r"`[^`]*`", "", line)  # code spans hold no links
            for m in LINK.finditer(line):
                target = m.group(1)
                if re.match(r"^[a-z][a-z0-9+.-]*:", target):
                    continue  # http:, https:, mailto:, file:
                path, _, anchor = target.partition("#")
                resolved = os.path.normpath(os.path.join(folder, path)) if path else page
                if not os.path.exists(os.path.join(ROOT, resolved)):
                    failures.append(f"{page}:{number}: link to {target}: no such file {resolved}")
                    continue
                if anchor:
                    if not resolved.endswith(".md"):
                        failures.append(
                            f"{page}:{number}: link to {target}: an anchor into a file that is not "
                            "Markdown"
                        )
                        continue
                    if resolved not in cache:
                        cache[resolved] = headings(resolved)
                    if anchor not in cache[resolved][1]:
                        failures.append(
                            f"{page}:{number}: link to {target}: {resolved} has no heading with "
                            f"the anchor #{anchor}"
                        )
    return failures


# PAGE, "Section" (comma optional; quotes may be escaped inside a C++ string literal).
PAGE_PATTERN = r"((?:[\w./-]*/)?(?:README|[A-Z]+\.md|[\w-]+\.md)(?:\.md)?)"
REFERENCE = re.compile(PAGE_PATTERN + r",? \\?\"([^\"\\\n]+)\\?\"")
# A line break inside a C++ string literal continued on the next line ("...\n   "...), joined to
# nothing, or a comment's line break (newline, indentation, the next line's comment marker),
# joined to one space.
COMMENT_BREAK = re.compile(r"(\"[ \t]*\n[ \t]*\")|[ \t]*\n[ \t]*(?:///?|#+|\*|--)?[ \t]*")


def page_of(name: str) -> str | None:
    if name in PAGE_NAMES:
        return PAGE_NAMES[name]
    if name.endswith(".md"):
        return name
    return None


def section_matches(section: str, texts: list[str]) -> bool:
    """A reference names a heading by its text, or by its text without a closing "(...)"
    (EQUATIONS.md's "(report 1.2, 2.1)")."""
    for text in texts:
        if section == text or re.sub(r"\s*\([^()]*\)$", "", text) == section:
            return True
    return False


def references(text: str) -> list[tuple[int, str, str]]:
    """(line, page name, section) of every section reference in a source file's text."""
    # Join the lines of comments so that a reference broken over two comment lines is one.
    joined, offsets, pos = [], [], 0
    for m in COMMENT_BREAK.finditer(text):
        joined.append(text[pos : m.start()])
        offsets.append(len("".join(joined)))
        joined.append("" if m.group(1) else " ")
        pos = m.end()
    joined.append(text[pos:])
    flat = "".join(joined)
    found = []
    for m in REFERENCE.finditer(flat):
        line = 1 + sum(1 for o in offsets if o < m.start())
        found.append((line, m.group(1), m.group(2)))
    return found


def check_sections() -> list[str]:
    failures = []
    cache = {}
    count = 0
    me = os.path.relpath(os.path.abspath(__file__), ROOT)
    for path in tracked_files():
        if not path.startswith(REFERENCE_FOLDERS) or path == me:
            continue
        try:
            text = read(path)
        except UnicodeDecodeError:
            continue  # binary (fuzz corpora)
        for line, name, section in references(text):
            page = page_of(name)
            if page is None:
                continue
            if "/" not in name and page == name and not os.path.exists(os.path.join(ROOT, page)):
                # A bare "x.md" names a page in the file's own folder or docs/.
                for candidate in (os.path.join(os.path.dirname(path), name), "docs/" + name):
                    if os.path.exists(os.path.join(ROOT, candidate)):
                        page = os.path.normpath(candidate)
                        break
            count += 1
            if not os.path.exists(os.path.join(ROOT, page)):
                failures.append(f'{path}:{line}: {name}, "{section}": no page {page}')
                continue
            if page not in cache:
                cache[page] = headings(page)[0]
            if not section_matches(section, cache[page]):
                failures.append(f'{path}:{line}: {name}, "{section}": {page} has no such section')
    if count == 0:
        failures.append("no section reference found at all: the pattern no longer matches")
    print(f"sections: {count} references checked")
    return failures


def check_spdx() -> list[str]:
    """tools/spdx --check: the script that adds the line holds the rule of which files need it."""
    run = subprocess.run(
        [sys.executable, os.path.join(ROOT, "tools", "spdx"), "--check"],
        capture_output=True,
        text=True,
    )
    sys.stdout.write(run.stdout)
    if run.returncode == 77:
        sys.exit(77)
    return [line for line in run.stderr.split("\n") if line] + (
        [] if run.returncode == 0 else [f"tools/spdx --check: exit code {run.returncode}"]
    )


def check_readme() -> list[str]:
    lines = read("README.md").count("\n")
    print(f"readme: {lines} lines")
    return [] if lines <= 250 else [f"README.md: {lines} lines, at most 250 (move text to docs/)"]


CHECKS = {
    "links": check_links,
    "sections": check_sections,
    "spdx": check_spdx,
    "readme": check_readme,
}


def main(argv: list[str]) -> int:
    if len(argv) != 2 or argv[1] not in CHECKS:
        print("usage: docs_test.py {}".format("|".join(CHECKS)), file=sys.stderr)
        return 2
    failures = CHECKS[argv[1]]()
    for failure in failures:
        print(failure, file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
