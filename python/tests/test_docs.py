"""The documentation's links resolve inside the repository (README.md and docs/)."""

import os
import re

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
LINK = re.compile(r"\]\(([^)\s]+)\)")


def anchors(path):
    """GitHub's anchors of a Markdown file's headings."""
    out = set()
    with open(path) as f:
        for line in f:
            m = re.match(r"^#+ (.*)", line)
            if m:
                slug = re.sub(r"[^\w\- ]", "", m.group(1).strip().lower()).replace(" ", "-")
                out.add(slug)
    return out


def test_every_relative_link_resolves():
    pages = [os.path.join(ROOT, "README.md")] + [
        os.path.join(ROOT, "docs", f) for f in sorted(os.listdir(os.path.join(ROOT, "docs"))) if f.endswith(".md")]
    broken = []
    for page in pages:
        with open(page) as f:
            text = f.read()
        for target in LINK.findall(text):
            if re.match(r"^[a-z]+:", target):
                continue  # http:, https:, mailto:
            path, _, anchor = target.partition("#")
            resolved = os.path.normpath(os.path.join(os.path.dirname(page), path)) if path else page
            if not resolved.startswith(ROOT + os.sep) and resolved != ROOT:
                broken.append((page, target, "outside the repository"))
            elif not os.path.exists(resolved):
                broken.append((page, target, "no such file"))
            elif anchor and resolved.endswith(".md") and anchor not in anchors(resolved):
                broken.append((page, target, "no such heading"))
    assert not broken, broken


def test_the_readme_is_short():
    with open(os.path.join(ROOT, "README.md")) as f:
        assert len(f.readlines()) <= 250
