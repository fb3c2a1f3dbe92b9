"""Headless Chromium for the report's tests: the DOM after JavaScript ran, and screenshots.

Debian's ``chromium`` package (``.ci/setup`` installs it). The DOM it dumps is parsed with the standard
library's html.parser into a small tree, enough to find elements by tag, class, id and attribute.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from dataclasses import dataclass, field
from html.parser import HTMLParser
from pathlib import Path

import pytest

VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "track", "wbr"}
TIMEOUT_S = 60


def chromium() -> str:
    """The chromium binary, or skip the calling test saying why."""
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    pytest.skip("chromium is not installed, so the report cannot be checked in a browser "
                "(Debian: apt-get install --no-install-recommends chromium; .ci/setup installs it)")


def _run(url: str, *extra: str) -> subprocess.CompletedProcess:
    with tempfile.TemporaryDirectory(prefix="litmus-chromium-") as profile:
        return subprocess.run(
            [chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             "--hide-scrollbars", f"--user-data-dir={profile}", *extra, url],
            capture_output=True, text=True, timeout=TIMEOUT_S)


def url_of(page: Path, query: str = "") -> str:
    return page.resolve().as_uri() + (f"?{query}" if query else "")


def dump_dom(page: Path, query: str = "") -> Element:
    """The page's DOM after its scripts ran (2 s of virtual time) and its images loaded."""
    proc = _run(url_of(page, query), "--virtual-time-budget=2000", "--dump-dom")
    assert proc.returncode == 0 and "<html" in proc.stdout, proc.stderr[-2000:]
    return parse(proc.stdout)


def screenshot(page: Path, out: Path, size: tuple[int, int] = (1280, 1600)) -> Path:
    proc = _run(url_of(page), "--virtual-time-budget=2000", f"--window-size={size[0]},{size[1]}",
                f"--screenshot={out.resolve()}")
    assert proc.returncode == 0 and out.is_file(), proc.stderr[-2000:]
    return out


@dataclass
class Element:
    tag: str
    attrs: dict[str, str]
    children: list[Element | str] = field(default_factory=list)

    @property
    def text(self) -> str:
        return "".join(c if isinstance(c, str) else c.text for c in self.children)

    @property
    def classes(self) -> set[str]:
        return set(self.attrs.get("class", "").split())

    def iter(self):
        yield self
        for c in self.children:
            if isinstance(c, Element):
                yield from c.iter()

    def find_all(self, tag: str | None = None, cls: str | None = None, **attrs: str | bool) -> list[Element]:
        """Elements by tag, class and attributes (``data_x=True``: present; a string: equal); _ stands for -."""
        wanted = {k.replace("_", "-"): v for k, v in attrs.items()}
        return [e for e in self.iter()
                if (tag is None or e.tag == tag) and (cls is None or cls in e.classes)
                and all((k in e.attrs) if v is True else e.attrs.get(k) == v for k, v in wanted.items())]

    def find(self, tag: str | None = None, cls: str | None = None, **attrs: str | bool) -> Element:
        found = self.find_all(tag, cls, **attrs)
        assert found, f"no <{tag or '*'} class={cls} {attrs}> in the page"
        return found[0]

    def by_id(self, ident: str) -> Element:
        return self.find(id=ident)


class _TreeBuilder(HTMLParser):
    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.root = Element("#document", {})
        self.stack = [self.root]

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        element = Element(tag, {k: v or "" for k, v in attrs})
        self.stack[-1].children.append(element)
        if tag not in VOID:
            self.stack.append(element)

    def handle_endtag(self, tag: str) -> None:
        for k in range(len(self.stack) - 1, 0, -1):
            if self.stack[k].tag == tag:
                del self.stack[k:]
                return

    def handle_data(self, data: str) -> None:
        self.stack[-1].children.append(data)


def parse(html: str) -> Element:
    builder = _TreeBuilder()
    builder.feed(html)
    builder.close()
    return builder.root
